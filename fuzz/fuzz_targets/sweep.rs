//! Sweep files (TOML): checked, or refused with an error naming the file;
//! never a panic. A checked sweep's fingerprint and table are made (no
//! case is run: that is the solver's target).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    // A base file named in the text is looked for in a directory that
    // does not exist, so that the target reads nothing from the disk.
    match wingbeat::sweep::Sweep::from_toml(text, "fuzz.toml", Path::new("/nonexistent-fuzz-dir")) {
        Ok(s) => {
            assert!(!s.is_empty() && s.len() <= wingbeat::sweep::MAX_CASES);
            let _ = s.fingerprint();
            let _ = s.table(&[]).csv();
        }
        Err(e) => assert!(format!("{e:#}").starts_with("fuzz.toml")),
    }
});
