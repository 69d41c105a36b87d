//! Point caches read frame by frame (`CacheFile` as a `FrameSource`) give
//! what they give loaded whole, and a frame that cannot be read is named.

use std::path::Path;

use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::{analyze, analyze_with, AxisMap, FrameSource, SolveOptions, Timing};
use wingbeat_formats::sequence::LoadOptions;

fn wing() -> wingbeat_core::AnimatedMesh {
    FlappingWing::blackbird_like(3, 5, 12)
        .unwrap()
        .to_mesh()
        .unwrap()
}

fn load_options(dt: f64) -> LoadOptions {
    LoadOptions {
        scale: 0.01,
        flip_normals: false,
        // Not the identity, so that the map is applied frame by frame too.
        axes: AxisMap::from_up_forward("z", "-y").unwrap(),
        allow_gaps: false,
        timing: Timing { dt, periodic: true },
    }
}

fn write_base(dir: &Path, mesh: &wingbeat_core::AnimatedMesh) -> std::path::PathBuf {
    let files = wingbeat_formats::sequence::write_obj_sequence(mesh, dir, "base").unwrap();
    files[0].clone()
}

#[test]
fn every_frame_read_on_demand_is_the_loaded_frame_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = wing();
    let base = write_base(&tmp.path().join("base"), &mesh);
    let pc2 = tmp.path().join("w.pc2");
    std::fs::write(&pc2, wingbeat_formats::pc2::to_bytes(&mesh)).unwrap();
    let o = load_options(mesh.timing.dt);
    let (topology, cache) = wingbeat_formats::pc2::open(&pc2, &base, &o).unwrap();
    let held = cache.load(topology.clone(), o.timing).unwrap();
    assert_eq!(cache.frame_count(), 12);
    // What holding it would take: 24 bytes a point and frame.
    let points = held.topology.vertex_count() as u128;
    assert_eq!(cache.held_bytes(), points * 12 * 24);
    for k in [0, 5, 11, 3] {
        assert_eq!(&*cache.frame(k), held.positions(k), "frame {k}");
        let mut buf = vec![wingbeat_core::DVec3::ONE; 2];
        assert!(cache.frame_into(k, &mut buf));
        assert_eq!(buf, held.positions(k), "frame {k} into a buffer");
    }
    // Scaled and mapped, not the file's numbers: x forward comes from -y.
    let p = held.positions(4)[7];
    let q = mesh.positions(4)[7];
    assert!((p.x + 0.01 * q.y).abs() < 1e-8, "{p} from {q}");
    // The solver's results are the same, to the bit, held or streamed.
    let s = SolveOptions::default();
    let a = analyze(&held, &s).unwrap();
    let b = analyze_with(&topology, &cache, o.timing, &s, None).unwrap();
    assert!(cache.take_failure().is_none());
    for (x, y) in a.frames.iter().zip(&b.frames) {
        assert_eq!(x.forces.total(), y.forces.total());
    }
    assert_eq!(a.total_impulse(), b.total_impulse());
}

#[test]
fn an_mdd_read_on_demand_skips_its_rest_frame_as_loading_does() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = wing();
    let base = write_base(&tmp.path().join("base"), &mesh);
    let mdd = tmp.path().join("w.mdd");
    std::fs::write(&mdd, wingbeat_formats::mdd::to_bytes(&mesh, |p| p, true)).unwrap();
    let o = wingbeat_formats::mdd::MddOptions {
        scale: 1.0,
        flip_normals: false,
        axes: AxisMap::IDENTITY,
        dt: None,
        periodic: true,
    };
    let (topology, cache, timing, info) = wingbeat_formats::mdd::open(&mdd, &base, &o).unwrap();
    assert!(info.dropped_rest_frame);
    assert_eq!(cache.frame_count(), 12);
    let (held, _) = wingbeat_formats::mdd::read(&mdd, &base, &o).unwrap();
    assert_eq!(held.timing, timing);
    assert_eq!(topology.face_count(), held.topology.face_count());
    for k in 0..12 {
        assert_eq!(&*cache.frame(k), held.positions(k), "frame {k}");
    }
    // Frame 1 is the mesh's frame 1 (to f32), not the repeated frame 0.
    let d = cache.frame(1)[9] - mesh.positions(1)[9];
    assert!(d.length() < 1e-6, "{d}");
}

#[test]
fn a_cache_cut_short_after_it_was_opened_names_the_frame_it_could_not_read() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh = wing();
    let base = write_base(&tmp.path().join("base"), &mesh);
    let pc2 = tmp.path().join("w.pc2");
    let bytes = wingbeat_formats::pc2::to_bytes(&mesh);
    std::fs::write(&pc2, &bytes).unwrap();
    let o = load_options(mesh.timing.dt);
    let (topology, cache) = wingbeat_formats::pc2::open(&pc2, &base, &o).unwrap();
    // Another program shortens the file: the last two frames are gone.
    let frame_bytes = 12 * mesh.topology.vertex_count();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&pc2)
        .unwrap()
        .set_len((bytes.len() - 2 * frame_bytes) as u64)
        .unwrap();
    assert!(cache.frame(3).iter().all(|p| p.is_finite()));
    assert!(cache.take_failure().is_none());
    let e = analyze_with(&topology, &cache, o.timing, &SolveOptions::default(), None);
    assert!(e.is_err(), "the NaN of an unread frame is refused");
    let f = cache
        .take_failure()
        .expect("the failure is kept")
        .to_string();
    assert!(f.contains("w.pc2") && f.contains("reading frame 10"), "{f}");
    // Loaded whole, the same file is refused for its length by name.
    let e = wingbeat_formats::pc2::read(&pc2, &base, &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("w.pc2") && e.contains("bytes"), "{e}");
}
