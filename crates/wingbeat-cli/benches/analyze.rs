//! The whole `wingbeat analyze` run, as a user starts it, on synthetic
//! flapping wings written to files first: reading the frames, the solve,
//! and writing summary.json and forces.csv (without plots). Face-frames per
//! second.
//!
//!     cargo bench -p wingbeat-cli --bench analyze
//!
//! - 20,000 faces x 400 frames as an OBJ sequence (742 MB of text), held
//!   in memory, and read frame by frame (`--stream`);
//! - 200,000 faces x 100 frames as a PC2 point cache with its base OBJ
//!   (the same wing in 240 MB of 32-bit floats; as OBJ text it would be
//!   about 1.9 GB), held in memory, and read frame by frame (`--stream`).

use std::path::Path;
use std::process::Command;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use wingbeat_core::synthetic::FlappingWing;

fn analyze(args: &[&str], out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_wingbeat"))
        .arg("analyze")
        .args(args)
        .args(["--flight-velocity", "4.36,0,0", "--mass", "0.043"])
        .args(["--no-plots", "--quiet", "--out"])
        .arg(out)
        .status()
        .expect("run wingbeat");
    assert!(status.success());
}

fn whole_run(c: &mut Criterion) {
    let tmp = tempfile::tempdir().expect("a temporary directory");
    let out = tmp.path().join("out");
    let mut g = c.benchmark_group("analyze");
    g.sample_size(10);

    let obj = tmp.path().join("obj");
    let wing = FlappingWing::blackbird_like(100, 200, 400).unwrap();
    let dt = wing.timing().dt.to_string();
    let mesh = wing.to_mesh().unwrap();
    wingbeat_formats::sequence::write_obj_sequence(&mesh, &obj, "wing").unwrap();
    drop(mesh);
    g.throughput(Throughput::Elements(20_000 * 400));
    let dir = obj.to_str().unwrap().to_string();
    g.bench_function("obj_20k_faces_x_400_frames", |b| {
        b.iter(|| analyze(&[&dir, "--dt", &dt], &out))
    });
    g.bench_function("obj_20k_faces_x_400_frames_streamed", |b| {
        b.iter(|| analyze(&[&dir, "--dt", &dt, "--stream"], &out))
    });
    std::fs::remove_dir_all(&obj).unwrap();

    let wing = FlappingWing::blackbird_like(250, 800, 100).unwrap();
    let dt = wing.timing().dt.to_string();
    let mesh = wing.to_mesh().unwrap();
    let pc2 = tmp.path().join("wing.pc2");
    let base = tmp.path().join("base.obj");
    std::fs::write(&pc2, wingbeat_formats::pc2::to_bytes(&mesh)).unwrap();
    let faces: Vec<&[u32]> = mesh.topology.faces().collect();
    let all: Vec<u32> = (0..faces.len() as u32).collect();
    let text = wingbeat_formats::obj::to_string(mesh.positions(0), &faces, &[("wing", &all)]);
    std::fs::write(&base, text).unwrap();
    drop(mesh);
    g.throughput(Throughput::Elements(200_000 * 100));
    let (pc2, base) = (pc2.to_str().unwrap(), base.to_str().unwrap());
    g.bench_function("pc2_200k_faces_x_100_frames", |b| {
        b.iter(|| analyze(&[pc2, "--base", base, "--dt", &dt], &out))
    });
    // The same cache read from the file frame by frame as the solver asks
    // (automatic above 1 GB of positions; this one is 0.48 GB).
    g.bench_function("pc2_200k_faces_x_100_frames_streamed", |b| {
        b.iter(|| analyze(&[pc2, "--base", base, "--dt", &dt, "--stream"], &out))
    });
    g.finish();
}

criterion_group!(benches, whole_run);
criterion_main!(benches);
