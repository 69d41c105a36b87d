//! Sweeps: the plan, the checks of a sweep file, and cases equal to the
//! runs they stand for.

use std::path::Path;

use wingbeat::sweep::{Base, Built, Outcome, Sweep};
use wingbeat_bird::study;
use wingbeat_bird::{Case, Scenario};

fn sweep(text: &str) -> anyhow::Result<Sweep> {
    Sweep::from_toml(text, "speeds.toml", Path::new("."))
}

fn err(text: &str) -> String {
    format!("{:#}", sweep(text).unwrap_err())
}

const MASS: &str = r#"version = 1
base = "blackbird"
case = "coarse_markers"

[[axis]]
field = "bird.mass_kg"
values = [0.03, 0.043, 0.06]
"#;

#[test]
fn the_base_scenario_survives_the_value_tree_unchanged() {
    let s = sweep(MASS).unwrap();
    let Base::Bird { scenario, .. } = &s.base else {
        panic!("a bird")
    };
    let Built::Bird(back) = s.base.build(s.base.tree()).unwrap() else {
        panic!("a bird")
    };
    assert_eq!(*back, **scenario);
    let h = sweep("version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frequency_hz\"\nvalues = [100.0]\n").unwrap();
    let Base::Wing { scenario, .. } = &h.base else {
        panic!("a wing")
    };
    let Built::Wing(back) = h.base.build(h.base.tree()).unwrap() else {
        panic!("a wing")
    };
    assert_eq!(*back, **scenario);
}

#[test]
fn the_row_at_the_base_value_is_the_case_run_directly_to_the_bit() {
    let s = sweep(MASS).unwrap();
    assert_eq!(s.len(), 3);
    let row = s.run_case(1);
    assert_eq!(row.values, [0.043]);
    let b = Scenario::blackbird();
    let direct = study::run_case(&b, Case::CoarseMarkers, &Default::default(), false).unwrap();
    let Outcome::Ok(m) = row.outcome else {
        panic!("{:?}", row.outcome)
    };
    assert_eq!(
        m.lift_ratio.unwrap().to_bits(),
        direct.analysis.lift_ratio(study::weight(&b)).to_bits()
    );
    assert_eq!(
        m.impulse_one_wing_y_n_s.to_bits(),
        direct.analysis.total_impulse().y.to_bits()
    );
    assert_eq!(
        m.mean_power_w.to_bits(),
        direct.analysis.mean_power.to_bits()
    );
    // The mass changes the lift ratio and nothing else.
    let Outcome::Ok(light) = s.run_case(0).outcome else {
        panic!()
    };
    assert_eq!(light.impulse_one_wing_y_n_s, m.impulse_one_wing_y_n_s);
    let r = light.lift_ratio.unwrap() / m.lift_ratio.unwrap();
    assert!((r - 0.043 / 0.03).abs() < 1e-12, "{r}");
}

#[test]
fn parallel_rows_equal_serial_ones() {
    let s = sweep(
        "version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frequency_hz\"\nrange = { start = 50.0, stop = 250.0, num = 9 }\n[[axis]]\nfield = \"wing.length_m\"\nscale = true\nvalues = [0.8, 1.0, 1.25]\n",
    )
    .unwrap();
    assert_eq!(s.len(), 27);
    let ids: Vec<usize> = (0..s.len()).rev().collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let parallel = s.run(&ids, |_| {
        done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    });
    assert_eq!(done.into_inner(), 27);
    for r in &parallel {
        assert_eq!(*r, s.run_case(r.case_id));
    }
    // Lift of a hovering wing goes with the square of the frequency (a
    // quasi-steady model has no other time scale).
    let lift = |id: usize| match &parallel[s.len() - 1 - id].outcome {
        Outcome::Ok(m) => m.impulse_one_wing_y_n_s * s.point(id)[0],
        Outcome::Error(e) => panic!("{e}"),
    };
    // Points 1 and 25 have the same scale (1.0) at 50 and 250 Hz... the
    // grid's first axis varies slowest: id = 3 f + l.
    let (f0, f8) = (lift(1), lift(3 * 8 + 1));
    assert!((f8 / f0 - 25.0).abs() < 1e-9, "{}", f8 / f0);
}

#[test]
fn a_case_the_engine_refuses_is_recorded_and_the_others_run() {
    let s = sweep(
        "version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"flight.velocity_m_s[0]\"\nvalues = [0.0, 1e200]\n",
    )
    .unwrap();
    let rows = s.run(&[0, 1], |_| {});
    assert!(matches!(rows[0].outcome, Outcome::Ok(_)));
    let Outcome::Error(e) = &rows[1].outcome else {
        panic!("{:?}", rows[1].outcome)
    };
    assert!(e.contains("overflow") || e.contains("too large"), "{e}");
    let t = s.table(&rows);
    let csv = t.csv();
    assert!(csv.lines().nth(2).unwrap().contains("error:"), "{csv}");
}

