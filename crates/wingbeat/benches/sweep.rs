//! A sweep's cost per case, on one thread: the built-in blackbird's
//! coarse marker mesh and feathered wing, and the built-in hovering wing,
//! each case built from the base's value tree, checked, posed and solved,
//! as `wingbeat sweep` does. Cases per second per core.
//!
//!     cargo bench -p wingbeat --bench sweep

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use wingbeat::sweep::{Outcome, Sweep};

fn sweep(base: &str, case: Option<&str>) -> Sweep {
    let (field, range) = if base == "hover" {
        (
            "motion.frequency_hz",
            "{ start = 80.0, stop = 160.0, num = 64 }",
        )
    } else {
        (
            "flight.velocity_m_s[0]",
            "{ start = 3.0, stop = 6.0, num = 64 }",
        )
    };
    let case = case.map_or(String::new(), |c| format!("case = \"{c}\"\n"));
    let text = format!(
        "version = 1\nbase = \"{base}\"\n{case}[[axis]]\nfield = \"{field}\"\nrange = {range}\n"
    );
    Sweep::from_toml(&text, "bench.toml", Path::new(".")).expect("a valid sweep")
}

fn cases(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("sweep_case");
    g.throughput(Throughput::Elements(1));
    for (name, s) in [
        ("coarse_bird", sweep("blackbird", Some("coarse_markers"))),
        ("fine_bird", sweep("blackbird", Some("fine_rigid"))),
        ("hover", sweep("hover", None)),
    ] {
        if name == "fine_bird" {
            g.sample_size(10);
        } else {
            g.sample_size(30);
        }
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % s.len();
                let r = pool.install(|| s.run_case(i));
                assert!(matches!(r.outcome, Outcome::Ok(_)));
                r
            })
        });
    }
    g.finish();
}

criterion_group!(benches, cases);
criterion_main!(benches);
