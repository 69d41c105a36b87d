//! Times the blackbird: the whole four-case study at default resolution,
//! and the feathered wing (pose, occlusion, forces) at default and fine
//! resolution.
//!
//!     cargo bench -p wingbeat-bird --bench bird

use criterion::{criterion_group, criterion_main, Criterion};
use wingbeat_bird::study::{self, Loaded};
use wingbeat_bird::{Case, Scenario};

fn bird(c: &mut Criterion) {
    let mut g = c.benchmark_group("blackbird");
    g.sample_size(10);
    let s = Scenario::blackbird();
    g.bench_function("study_4_cases/default_4x12", |b| {
        b.iter(|| {
            for case in Case::ALL {
                study::run_case(&s, case, &Loaded::default(), false).unwrap();
            }
        })
    });
    g.bench_function("fine_rigid/default_4x12", |b| {
        b.iter(|| study::run_case(&s, Case::FineRigid, &Loaded::default(), false).unwrap())
    });
    let mut fine = s.clone();
    fine.bird.chordwise = 8;
    fine.bird.spanwise = 30;
    g.bench_function("fine_rigid/fine_8x30", |b| {
        b.iter(|| study::run_case(&fine, Case::FineRigid, &Loaded::default(), false).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bird);
criterion_main!(benches);
