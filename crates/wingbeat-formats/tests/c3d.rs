//! A C3D file written with c3dio reads back through our reader.

use wingbeat_formats::markers::{read, MarkerFormat};

#[test]
fn c3d_points_labels_rate_and_gaps_read_back() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("trial.c3d");
    let mut c3d = c3dio::C3d::new();
    for g in [
        "POINT",
        "ANALOG",
        "EVENT",
        "EVENT_CONTEXT",
        "FORCE_PLATFORM",
        "MANUFACTURER",
        "SEG",
    ] {
        c3d.parameters.insert_group(g, String::new());
    }
    let frames = 5;
    let mut g = grid::Grid::new(frames, 2);
    for k in 0..frames {
        let mut a = c3dio::data::MarkerPoint::new(k as f32, 1.0, 2.0);
        a.residual = 0.5;
        let mut b = c3dio::data::MarkerPoint::new(10.0, 20.0 + k as f32, 30.0);
        b.residual = if k == 2 { -1.0 } else { 0.5 };
        g[(k, 0)] = a;
        g[(k, 1)] = b;
    }
    c3d.points.points = g;
    c3d.points.labels = vec!["wrist".into(), "tip".into()];
    c3d.points.frame_rate = 200.0;
    c3d.points.first_frame = 1;
    c3d.points.last_frame = frames as u16;
    c3d.points.scale_factor = 1.0;
    c3d.points.format = c3dio::DataFormat::Float;
    c3d.write_path(path.clone()).unwrap();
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