#[test]
fn bad_sweep_files_name_the_line_and_field() {
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n\n[[axis]]\nfield = \"bird.mas_kg\"\nvalues = [1.0]\n");
    assert!(
        e.contains("line 5") && e.contains("did you mean `bird.mass_kg`"),
        "{e}"
    );
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = []\n");
    assert!(e.contains("line 4") && e.contains("is empty"), "{e}");
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = [0.04, nan]\n");
    assert!(e.contains("not a finite number"), "{e}");
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = [0.04, -0.01]\n");
    assert!(
        e.contains("case 1 (bird.mass_kg = -0.01)")
            && e.contains("bird.mass_kg: must be a positive number"),
        "{e}"
    );
    let e =
        err("version = 1\nbase = \"condor\"\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = [1.0]\n");
    assert!(
        e.contains("base: `condor` is neither a built-in scenario"),
        "{e}"
    );
    let e = err(
        "version = 1\nbase = \"blackbird\"\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = [1.0]\n",
    );
    assert!(e.contains("case: a bird's sweep names the case"), "{e}");
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"fine\"\n[[axis]]\nfield = \"bird.mass_kg\"\nvalues = [1.0]\n");
    assert!(
        e.contains("`fine` is not a case; one of coarse_markers"),
        "{e}"
    );
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n[[axis]]\nfield = \"wingbeat.frames\"\nvalues = [40.5]\n");
    assert!(e.contains("40.5 is not a whole number"), "{e}");
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"fine_rigid\"\n");
    assert!(e.contains("no [[axis]]"), "{e}");
    let e = err("version = 2\nbase = \"blackbird\"\n");
    assert!(e.contains("version"), "{e}");
    let e = err(
        "version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frequency_hz\"\nvalue = [1.0]\n",
    );
    assert!(
        e.contains("unknown field `value`") && e.contains("line 5"),
        "{e}"
    );
    let e = err("version = 1\nbase = \"hover\"\nplan = \"random\"\n[[axis]]\nfield = \"motion.frequency_hz\"\ndistribution = { kind = \"uniform\", low = 1.0, high = 2.0 }\n");
    assert!(e.contains("samples: a random plan needs `samples`"), "{e}");
    let e = err("version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frequency_hz\"\ndistribution = { kind = \"uniform\", low = 1.0, high = 2.0 }\n");
    assert!(e.contains("a grid needs `values` or `range`"), "{e}");
    let e = err("version = 1\nbase = \"hover\"\nplan = \"latin-hypercube\"\nsamples = 4\n[[axis]]\nfield = \"motion.frequency_hz\"\ndistribution = { kind = \"log-uniform\", low = 0.0, high = 2.0 }\n");
    assert!(e.contains("log-uniform distribution needs low > 0"), "{e}");
    let e = err("version = 1\nbase = \"hover\"\n[[axis]]\nfield = \"motion.frequency_hz\"\nvalues = [1.0]\n[[axis]]\nfield = \"motion.frequency_hz\"\nvalues = [2.0]\n");
    assert!(
        e.contains("line 6") && e.contains("same field as the axis on line 3"),
        "{e}"
    );
}

#[test]
fn sampled_plans_respect_bounds_and_the_seed() {
    let text = "version = 1\nbase = \"hover\"\nplan = \"latin-hypercube\"\nsamples = 20\nseed = 3\n[[axis]]\nfield = \"motion.frequency_hz\"\ndistribution = { kind = \"uniform\", low = 80.0, high = 120.0 }\n";
    let a = sweep(text).unwrap();
    let b = sweep(text).unwrap();
    assert_eq!(a.fingerprint(), b.fingerprint());
    let c = sweep(&text.replace("seed = 3", "seed = 4")).unwrap();
    assert_ne!(a.fingerprint(), c.fingerprint());
    assert!((0..20).all(|i| (80.0..120.0).contains(&a.point(i)[0])));
}

#[test]
fn the_example_sweeps_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sweeps");
    let mut seen = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = Sweep::read(&p).unwrap_or_else(|e| panic!("{}: {e:#}", p.display()));
            assert!(!s.is_empty());
            seen += 1;
        }
    }
    assert!(seen >= 3, "{seen} examples in {}", dir.display());
}

#[test]
fn a_normal_mass_stays_in_its_bounds_and_a_bad_one_is_refused() {
    let s = sweep("version = 1\nbase = \"blackbird\"\ncase = \"coarse_markers\"\nplan = \"latin-hypercube\"\nsamples = 40\nseed = 5\n[[axis]]\nfield = \"bird.mass_kg\"\ndistribution = { kind = \"normal\", mean = 0.043, sd = 0.01, low = 0.03, high = 0.06 }\n").unwrap();
    assert!((0..40).all(|i| (0.03..=0.06).contains(&s.point(i)[0])));
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"coarse_markers\"\nplan = \"random\"\nsamples = 4\n[[axis]]\nfield = \"bird.mass_kg\"\ndistribution = { kind = \"normal\", mean = 0.043, sd = -1.0 }\n");
    assert!(e.contains("line 6") && e.contains("positive sd"), "{e}");
    // Untruncated, a draw may fall where the field is invalid: refused
    // before anything runs, naming the case.
    let e = err("version = 1\nbase = \"blackbird\"\ncase = \"coarse_markers\"\nplan = \"random\"\nsamples = 200\n[[axis]]\nfield = \"bird.mass_kg\"\ndistribution = { kind = \"normal\", mean = 0.01, sd = 0.02 }\n");
    assert!(e.contains("bird.mass_kg: must be a positive number"), "{e}");
}
