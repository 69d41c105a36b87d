//! A USD stage (the bytes written to a file, as the reader takes a path):
//! an animated mesh of finite positions, or an error naming the file.
//! openusd 0.6 ends the process on some damaged crate files (an allocation
//! sized by an unchecked count): this target finds those at once; the
//! command line reads stages in a process of its own for that reason.
#![no_main]

use libfuzzer_sys::fuzz_target;
use wingbeat_formats::usd::UsdOptions;

fuzz_target!(|bytes: &[u8]| {
    // Text or crate files by their first bytes, as a user's extension would say.
    let ext = if bytes.starts_with(b"PXR-USDC") {
        "usdc"
    } else {
        "usda"
    };
    let dir = std::env::temp_dir().join(format!("wingbeat-fuzz-usd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("fuzz.{ext}"));
    std::fs::write(&path, bytes).unwrap();
    let options = UsdOptions {
        mesh_name: None,
        fps: Some(24.0),
        periodic: true,
        scale: None,
        flip_normals: false,
        axes: None,
    };
    match wingbeat_formats::usd::read(&path, &options) {
        Ok((mesh, _)) => {
            for k in 0..mesh.frame_count() {
                assert!(mesh.positions(k).iter().all(|p| p.is_finite()));
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz.usd")),
    }
});
