//! `wingbeat sweep`: rows equal to `wingbeat run`'s, resumption after a
//! kill, the files it writes and the errors it gives.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use common::{json, stderr, wingbeat};

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// The CSV's rows as maps from header to cell.
fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let heads: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            heads
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn rows_at_the_base_values_equal_the_studys_cases_to_the_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let o = wingbeat(&[
        "run",
        "--quiet",
        "--no-plots",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let study = json(&run.join("study.json"));
    for case in study["cases"].as_array().unwrap() {
        let key = case["key"].as_str().unwrap();
        let spec = write(
            tmp.path(),
            &format!("{key}.toml"),
            &format!("version = 1\nbase = \"blackbird\"\ncase = \"{key}\"\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = [0.05, 0.043]\n"),
        );
        let out = tmp.path().join(key);
        let o = wingbeat(&["sweep", &spec, "--quiet", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let r = &rows(&out.join("results.csv"))[1];
        assert_eq!(r["bird.mass_kg"], "0.043");
        assert_eq!(r["status"], "ok");
        for (column, field) in [
            ("lift_ratio", "lift_ratio"),
            ("impulse_one_wing_y_n_s", "impulse_y_one_wing_n_s"),
            ("mean_force_one_wing_y_n", "mean_force_y_one_wing_n"),
        ] {
            let ours: f64 = r[column].parse().unwrap();
            assert_eq!(
                ours.to_bits(),
                case[field].as_f64().unwrap().to_bits(),
                "{key} {column}"
            );
        }
        let shares = case["vertical_shares"].as_array().unwrap();
        let ours: f64 = r["share_added_mass"].parse().unwrap();
        assert_eq!(
            ours.to_bits(),
            shares[2].as_f64().unwrap().to_bits(),
            "{key}"
        );
    }
}

const SLOW: &str = "version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n[[axis]]\nfield = \"flight.velocity_m_s[0]\"\nrange = { start = 3.0, stop = 6.0, num = 6 }\n[[axis]]\nfield = \"wingbeat.period_s\"\nvalues = [0.07, 0.083, 0.1]\n";

#[test]
fn a_killed_sweep_resumes_with_the_missing_cases_and_ends_with_the_same_table() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(tmp.path(), "slow.toml", SLOW);
    let whole = tmp.path().join("whole");
    let o = wingbeat(&["sweep", &spec, "--quiet", "--out", whole.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = tmp.path().join("out");
    let journal = tmp.path().join(".out.wingbeat-sweep.journal/cases.jsonl");
    // One thread, so that the kill comes between cases and many are left.
    let mut child = Command::new(env!("CARGO_BIN_EXE_wingbeat"))
        .args([
            "sweep",
            &spec,
            "--quiet",
            "--jobs",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    let start = Instant::now();
    let lines = || std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count());
    while lines() < 3 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the sweep never wrote 3 cases"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = lines();
    assert!(
        done < 18,
        "the kill came too late to test anything ({done} of 18 done)"
    );
    assert!(
        !out.join("results.csv").exists(),
        "nothing is in --out before the sweep ends"
    );
    let o = wingbeat(&["sweep", &spec, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stderr(&o);
    assert!(
        said.contains(&format!(
            "{done} of 18 cases were done by an earlier run; running the other {}",
            18 - done
        )),
        "{said}"
    );
    assert_eq!(
        std::fs::read(out.join("results.csv")).unwrap(),
        std::fs::read(whole.join("results.csv")).unwrap()
    );
    assert_eq!(
        std::fs::read(out.join("results.parquet")).unwrap(),
        std::fs::read(whole.join("results.parquet")).unwrap()
    );
    let ids: Vec<String> = rows(&out.join("results.csv"))
        .into_iter()
        .map(|r| r["case_id"].clone())
        .collect();
    assert_eq!(ids, (0..18).map(|i| i.to_string()).collect::<Vec<_>>());
    assert!(
        !journal.parent().unwrap().exists(),
        "the journal goes once the results are in place"
    );
    // A finished sweep run again starts afresh and gives the same table.
    let o = wingbeat(&["sweep", &spec, "--out", out.to_str().unwrap()]);
    assert!(!stderr(&o).contains("resuming"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(out.join("results.csv")).unwrap(),
        std::fs::read(whole.join("results.csv")).unwrap()
    );
}

#[test]
fn a_journal_of_another_sweep_is_not_used() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(tmp.path(), "s.toml", "version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frequency_hz\"\nvalues = [100.0, 150.0]\n");
    let out = tmp.path().join("out");
    let journal = tmp.path().join(".out.wingbeat-sweep.journal");
    std::fs::create_dir_all(&journal).unwrap();
    std::fs::write(journal.join("fingerprint"), "0123\n").unwrap();
    std::fs::write(
        journal.join("cases.jsonl"),
        "{\"case_id\":0,\"values\":[100.0],\"outcome\":{\"error\":\"planted\"}}\n",
    )
    .unwrap();
    let o = wingbeat(&["sweep", &spec, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("resuming"));
    let r = rows(&out.join("results.csv"));
    assert!(r.iter().all(|r| r["status"] == "ok"), "{r:?}");
}

#[test]
fn kept_cases_hold_their_scenario_and_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(tmp.path(), "s.toml", "version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"wing.length_m\"\nscale = true\nvalues = [0.5, 1.0]\n[[axis]]\nfield = \"flight.velocity_m_s[0]\"\nvalues = [0.0, 1e200]\n");
    let out = tmp.path().join("out");
    let o = wingbeat(&[
        "sweep",
        &spec,
        "--keep-cases",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("4 cases of `hover`, 2 failed"), "{text}");
    let r = rows(&out.join("results.csv"));
    assert!(r[1]["status"].starts_with("error: "), "{:?}", r[1]);
    assert_eq!(r[1]["lift_ratio"], "");
    let s = json(&out.join("cases/000000/summary.json"));
    let i: f64 = r[0]["impulse_one_wing_y_n_s"].parse().unwrap();
    assert_eq!(s["impulse_one_wing_n_s"][1].as_f64().unwrap(), i);
    let scenario = std::fs::read_to_string(out.join("cases/000000/scenario.toml")).unwrap();
    assert!(
        scenario.contains("length_m = 0.025"),
        "half of the hover's 0.05 m:\n{scenario}"
    );
    assert!(
        !out.join("cases/000001").exists(),
        "a failed case has no files"
    );
    let record = json(&out.join("sweep.json"));
    assert_eq!(record["cases"], 4);
    assert_eq!(record["cases_failed"], 2);
    assert!(record["assumptions"][0]
        .as_str()
        .unwrap()
        .contains("built-in hovering wing"));
    let manifest = json(&out.join("wingbeat-manifest.json"));
    let files: Vec<&str> = manifest["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["path"].as_str().unwrap())
        .collect();
    assert!(
        files.contains(&"cases/000002/summary.json") && files.contains(&"results.parquet"),
        "{files:?}"
    );
}

#[test]
fn a_bad_sweep_file_is_refused_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(tmp.path(), "bad.toml", "version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = [0.04]\n\n[[axis]]\nfield = \"bird.feathers[*].lenght_m\"\nscale = true\nvalues = [0.9, 1.1]\n");
    let out = tmp.path().join("out");
    let o = wingbeat(&["sweep", &spec, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad.toml, line 9: axis `bird.feathers[*].lenght_m`")
            && e.contains("did you mean `bird.feathers[*].length_m`"),
        "{e}"
    );
    assert!(!out.exists(), "a refused sweep makes no --out");
    let spec = write(
        tmp.path(),
        "range.toml",
        "version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frames\"\nvalues = [40, 2]\n",
    );
    let o = wingbeat(&["sweep", &spec, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("case 1 (motion.frames = 2): motion.frames"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn plots_show_the_responses_and_a_sampled_plan_its_sensitivity() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(tmp.path(), "lhs.toml", "version = 1\nbase = \"blackbird\"\ncase = \"coarse_markers\"\nplan = \"latin-hypercube\"\nsamples = 60\nseed = 2\n[[axis]]\nfield = \"flight.velocity_m_s[0]\"\ndistribution = { kind = \"uniform\", low = 3.0, high = 7.0 }\n[[axis]]\nfield = \"bird.mass_kg\"\ndistribution = { kind = \"uniform\", low = 0.035, high = 0.055 }\n");
    let out = tmp.path().join("out");
    let o = wingbeat(&[
        "sweep",
        &spec,
        "--plot",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "sweep_sensitivity",
        "sweep_lift_ratio_by_flight_velocity_m_s_0",
        "sweep_lift_ratio_by_bird_mass_kg",
    ] {
        assert!(out.join(format!("plots/{f}.png")).is_file(), "{f}");
    }
    let svg = std::fs::read_to_string(out.join("plots/sweep_sensitivity.svg")).unwrap();
    assert!(
        svg.contains("bird.mass_kg") && svg.contains("mean_power_w"),
        "the bars name the axes and outputs"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("a reconstruction from the dimensions published in Kaplan"),
        "the report says what the bird is"
    );
    assert!(html.contains("a Latin hypercube of 60 points (seed 2)"));
    // A grid of two axes draws heat maps.
    let spec = write(tmp.path(), "grid.toml", "version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frequency_hz\"\nvalues = [80.0, 120.0]\n[[axis]]\nfield = \"wing.mean_chord_m\"\nvalues = [0.01, 0.015, 0.02]\n");
    let o = wingbeat(&[
        "sweep",
        &spec,
        "--plot",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("plots/sweep_mean_power_w.png").is_file());
    assert!(
        !out.join("plots/sweep_sensitivity.png").exists(),
        "the previous run's plots are gone"
    );
}

#[test]
fn marker_noise_replicates_are_the_markers_commands_samples() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/pigeon/pigeon_M15Deg_43424-43636.csv");
    let m = tmp.path().join("markers");
    let o = wingbeat(&[
        "markers",
        csv.to_str().unwrap(),
        "--preset",
        "pigeon",
        "--noise-mm",
        "1",
        "--samples",
        "3",
        "--seed",
        "9",
        "--no-plots",
        "--quiet",
        "--out",
        m.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let u = &json(&m.join("markers_summary.json"))["uncertainty"];
    let spec = write(
        tmp.path(),
        "noise.toml",
        &format!(
            "version = 1\nreplicates = {{ count = 3, noise_mm = 1.0, seed = 9 }}\n\n[base.markers]\nfile = {:?}\npreset = \"pigeon\"\n\n[base.markers.flight]\nmass = 0.45\nflight_velocity = [6.0, 0.0, 0.0]\n\n[[axis]]\nfield = \"flight.mass\"\nvalues = [0.45, 0.5]\n",
            csv.to_str().unwrap()
        ),
    );
    let out = tmp.path().join("out");
    let o = wingbeat(&[
        "sweep",
        &spec,
        "--quiet",
        "--keep-cases",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = rows(&out.join("results.csv"));
    assert_eq!(r.len(), 6);
    let reps: Vec<&str> = r.iter().map(|x| x["replicate"].as_str()).collect();
    assert_eq!(reps, ["0", "1", "2", "0", "1", "2"]);
    let col = |name: &str, from: usize| -> Vec<f64> {
        r[from..from + 3]
            .iter()
            .map(|x| x[name].parse().unwrap())
            .collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let lift = col("lift_ratio", 0);
    assert!(
        close(mean(&lift), u["lift_ratio"]["mean"].as_f64().unwrap()),
        "{lift:?} against {u}"
    );
    let iy = col("impulse_one_wing_y_n_s", 0);
    assert!(close(
        mean(&iy),
        u["impulse_y_one_wing_n_s"]["mean"].as_f64().unwrap()
    ));
    assert!(lift[0] != lift[1], "each replicate has noise of its own");
    // The heavier bird: the same forces, a lift ratio 0.45 / 0.5 as large.
    let heavy = col("lift_ratio", 3);
    assert!(close(heavy[1], lift[1] * 0.45 / 0.5));
    assert_eq!(col("impulse_one_wing_y_n_s", 3), iy);
    let record = json(&out.join("sweep.json"));
    assert!(
        record["assumptions"]
            .to_string()
            .contains("Gaussian noise of 1 mm"),
        "{}",
        record["assumptions"]
    );
    assert!(out.join("cases/000004/wingbeat_01/summary.json").is_file());
    assert!(
        std::fs::read_to_string(out.join("cases/000004/markers.toml"))
            .unwrap()
            .contains("mass = 0.5")
    );
}

#[test]
fn replicates_need_a_markers_base() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(tmp.path(), "r.toml", "version = 1\nbase = \"hover\"\nreplicates = { count = 2, noise_mm = 1.0 }\n[[axis]]\nfield = \"motion.frequency_hz\"\nvalues = [20.0]\n");
    let o = wingbeat(&[
        "sweep",
        &spec,
        "--out",
        tmp.path().join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("replicates: only a markers base has marker noise"),
        "{}",
        stderr(&o)
    );
}
