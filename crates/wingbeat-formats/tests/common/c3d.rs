//! A C3D writer for tests (c3dio), shared by the formats and command-line
//! tests.

use std::path::Path;

/// Writes a C3D file with c3dio: `frames` frames of the markers `labels`
/// at 200 Hz, float data, where `point(k, m)` gives marker `m`'s position
/// and residual at frame `k` (a negative residual marks it untracked).
pub fn write_c3d(
    path: &Path,
    labels: &[&str],
    frames: usize,
    point: impl Fn(usize, usize) -> ([f32; 3], f32),
) {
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
    let mut g = grid::Grid::new(frames, labels.len());
    for k in 0..frames {
        for m in 0..labels.len() {
            let ([x, y, z], residual) = point(k, m);
            let mut p = c3dio::data::MarkerPoint::new(x, y, z);
            p.residual = residual;
            g[(k, m)] = p;
        }
    }
    c3d.points.points = g;
    c3d.points.labels = labels.iter().map(|s| s.to_string()).collect();
    c3d.points.frame_rate = 200.0;
    c3d.points.first_frame = 1;
    c3d.points.last_frame = frames as u16;
    c3d.points.scale_factor = 1.0;
    c3d.points.format = c3dio::DataFormat::Float;
    c3d.write_path(path.to_path_buf()).unwrap();
}
