//! Reading an OBJ sequence, the first stage of `wingbeat analyze` on
//! frames exported from Blender, in face-frames per second.
//!
//!     cargo bench -p wingbeat-formats --bench read

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::{AxisMap, Timing};
use wingbeat_formats::sequence::{read_obj_sequence, write_obj_sequence, LoadOptions};

fn read(c: &mut Criterion) {
    let mut g = c.benchmark_group("read");
    g.sample_size(10);
    // 20,000 faces x 100 frames: 185 MB of OBJ text, as wingbeat writes it
    // (17 significant digits per coordinate).
    let wing = FlappingWing::blackbird_like(100, 200, 100).unwrap();
    let mesh = wing.to_mesh().unwrap();
    let dir = tempfile::tempdir().unwrap();
    write_obj_sequence(&mesh, dir.path(), "wing").unwrap();
    let options = LoadOptions {
        scale: 1.0,
        flip_normals: false,
        axes: AxisMap::IDENTITY,
        allow_gaps: false,
        timing: Timing {
            dt: mesh.timing.dt,
            periodic: true,
        },
    };
    g.throughput(Throughput::Elements((20_000 * 100) as u64));
    g.bench_function("obj_sequence/20k_faces_x_100_frames", |b| {
        b.iter(|| read_obj_sequence(dir.path(), &options).unwrap())
    });
    g.finish();
}

criterion_group!(benches, read);
criterion_main!(benches);
