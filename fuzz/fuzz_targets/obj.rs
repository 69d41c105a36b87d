//! An OBJ frame: parsed, or refused with an error naming the file; parsed
//! polygons index existing vertices and every vertex is finite.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let path = Path::new("fuzz.obj");
    match wingbeat_formats::obj::parse(text, path) {
        Ok(f) => {
            assert!(f.vertices.iter().all(|v| v.is_finite()));
            for face in &f.faces {
                assert!(face.len() >= 3);
                assert!(face.iter().all(|&i| (i as usize) < f.vertices.len()));
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz.obj")),
    }
});
