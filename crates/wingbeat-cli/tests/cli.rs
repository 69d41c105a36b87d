//! The `wingbeat` binary end to end, on fixtures the tests write.

use std::path::{Path, PathBuf};

use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::{analyze, DVec3, SolveOptions};

mod common;
use common::{stderr, wingbeat};

/// Writes the blackbird-like flapping plate as an OBJ sequence.
fn fixture(dir: &Path) -> (PathBuf, wingbeat_core::AnimatedMesh) {
    let mesh = FlappingWing::blackbird_like(3, 6, 30)
        .unwrap()
        .to_mesh()
        .unwrap();
    let frames = dir.join("frames");
    wingbeat_formats::sequence::write_obj_sequence(&mesh, &frames, "wing").unwrap();
    (frames, mesh)
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * a.abs().max(b.abs()),
        "{what}: {a} vs {b}"
    );
}

/// `wingbeat analyze` at frame interval `dt` (s), flying at 4.36 m/s, with
/// `args` (the mesh among them), into `out` without plots: its JSON summary.
fn summary(dt: &str, out: &Path, args: &[&str]) -> serde_json::Value {
    analysis(out, &[&["--dt", dt], args].concat())
}

/// [`summary`] with the frame interval left to the mesh (or in `args`).
fn analysis(out: &Path, args: &[&str]) -> serde_json::Value {
    common::analyze_json(out, &[&["--no-plots"], args].concat())
}

#[test]
fn analyze_writes_summary_forces_and_per_face_equal_to_the_library() {
    let tmp = tempfile::tempdir().unwrap();
    let (frames, mesh) = fixture(tmp.path());
    let out = tmp.path().join("out");
    let dt = mesh.timing.dt.to_string();
    let o = wingbeat(&[
        "analyze",
        frames.to_str().unwrap(),
        "--dt",
        &dt,
        "--flight-velocity",
        "4.36,0,0",
        "--mass",
        "0.043",
        "--chord",
        "0.06",
        "--amplitude",
        "0.13",
        "--per-face",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("stdout is the JSON summary");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s, file);
    for key in [
        "frames",
        "period_s",
        "impulse_one_wing_n_s",
        "impulse_both_wings_n_s",
        "mean_force_one_wing_n",
        "required_impulse_n_s",
        "lift_ratio",
        "mean_power_w",
        "terms",
        "dimensionless",
        "warnings",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks `{key}`");
    }
    for t in ["lift", "drag", "added_mass", "rotational"] {
        assert!(
            s["terms"][t]["impulse_one_wing_n_s"].is_array()
                && s["terms"][t]["vertical_share"].is_number()
        );
    }
    // The same numbers as the library (the OBJ round trip is exact).
    let lib = analyze(
        &mesh,
        &SolveOptions {
            flight_velocity: DVec3::new(4.36, 0.0, 0.0),
            ..SolveOptions::default()
        },
    )
    .unwrap();
    let iy = s["impulse_one_wing_n_s"][1].as_f64().unwrap();
    close(iy, lib.total_impulse().y, 1e-12, "I_y");
    let ratio = s["lift_ratio"].as_f64().unwrap();
    close(
        ratio,
        2.0 * iy / (0.043 * 9.81 * lib.period()),
        1e-12,
        "lift ratio",
    );
    assert_eq!(s["frames"], 30);
    let re = s["dimensionless"]["reynolds"].as_f64().unwrap();
    close(re, 1.225 * 4.36 * 0.06 / 1.53e-5, 1e-12, "Re");
    // forces.csv: header plus one row per frame, every cell a finite number.
    let csv = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with(
        "frame,time_s,area_m2,mean_alpha_deg,mean_speed_m_s,lift_x,lift_y,lift_z,drag_x"
    ));
    assert_eq!(lines.len(), 31);
    let mut sum_fy = 0.0;
    for l in &lines[1..] {
        let cells: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
        assert!(cells.iter().all(|c| c.is_finite()));
        sum_fy += cells[18];
    }
    close(
        sum_fy * mesh.timing.dt,
        iy,
        1e-9,
        "forces.csv integrates to the impulse",
    );
    let pf = std::fs::read_to_string(out.join("per_face.csv")).unwrap();
    assert_eq!(pf.lines().count(), 1 + 30 * 18);
    // The pictures and the report.
    for stem in [
        "vertical_force_by_term",
        "term_shares",
        "total_force",
        "vertical_vs_weight",
        "area_per_group",
        "total_area",
        "alpha_per_group",
        "mean_alpha",
        "mean_speed",
        "snapshots",
    ] {
        for ext in ["svg", "png"] {
            assert!(
                out.join("plots").join(format!("{stem}.{ext}")).exists(),
                "plots/{stem}.{ext}"
            );
        }
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("id=\"vertical_force_by_term\"") && html.contains("<svg"));
}

