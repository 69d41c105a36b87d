//! A C3D file (the bytes written to a file, as the reader takes a path):
//! a marker set with a positive frame interval and finite or missing
//! (NaN) positions, or an error naming the file (the reader's guard turns
//! the c3dio crate's panics into errors).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let dir = std::env::temp_dir().join(format!("wingbeat-fuzz-c3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("fuzz.c3d");
    std::fs::write(&path, bytes).unwrap();
    match wingbeat_formats::marker_files::read_c3d(&path) {
        Ok(s) => {
            assert!(s.dt.is_finite() && s.dt > 0.0);
            assert!(s.data.iter().all(|p| p.is_finite() || p.is_nan()));
        }
        Err(e) => assert!(e.to_string().contains("fuzz.c3d")),
    }
});
