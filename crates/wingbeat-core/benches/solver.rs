//! Throughput of the kinematics-and-forces stage (all four terms) on
//! synthetic flapping wings, in face-frames per second.
//!
//!     cargo bench -p wingbeat-core --bench solver
//!     WINGBEAT_SIMD=avx2 cargo bench -p wingbeat-core --bench solver   # a narrower path

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::{
    analyze, analyze_with, instruction_set, DVec3, ElementRule, ForceModel, Preset, SolveOptions,
};

fn options(preset: Preset, element: ElementRule) -> SolveOptions {
    SolveOptions {
        model: ForceModel {
            preset,
            element,
            ..ForceModel::default()
        },
        flight_velocity: DVec3::new(4.36, 0.0, 0.0),
        per_face: false,
    }
}

fn solver(c: &mut Criterion) {
    wingbeat_core::limit_instruction_set_from_env().expect("a valid WINGBEAT_SIMD");
    eprintln!("instruction set: {}", instruction_set().key());
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    // 20,000 faces x 400 frames, in memory.
    let wing = FlappingWing::blackbird_like(100, 200, 400).unwrap();
    let mesh = wing.to_mesh().unwrap();
    g.throughput(Throughput::Elements((20_000 * 400) as u64));
    for (name, preset, element) in [
        (
            "20k_faces_x_400_frames/thesis_square",
            Preset::Thesis,
            ElementRule::Square,
        ),
        (
            "20k_faces_x_400_frames/thin_plate_square",
            Preset::ThinPlate,
            ElementRule::Square,
        ),
    ] {
        let o = options(preset, element);
        g.bench_function(name, |b| b.iter(|| analyze(&mesh, &o).unwrap()));
    }
    drop(mesh);
    // Strip elements walk the surface per face-frame: much slower, measured on fewer frames.
    let small = FlappingWing::blackbird_like(100, 200, 40)
        .unwrap()
        .to_mesh()
        .unwrap();
    g.throughput(Throughput::Elements((20_000 * 40) as u64));
    let o = options(Preset::ThinPlate, ElementRule::Strip);
    g.bench_function("20k_faces_x_40_frames/thin_plate_strip", |b| {
        b.iter(|| analyze(&small, &o).unwrap())
    });
    // 200,000 faces x 100 frames, posed on demand (the pose is part of the cost).
    let big = FlappingWing::blackbird_like(250, 800, 100).unwrap();
    g.throughput(Throughput::Elements((200_000 * 100) as u64));
    let o = options(Preset::Thesis, ElementRule::Square);
    g.bench_function("200k_faces_x_100_frames/posed_on_demand", |b| {
        b.iter(|| analyze_with(&big.topology, &big, big.timing(), &o, None).unwrap())
    });
    let big_mesh = big.to_mesh().unwrap();
    g.bench_function("200k_faces_x_100_frames/in_memory", |b| {
        b.iter(|| analyze(&big_mesh, &o).unwrap())
    });
    g.finish();
}

criterion_group!(benches, solver);
criterion_main!(benches);
