//! A C3D file written with c3dio reads back through our reader.

mod common;

use wingbeat_formats::marker_files::{read, MarkerFormat};

#[test]
fn c3d_points_labels_rate_and_gaps_read_back() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("trial.c3d");
    let frames = 5;
    common::write_c3d(&path, &["wrist", "tip"], frames, |k, m| {
        let k = k as f32;
        match m {
            0 => ([k, 1.0, 2.0], 0.5),
            _ => ([10.0, 20.0 + k, 30.0], if k == 2.0 { -1.0 } else { 0.5 }),
        }
    });
    let s = read(&path, Some(MarkerFormat::C3d), &[], None).unwrap();
    assert_eq!(s.names, vec!["wrist", "tip"]);
    assert_eq!(s.frames(), frames);
    assert!((s.dt - 0.005).abs() < 1e-9);
    assert_eq!(s.get(3, 0).unwrap().x, 3.0);
    assert!(s.get(2, 1).is_none(), "negative residual = untracked");
    assert_eq!(s.get(4, 1).unwrap().y, 24.0);
    // Not a C3D file: a clear error naming it.
    std::fs::write(tmp.path().join("bad.c3d"), b"not a c3d").unwrap();
    let e = read(&tmp.path().join("bad.c3d"), None, &[], None).unwrap_err();
    assert!(
        e.to_string().contains("bad.c3d") && e.to_string().contains("C3D"),
        "{e}"
    );
}
