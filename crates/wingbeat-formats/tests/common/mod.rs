//! Helpers shared by the integration tests (each test binary uses some).
#![allow(dead_code)]

mod c3d;
#[allow(unused_imports)] // Not every test binary writes C3D files.
pub use c3d::write_c3d;

/// The frames of points in a truth file that Blender or Pixar's USD library
/// wrote (`"frames": [[[x, y, z], ...], ...]`, z up with the bird facing
/// -y), mapped by hand to wingbeat's axes: x = -y, y = z, z = -x.
pub fn z_up_frames(truth: &serde_json::Value) -> Vec<Vec<glam::DVec3>> {
    let num = |x: &serde_json::Value| x.as_f64().unwrap();
    truth["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|frame| {
            frame
                .as_array()
                .unwrap()
                .iter()
                .map(|p| glam::DVec3::new(-num(&p[1]), num(&p[2]), -num(&p[0])))
                .collect()
        })
        .collect()
}
