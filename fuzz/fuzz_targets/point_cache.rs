//! PC2 bytes, parsed whole: finite positions of the header's size, or an
//! error naming the file.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let path = Path::new("fuzz.pc2");
    match wingbeat_formats::pc2::parse(bytes, path) {
        Ok((points, frames, positions)) => {
            assert_eq!(positions.len(), points * frames);
            assert!(positions.iter().all(|p| p.is_finite()));
        }
        Err(e) => assert!(e.to_string().contains("fuzz.pc2")),
    }
});
