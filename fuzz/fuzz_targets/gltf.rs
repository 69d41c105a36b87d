//! glTF or GLB bytes evaluated at 30 frames/s: an animated mesh of finite
//! positions, or an error naming the file (the reader's guard turns the
//! glTF crate's panics into errors).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use wingbeat_formats::gltf::{gltf_axes, GltfOptions};

fuzz_target!(|bytes: &[u8]| {
    let options = GltfOptions {
        animation: None,
        mesh_name: None,
        fps: Some(30.0),
        periodic: true,
        scale: 1.0,
        flip_normals: false,
        axes: gltf_axes(),
    };
    // A path in a directory with no files, so that external buffers are
    // not found rather than read from wherever the fuzzer runs.
    let path = Path::new("/nonexistent-wingbeat-fuzz/fuzz.glb");
    match wingbeat_formats::gltf::parse(bytes, path, &options) {
        Ok((mesh, _)) => {
            for k in 0..mesh.frame_count() {
                assert!(mesh.positions(k).iter().all(|p| p.is_finite()));
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz.glb")),
    }
});
