//! Marker files: a CSV of trajectories and a DLTdv `xyzpts` file, each
//! read into a marker set or refused with an error naming the file.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let path = Path::new("fuzz.csv");
    if let Err(e) = wingbeat_formats::marker_files::parse_csv(text, path, Some(100.0)) {
        assert!(e.to_string().contains("fuzz.csv"));
    }
    if let Err(e) = wingbeat_formats::marker_files::parse_csv(text, path, None) {
        assert!(e.to_string().contains("fuzz.csv"));
    }
    let names = ["shoulder".to_string(), "wrist".to_string()];
    if let Err(e) = wingbeat_formats::marker_files::parse_dltdv(text, path, &names, 250.0) {
        assert!(e.to_string().contains("fuzz.csv"));
    }
});