#[test]
fn table_on_the_terminal_names_the_lift_ratio() {
    let tmp = tempfile::tempdir().unwrap();
    let (frames, _) = fixture(tmp.path());
    let o = wingbeat(&[
        "analyze",
        frames.to_str().unwrap(),
        "--fps",
        "361.4457831325301",
        "--mass",
        "0.043",
        "--out",
        tmp.path().join("o").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("lift ratio 2 I_y / I*"), "{text}");
    assert!(
        text.contains("no flight velocity given"),
        "the assumption is stated: {text}"
    );
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

const TRI: &str = "v 0 0 0\nv 0 0 0.1\nv 0.05 0 0.1\nf 1 2 3\n";

fn bad(args: &[&str], expect: &str) {
    let o = wingbeat(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "args {args:?}: stderr {e}");
    assert!(
        e.contains(expect),
        "args {args:?}: expected `{expect}` in stderr:\n{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn bad_input_gets_a_message_naming_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let out = t.join("out");
    let o = out.to_str().unwrap();
    // Missing input.
    let missing = t.join("nope");
    bad(
        &[
            "analyze",
            missing.to_str().unwrap(),
            "--fps",
            "500",
            "--out",
            o,
        ],
        "no such directory",
    );
    // A directory without OBJ files.
    std::fs::create_dir_all(t.join("empty")).unwrap();
    bad(
        &[
            "analyze",
            t.join("empty").to_str().unwrap(),
            "--fps",
            "500",
            "--out",
            o,
        ],
        "contains no .obj frames",
    );
    // The viewer on an address other machines reach needs saying so.
    bad(&["serve", "--host", "0.0.0.0"], "add --allow-remote");
    // Mismatched vertex count: the message names the file.
    let d = t.join("mismatch");
    // (f10 after f9 in natural order, and no hole in the numbering).
    write(&d.join("f8.obj"), TRI);
    write(&d.join("f9.obj"), TRI);
    write(&d.join("f10.obj"), &format!("{TRI}v 1 1 1\n"));
    bad(
        &["analyze", d.to_str().unwrap(), "--fps", "500", "--out", o],
        "f10.obj: has 4 vertices, but the first frame",
    );
    // Different polygons.
    let d = t.join("polys");
    write(&d.join("a1.obj"), TRI);
    write(&d.join("a2.obj"), TRI);
    write(
        &d.join("a3.obj"),
        "v 0 0 0\nv 0 0 0.1\nv 0.05 0 0.1\nf 1 3 2\n",
    );
    bad(
        &["analyze", d.to_str().unwrap(), "--fps", "500", "--out", o],
        "a3.obj: polygon list differs",
    );
    // Non-finite coordinate: file and line.
    let d = t.join("nan");
    write(&d.join("a1.obj"), TRI);
    write(
        &d.join("a2.obj"),
        "v 0 0 0\nv 0 nan 0.1\nv 0.05 0 0.1\nf 1 2 3\n",
    );
    write(&d.join("a3.obj"), TRI);
    bad(
        &["analyze", d.to_str().unwrap(), "--fps", "500", "--out", o],
        "a2.obj:2: vertex coordinate `nan` is not finite",
    );
    // Too few frames.
    let d = t.join("two");
    write(&d.join("a1.obj"), TRI);
    write(&d.join("a2.obj"), TRI);
    bad(
        &["analyze", d.to_str().unwrap(), "--fps", "500", "--out", o],
        "at least 3 are needed",
    );
    // Parameters.
    let (frames, _) = fixture(t);
    let f = frames.to_str().unwrap();
    bad(
        &["analyze", f, "--fps", "0", "--out", o],
        "--fps must be a positive number",
    );
    bad(
        &["analyze", f, "--dt", "-0.002", "--out", o],
        "--dt must be a positive number",
    );
    bad(
        &["analyze", f, "--out", o],
        "give the frame rate with --fps",
    );
    bad(
        &["analyze", f, "--fps", "500", "--mass", "0", "--out", o],
        "--mass must be a positive number",
    );
    bad(
        &["analyze", f, "--fps", "500", "--mass", "-1", "--out", o],
        "--mass must be a positive number",
    );
    bad(
        &["analyze", f, "--fps", "500", "--g", "nan", "--out", o],
        "--g must be a positive number",
    );
    bad(
        &[
            "analyze",
            f,
            "--fps",
            "500",
            "--flight-velocity",
            "1,2",
            "--out",
            o,
        ],
        "--flight-velocity: expected three",
    );
    bad(
        &[
            "analyze",
            f,
            "--fps",
            "500",
            "--flight-velocity",
            "1,x,0",
            "--out",
            o,
        ],
        "`x` is not a finite number",
    );
    bad(
        &["analyze", f, "--fps", "500", "--rho", "0", "--out", o],
        "--rho",
    );
    // A huge value is shown compactly, not as three hundred digits.
    bad(
        &[
            "analyze",
            f,
            "--fps",
            "500",
            "--pitch-axis",
            "1e300",
            "--out",
            o,
        ],
        "0..1, got 1e300",
    );
    bad(
        &[
            "analyze",
            f,
            "--fps",
            "500",
            "--terms",
            "lift,magic",
            "--out",
            o,
        ],
        "unknown term `magic`",
    );
    bad(
        &[
            "analyze",
            f,
            "--fps",
            "500",
            "--coefficients",
            "nosuch",
            "--out",
            o,
        ],
        "neither a model name",
    );
    let c = t.join("coef.csv");
    write(&c, "alpha_deg,C_L,C_D\n0,0,0\n45,1.2,zz\n90,0,3\n");
    bad(
        &[
            "analyze",
            f,
            "--fps",
            "500",
            "--coefficients",
            c.to_str().unwrap(),
            "--out",
            o,
        ],
        "coef.csv:3: C_D `zz`",
    );
}

#[test]
fn zero_area_polygons_are_warned_about_not_fatal() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("deg");
    // A moving triangle plus a degenerate one (three collinear points).
    for k in 0..4 {
        let x = 0.01 * k as f64;
        write(
            &d.join(format!("w{k}.obj")),
            &format!(
                "v {x} 0 0\nv {x} 0 0.1\nv {} 0 0.1\nv {x} 0 0.2\nf 1 2 3\nf 1 2 4\n",
                x + 0.05
            ),
        );
    }
    let o = wingbeat(&[
        "analyze",
        d.to_str().unwrap(),
        "--fps",
        "500",
        "--json",
        "--out",
        tmp.path().join("o").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let w = s["warnings"].as_array().unwrap();
    assert!(
        w.iter().any(|m| m.as_str().unwrap().contains("zero area")),
        "{w:?}"
    );
    assert!(!String::from_utf8_lossy(&o.stdout).contains("NaN"));
}

#[test]
fn a_y_up_z_forward_mesh_gives_the_same_forces_with_up_and_forward() {
    let tmp = tempfile::tempdir().unwrap();
    // The fixture in glTF's axes: analysis (x, y, z) = file (z, y, -x), so file = (-z, y, x).
    let mesh = FlappingWing::blackbird_like(3, 6, 30)
        .unwrap()
        .to_mesh()
        .unwrap();
    let gl = mesh.map_positions(|p| DVec3::new(-p.z, p.y, p.x));
    let frames = tmp.path().join("gl");
    wingbeat_formats::sequence::write_obj_sequence(&gl, &frames, "wing").unwrap();
    let native = tmp.path().join("native");
    wingbeat_formats::sequence::write_obj_sequence(&mesh, &native, "wing").unwrap();
    let dt = mesh.timing.dt.to_string();
    let out = tmp.path().join("o");
    let run = |dir: &Path, extra: &[&str]| {
        summary(&dt, &out, &[&[dir.to_str().unwrap()], extra].concat())
    };
    let a = run(&native, &[]);
    let b = run(&frames, &["--up", "y", "--forward", "z"]);
    let c = run(&frames, &["--axes", "z,y,-x"]);
    for i in 0..3 {
        let x = a["impulse_one_wing_n_s"][i].as_f64().unwrap();
        for other in [&b, &c] {
            let y = other["impulse_one_wing_n_s"][i].as_f64().unwrap();
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(1e-9),
                "component {i}: {x} vs {y}"
            );
        }
    }
    // A file stored with y and z swapped (a reflection) maps back exactly and
    // keeps its winding, so its normals stay dorsal: no ventral warning.
    let swapped = tmp.path().join("swapped");
    wingbeat_formats::sequence::write_obj_sequence(
        &mesh.map_positions(|p| DVec3::new(p.x, p.z, p.y)),
        &swapped,
        "wing",
    )
    .unwrap();
    let d = run(&swapped, &["--axes", "x,z,y"]);
    assert!(
        (d["impulse_one_wing_n_s"][1].as_f64().unwrap()
            - a["impulse_one_wing_n_s"][1].as_f64().unwrap())
        .abs()
            < 1e-12
    );
    assert!(
        !d["warnings"].to_string().contains("normal pointing down"),
        "{}",
        d["warnings"]
    );
    // Read without the map, the same file is a wing standing on its side.
    let e = run(&swapped, &[]);
    assert!(e["impulse_one_wing_n_s"] != a["impulse_one_wing_n_s"]);
    bad(
        &[
            "analyze",
            frames.to_str().unwrap(),
            "--dt",
            &dt,
            "--up",
            "y",
            "--forward",
            "y",
        ],
        "--forward",
    );
    bad(
        &[
            "analyze",
            frames.to_str().unwrap(),
            "--dt",
            &dt,
            "--axes",
            "q,y,z",
        ],
        "--axes",
    );
}

#[test]
fn per_face_npz_holds_named_arrays() {
    let tmp = tempfile::tempdir().unwrap();
    let (frames, mesh) = fixture(tmp.path());
    let out = tmp.path().join("npz");
    let dt = mesh.timing.dt.to_string();
    let o = wingbeat(&[
        "analyze",
        frames.to_str().unwrap(),
        "--dt",
        &dt,
        "--per-face",
        "npz",
        "--no-plots",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("per_face.csv").exists());
    let mut z =
        zip::ZipArchive::new(std::fs::File::open(out.join("per_face.npz")).unwrap()).unwrap();
    let mut names: Vec<String> = (0..z.len())
        .map(|i| z.by_index(i).unwrap().name().unwrap().to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "alpha_rad.npy",
            "area_m2.npy",
            "counted.npy",
            "force_added_mass_n.npy",
            "force_drag_n.npy",
            "force_lift_n.npy",
            "force_rotational_n.npy",
            "speed_m_s.npy",
            "time_s.npy"
        ]
    );
    let mut lift = Vec::new();
    std::io::Read::read_to_end(&mut z.by_name("force_lift_n.npy").unwrap(), &mut lift).unwrap();
    let hl = u16::from_le_bytes([lift[8], lift[9]]) as usize;
    let header = String::from_utf8_lossy(&lift[10..10 + hl]).to_string();
    assert!(
        header.contains("'shape': (30, 18, 3)") && header.contains("'<f8'"),
        "{header}"
    );
    assert_eq!(lift.len(), 10 + hl + 30 * 18 * 3 * 8);
}

#[test]
fn a_pc2_point_cache_with_a_base_obj_analyses_like_the_obj_sequence() {
    let tmp = tempfile::tempdir().unwrap();
    let (frames, mesh) = fixture(tmp.path());
    let pc2 = tmp.path().join("wing.pc2");
    std::fs::write(&pc2, wingbeat_formats::pc2::to_bytes(&mesh)).unwrap();
    let base = frames.join("wing_0000.obj");
    let dt = mesh.timing.dt.to_string();
    let out = tmp.path().join("o");
    let run = |args: &[&str]| summary(&dt, &out, args);
    let a = run(&[frames.to_str().unwrap()]);
    let b = run(&[pc2.to_str().unwrap(), "--base", base.to_str().unwrap()]);
    for i in 0..2 {
        let (x, y) = (
            a["impulse_one_wing_n_s"][i].as_f64().unwrap(),
            b["impulse_one_wing_n_s"][i].as_f64().unwrap(),
        );
        // The cache stores f32 positions.
        assert!((x - y).abs() < 1e-4 * x.abs(), "component {i}: {x} vs {y}");
    }
    let p = pc2.to_str().unwrap();
    bad(&["analyze", p, "--dt", &dt], "--base");
    let bytes = std::fs::read(&pc2).unwrap();
    let short = tmp.path().join("short.pc2");
    std::fs::write(&short, &bytes[..bytes.len() - 5]).unwrap();
    bad(
        &[
            "analyze",
            short.to_str().unwrap(),
            "--base",
            base.to_str().unwrap(),
            "--dt",
            &dt,
        ],
        "short.pc2: is",
    );
    let junk = tmp.path().join("junk.pc2");
    std::fs::write(&junk, b"NOTACACHE...................................").unwrap();
    bad(
        &[
            "analyze",
            junk.to_str().unwrap(),
            "--base",
            base.to_str().unwrap(),
            "--dt",
            &dt,
        ],
        "is not a PC2 point cache",
    );
    let other = tmp.path().join("tri.obj");
    std::fs::write(&other, TRI).unwrap();
    bad(
        &["analyze", p, "--base", other.to_str().unwrap(), "--dt", &dt],
        "but the base mesh",
    );
}

/// wingbeat's (x, y, z) written in Blender's scene axes, as its MDD
/// exporter writes them: the inverse of `mdd_axes` (forward -y, up z, side
/// -x).
fn to_blender(p: wingbeat_core::DVec3) -> wingbeat_core::DVec3 {
    wingbeat_core::DVec3::new(-p.z, -p.x, p.y)
}

#[test]
fn an_mdd_cache_with_a_base_obj_analyses_like_the_obj_sequence() {
    let tmp = tempfile::tempdir().unwrap();
    let (frames, mesh) = fixture(tmp.path());
    let base = frames.join("wing_0000.obj");
    let dt = mesh.timing.dt.to_string();
    let out = tmp.path().join("o");
    let a = summary(&dt, &out, &[frames.to_str().unwrap()]);
    // Blender's Rest Frame (the first frame written twice) and without it;
    // the frame interval from the file's times, so no --dt.
    for rest in [true, false] {
        let mdd = tmp.path().join(format!("wing_{rest}.mdd"));
        std::fs::write(
            &mdd,
            wingbeat_formats::mdd::to_bytes(&mesh, to_blender, rest),
        )
        .unwrap();
        let b = analysis(
            &out,
            &[mdd.to_str().unwrap(), "--base", base.to_str().unwrap()],
        );
        assert_eq!(a["frames"], b["frames"]);
        for i in 0..3 {
            let (x, y) = (
                a["impulse_one_wing_n_s"][i].as_f64().unwrap(),
                b["impulse_one_wing_n_s"][i].as_f64().unwrap(),
            );
            // The cache stores f32 positions and times.
            let scale = a["impulse_one_wing_n_s"][1].as_f64().unwrap().abs();
            assert!(
                (x - y).abs() < 1e-4 * scale,
                "rest {rest}, component {i}: {x} vs {y}"
            );
        }
        let notes = b["assumptions"].to_string();
        assert!(notes.contains("MDD cache: 30 frames"), "{notes}");
        assert!(notes.contains("from its frame times"), "{notes}");
        assert!(notes.contains("Blender's scene axes"), "{notes}");
        assert_eq!(notes.contains("left out"), rest, "{notes}");
    }
    let p = tmp.path().join("wing_false.mdd");
    let p = p.to_str().unwrap();
    bad(&["analyze", p], "--base");
    bad(
        &[
            "analyze",
            frames.to_str().unwrap(),
            "--dt",
            &dt,
            "--base",
            base.to_str().unwrap(),
        ],
        "--base gives the polygons of a point cache (.pc2 or .mdd)",
    );
    bad(
        &[
            "serve",
            frames.to_str().unwrap(),
            "--fps",
            "500",
            "--base",
            base.to_str().unwrap(),
            "--port",
            "0",
        ],
        "--base gives the polygons of a point cache (.pc2 or .mdd)",
    );
    let bytes = std::fs::read(p).unwrap();
    let short = tmp.path().join("short.mdd");
    std::fs::write(&short, &bytes[..bytes.len() - 5]).unwrap();
    let b = base.to_str().unwrap();
    bad(
        &["analyze", short.to_str().unwrap(), "--base", b],
        "short.mdd: is",
    );
    // Frame times that are not evenly spaced need a rate.
    let mut uneven = bytes.clone();
    uneven[8 + 4 * 5..8 + 4 * 6].copy_from_slice(&1.0f32.to_be_bytes());
    let u = tmp.path().join("uneven.mdd");
    std::fs::write(&u, &uneven).unwrap();
    bad(
        &["analyze", u.to_str().unwrap(), "--base", b],
        "are not evenly spaced and increasing; give the frame rate with --fps",
    );
    summary(&dt, &out, &[u.to_str().unwrap(), "--base", b]);
    let other = tmp.path().join("tri.obj");
    std::fs::write(&other, TRI).unwrap();
    bad(
        &["analyze", p, "--base", other.to_str().unwrap()],
        "but the base mesh",
    );
}

/// `GET path` from a local server, as (status line, body).
fn http_get(addr: &str, path: &str) -> (String, String) {
    use std::io::{Read, Write};
    let mut c = std::net::TcpStream::connect(addr).unwrap();
    write!(
        c,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut r = String::new();
    c.read_to_string(&mut r).unwrap();
    let status = r.lines().next().unwrap_or("").to_string();
    let body = r.split("\r\n\r\n").nth(1).unwrap_or("").to_string();
    (status, body)
}

#[test]
fn serve_shows_point_caches_with_their_base_obj() {
    let tmp = tempfile::tempdir().unwrap();
    let (frames, mesh) = fixture(tmp.path());
    let base = frames.join("wing_0000.obj");
    let mdd = tmp.path().join("wing.mdd");
    std::fs::write(
        &mdd,
        wingbeat_formats::mdd::to_bytes(&mesh, to_blender, true),
    )
    .unwrap();
    let pc2 = tmp.path().join("wing.pc2");
    std::fs::write(&pc2, wingbeat_formats::pc2::to_bytes(&mesh)).unwrap();
    let (m, p, b) = (
        mdd.to_str().unwrap(),
        pc2.to_str().unwrap(),
        base.to_str().unwrap(),
    );
    bad(&["serve", m, "--port", "0"], "--base");
    bad(
        &["serve", p, "--base", b, "--port", "0"],
        "give the frame rate with --fps N or the frame interval with --dt S",
    );
    let short = tmp.path().join("short.mdd");
    std::fs::write(&short, [0u8; 5]).unwrap();
    bad(
        &["serve", short.to_str().unwrap(), "--base", b, "--port", "0"],
        "short.mdd: is 5 bytes",
    );
    let fps = (1.0 / mesh.timing.dt).to_string();
    for args in [
        vec!["serve", m, "--base", b],
        vec!["serve", p, "--base", b, "--fps", &fps],
    ] {
        let model = served_model(&args);
        assert_eq!(model["frames"], 30, "{args:?}");
    }
}

/// `/api/model` of `wingbeat serve ARGS` on a free port.
fn served_model(args: &[&str]) -> serde_json::Value {
    use std::io::BufRead;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_wingbeat"))
        .args(args)
        .args(["--port", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|s| s.split('/').next())
        .unwrap_or_else(|| panic!("{args:?}: no address in {line:?}"))
        .to_string();
    let (status, body) = http_get(&addr, "/api/model");
    child.kill().unwrap();
    let _ = child.wait();
    assert!(status.contains("200"), "{args:?}: {status}");
    serde_json::from_str(&body).unwrap()
}

#[test]
fn serve_reads_a_mesh_with_the_flags_analyze_takes() {
    // The Blender bird's OBJ frames hold the wing and a body; --groups
    // shows the wing alone, as analyze would analyse it.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/blender_bird/obj");
    let d = dir.to_str().unwrap();
    let flags = ["--fps", "480", "--up", "y", "--forward", "z"];
    let whole = served_model(&[&["serve", d][..], &flags].concat());
    let wing = served_model(&[&["serve", d][..], &flags, &["--groups", "RightWing"]].concat());
    assert_eq!(whole["faces"].as_array().unwrap().len(), 38);
    assert_eq!(wing["faces"].as_array().unwrap().len(), 32);
    assert_eq!(wing["frames"], 40);
    // The page is told what was assumed: the groups kept, no flight
    // velocity given, no mass.
    let notes = wing["assumptions"].to_string();
    assert!(notes.contains("Only the face groups RightWing"), "{notes}");
    assert!(notes.contains("no flight velocity given"), "{notes}");
    assert!(notes.contains("No mass given"), "{notes}");
    bad(
        &[
            "serve", d, "--fps", "480", "--groups", "Tail", "--port", "0",
        ],
        "Tail",
    );
    // A scenario names its own inputs: mesh flags beside one are refused.
    bad(
        &["serve", "--groups", "RightWing", "--port", "0"],
        "--groups is for a mesh file",
    );
    bad(
        &["serve", "--fps", "480", "--port", "0"],
        "--fps is for a mesh file",
    );
}

#[test]
fn a_mesh_far_too_large_for_metres_gets_a_units_hint() {
    let tmp = tempfile::tempdir().unwrap();
    let (frames, mesh) = fixture(tmp.path());
    // The same wing written in millimetres.
    let mm = tmp.path().join("mm");
    wingbeat_formats::sequence::write_obj_sequence(
        &mesh.map_positions(|p| p * 1000.0),
        &mm,
        "wing",
    )
    .unwrap();
    let run = |dir: &Path, units: &str| -> Vec<String> {
        let o = wingbeat(&[
            "analyze",
            dir.to_str().unwrap(),
            "--fps",
            "500",
            "--units",
            units,
            "--json",
            "--out",
            tmp.path().join("o").to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        s["assumptions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a.as_str().unwrap().to_string())
            .collect()
    };
    let hinted = run(&mm, "m");
    assert!(
        hinted
            .iter()
            .any(|a| a.contains("spans 160 m across") && a.contains("--units mm")),
        "{hinted:?}"
    );
    for (dir, units) in [(&mm, "mm"), (&frames, "m")] {
        let a = run(dir, units);
        assert!(a.iter().all(|a| !a.contains("spans")), "{units}: {a:?}");
    }
}

#[test]
fn a_mesh_of_both_wings_is_warned_about() {
    let tmp = tempfile::tempdir().unwrap();
    let (one, mesh) = fixture(tmp.path());
    // The wing and its mirror image in the sagittal plane (winding reversed,
    // so that its normals stay dorsal), as one mesh.
    let v = mesh.topology.vertex_count() as u32;
    let polygons: Vec<Vec<u32>> = mesh
        .topology
        .faces()
        .map(<[u32]>::to_vec)
        .chain(
            mesh.topology
                .faces()
                .map(|f| f.iter().rev().map(|&i| i + v).collect()),
        )
        .collect();
    let frames = (0..mesh.frame_count())
        .map(|k| {
            let p = mesh.positions(k);
            p.iter()
                .copied()
                .chain(p.iter().map(|q| DVec3::new(q.x, q.y, -q.z)))
                .collect()
        })
        .collect();
    let nf = mesh.topology.face_count() as u32;
    let topology = wingbeat_core::Topology::with_groups(
        2 * v as usize,
        &polygons,
        vec![
            ("right".into(), (0..nf).collect()),
            ("left".into(), (nf..2 * nf).collect()),
        ],
    )
    .unwrap();
    let both = wingbeat_core::AnimatedMesh::new(topology, frames, mesh.timing).unwrap();
    let dir = tmp.path().join("both");
    wingbeat_formats::sequence::write_obj_sequence(&both, &dir, "wings").unwrap();
    let dt = mesh.timing.dt.to_string();
    let out = tmp.path().join("o");
    let run =
        |d: &Path, extra: &[&str]| summary(&dt, &out, &[&[d.to_str().unwrap()], extra].concat());
    let w = run(&dir, &[])["warnings"].to_string();
    assert!(
        w.contains("seems to hold both wings") && w.contains("50% of the area at z < 0"),
        "{w}"
    );
    let alone = run(&one, &[]);
    let w = alone["warnings"].to_string();
    assert!(!w.contains("both wings"), "{w}");
    // Either wing's group alone is the wing: the same impulse, mirrored for
    // the left one, and no warning; the summary says what was kept.
    for (group, side) in [("right", 1.0), ("left", -1.0)] {
        let s = run(&dir, &["--groups", group]);
        let w = s["warnings"].to_string();
        assert!(!w.contains("both wings"), "{w}");
        for i in 0..3 {
            let sign = if i == 2 { side } else { 1.0 };
            let (x, y) = (
                alone["impulse_one_wing_n_s"][i].as_f64().unwrap(),
                s["impulse_one_wing_n_s"][i].as_f64().unwrap(),
            );
            close(sign * x, y, 1e-9, group);
        }
        assert!(
            s["assumptions"].to_string().contains(&format!(
                "Only the face groups {group} were analysed ({nf} of the mesh's {} faces",
                2 * nf
            )),
            "{}",
            s["assumptions"]
        );
    }
    bad(
        &[
            "analyze",
            dir.to_str().unwrap(),
            "--dt",
            &dt,
            "--groups",
            "right,tail",
            "--out",
            out.to_str().unwrap(),
        ],
        "--groups: the mesh has no face group `tail`; it has: right, left",
    );
}

#[test]
fn a_wrong_instruction_set_limit_is_refused_by_name() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_wingbeat"))
        .args(["scenario"])
        .env("WINGBEAT_SIMD", "sse4")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("WINGBEAT_SIMD=sse4: not one of baseline, avx2, avx512"),
        "{e}"
    );
}
