//! `wingbeat run` on wings driven by stroke, deviation and pitch angles:
//! the built-in hover, a scenario with an outline and a CSV time series,
//! and the errors of bad files.

use std::path::Path;

use wingbeat_core::SolveOptions;
use wingbeat_wing::{WingLoaded, WingScenario};

mod common;
use common::{json, wingbeat};

fn library_impulse(s: &WingScenario, loaded: &WingLoaded) -> f64 {
    let wing = s.wing(loaded).unwrap();
    let model = s.force_model(loaded.table.clone()).unwrap();
    let a = wing
        .analyze(&SolveOptions {
            model,
            flight_velocity: s.flight_velocity(),
            per_face: false,
        })
        .unwrap();
    a.total_impulse().y
}

#[test]
fn the_printed_hover_scenario_runs_to_the_library_numbers() {
    let tmp = tempfile::tempdir().unwrap();
    let text = wingbeat(&["scenario", "--hover"]).stdout;
    let file = tmp.path().join("hover.toml");
    std::fs::write(&file, &text).unwrap();
    let out = tmp.path().join("out");
    let o = wingbeat(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sum = json(&out.join("summary.json"));
    let iy = sum["impulse_one_wing_n_s"][1].as_f64().unwrap();
    let lib = library_impulse(&WingScenario::hover(), &WingLoaded::default());
    assert_eq!(iy, lib, "CLI and library agree exactly");
    assert!(iy > 0.0 && sum["lift_ratio"].as_f64().unwrap() > 0.0);
    // The summary says what was assumed: hovering, the mass.
    let assumed = sum["assumptions"].to_string();
    assert!(
        assumed.contains("Hovering") && assumed.contains("1.6 g"),
        "{assumed}"
    );
    // Its back stroke turns the dorsal side down on purpose: no winding warning.
    let warnings = sum["warnings"].to_string();
    assert!(!warnings.contains("winding"), "{warnings}");
    // Hovering: a Reynolds number on the r2 speed, and no Strouhal number.
    assert!(sum["dimensionless"]["reynolds"].as_f64().unwrap() > 0.0);
    assert!(
        sum["dimensionless"]["strouhal"].is_null(),
        "{}",
        sum["dimensionless"]
    );
    // angles.csv has a row per frame and the documented first row.
    let angles = std::fs::read_to_string(out.join("angles.csv")).unwrap();
    assert_eq!(angles.lines().count(), 101);
    assert!(angles
        .lines()
        .nth(1)
        .unwrap()
        .starts_with("0,0.000000000,0.000000,0.000000,45.000000"));
    // --hover runs the same without a file, and exports the posed wing.
    let out2 = tmp.path().join("out2");
    let o = wingbeat(&[
        "run",
        "--hover",
        "--out",
        out2.to_str().unwrap(),
        "--quiet",
        "--no-plots",
        "--export-mesh",
        "--export-glb",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        json(&out2.join("summary.json"))["impulse_one_wing_n_s"][1]
            .as_f64()
            .unwrap(),
        iy
    );
    let lib = WingScenario::hover()
        .wing(&WingLoaded::default())
        .unwrap()
        .to_mesh()
        .unwrap();
    let back = wingbeat_formats::sequence::read_obj_sequence(
        &out2.join("mesh"),
        &wingbeat_formats::sequence::LoadOptions {
            scale: 1.0,
            flip_normals: false,
            axes: wingbeat_core::AxisMap::IDENTITY,
            allow_gaps: false,
            timing: lib.timing,
        },
    )
    .unwrap();
    assert_eq!(back.frame_count(), lib.frame_count());
    for k in [0, 37, 99] {
        for (a, b) in back.positions(k).iter().zip(lib.positions(k)) {
            assert!((*a - *b).length() < 1e-9, "frame {k}: {a} vs {b}");
        }
    }
    assert!(out2.join("wing.glb").exists());
}

const SCENARIO: &str = r#"version = 1
name = "outline"
description = "A triangular outline with a sampled pitch."

[wing]
planform = "outline"
outline = "outline.csv"
chordwise = 3
spanwise = 12

[motion]
frequency_hz = 20.0
frames = 60
stroke_plane_deg = 0.0

[motion.stroke]
kind = "harmonic"
cos_deg = [60.0]

[motion.deviation]
kind = "harmonic"

[motion.pitch]
kind = "csv"
file = "angles.csv"
column = "pitch_deg"

[flight]
velocity_m_s = [0.0, 0.0, 0.0]
g_m_s2 = 9.81

[air]
rho_kg_m3 = 1.225
mu_kg_m_s = 1.81e-5

[model]
preset = "thin-plate"
coefficients = "thesis"
thesis_a = 1.64
thesis_b = 1.5
element = "square"
pitch_axis = 0.25

[model.terms]
lift = true
drag = true
added_mass = true
rotational = true
"#;

fn write_case(dir: &Path, scenario: &str, outline: &str, angles: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("outline.csv"), outline).unwrap();
    std::fs::write(dir.join("angles.csv"), angles).unwrap();
    let p = dir.join("wing.toml");
    std::fs::write(&p, scenario).unwrap();
    p
}

const OUTLINE: &str = "r_m,leading_edge_m,trailing_edge_m\n0.0,0.005,-0.015\n0.04,0.0,0.0\n";

fn pitch_samples() -> String {
    let mut s = String::from("time_s,pitch_deg\n");
    for i in 0..20 {
        let p = i as f64 / 20.0;
        let eta = 90.0 - 45.0 * (std::f64::consts::TAU * p).sin();
        s.push_str(&format!("{},{}\n", p / 20.0, eta));
    }
    s
}

#[test]
fn an_outline_and_a_sampled_pitch_run_and_match_the_library() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write_case(tmp.path(), SCENARIO, OUTLINE, &pitch_samples());
    let out = tmp.path().join("out");
    let o = wingbeat(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sum = json(&out.join("summary.json"));
    let (s, l) = wingbeat_formats::scenario::read_wing_scenario(&file).unwrap();
    assert_eq!(
        sum["impulse_one_wing_n_s"][1].as_f64().unwrap(),
        library_impulse(&s, &l)
    );
    assert!(
        sum.get("lift_ratio").is_none_or(|v| v.is_null()),
        "no mass, no lift ratio"
    );
    let assumed = sum["assumptions"].to_string();
    assert!(assumed.contains("No mass given"), "{assumed}");
    assert!(
        assumed.contains("outline, wing length 40.0 mm"),
        "{assumed}"
    );
    // The outline is a triangle from the hinge, chord falling to zero at
    // the tip: r_k^k = 2 R^k / ((k + 1)(k + 2)).
    let p = &sum["planform"];
    let want = [1.0 / 3.0, (1.0f64 / 6.0).sqrt(), 0.1f64.cbrt()];
    for (k, w) in ["r1", "r2", "r3"].iter().zip(want) {
        let got = p[k].as_f64().unwrap();
        assert!((got - w).abs() < 1e-12, "{k} = {got}, want {w}");
    }
    assert!((p["tip_radius_m"].as_f64().unwrap() - 0.04).abs() < 1e-15);
}

#[test]
fn bad_wing_files_name_the_file_line_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |scenario: &str, outline: &str, angles: &str| {
        let f = write_case(tmp.path(), scenario, outline, angles);
        let o = wingbeat(&[
            "run",
            f.to_str().unwrap(),
            "--out",
            tmp.path().join("o").to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(2));
        String::from_utf8(o.stderr).unwrap()
    };
    let samples = pitch_samples();
    let e = run(
        SCENARIO,
        "r_m,leading_edge_m,trailing_edge_m\n0,0.01,-0.01\n0.04,zero,0\n",
        &samples,
    );
    assert!(
        e.contains("outline.csv:3:") && e.contains("leading_edge_m"),
        "{e}"
    );
    let e = run(SCENARIO, OUTLINE, "time_s,pitch\n0,1\n");
    assert!(
        e.contains("angles.csv:1:") && e.contains("pitch_deg"),
        "{e}"
    );
    let e = run(SCENARIO, OUTLINE, "time_s,pitch_deg\n0,1\n0.2,2\n");
    assert!(
        e.contains("motion.pitch (angles.csv)") && e.contains("phase"),
        "{e}"
    );
    let e = run(
        &SCENARIO.replace("frames = 60", "frames = 2"),
        OUTLINE,
        &samples,
    );
    assert!(
        e.contains("wing.toml") && e.contains("motion.frames"),
        "{e}"
    );
    let e = run(
        &SCENARIO.replace("cos_deg = [60.0]", "cos_deg = [60.0]\nk = 0.5"),
        OUTLINE,
        &samples,
    );
    assert!(e.contains("wing.toml") && e.contains("k"), "{e}");
    let e = run(
        &SCENARIO.replace("outline = \"outline.csv\"", "outline = \"missing.csv\""),
        OUTLINE,
        &samples,
    );
    assert!(e.contains("missing.csv"), "{e}");
}
