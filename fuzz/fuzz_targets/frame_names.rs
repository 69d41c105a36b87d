//! The file names of an OBJ sequence (one per line): the holes in their
//! frame numbering are found without a panic, each a non-empty run of
//! numbers between two files' numbers, named like its neighbours; a number
//! given twice is an error naming a file.
#![no_main]

use std::path::PathBuf;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let mut files: Vec<PathBuf> = text
        .lines()
        .filter(|l| !l.is_empty() && !l.contains('/'))
        .map(|l| PathBuf::from("frames").join(l))
        .collect();
    files.sort_by(|a, b| {
        wingbeat_formats::sequence::natural_cmp(&a.to_string_lossy(), &b.to_string_lossy())
    });
    match wingbeat_formats::sequence::missing_frames(&files) {
        Ok(gaps) => {
            for g in &gaps {
                assert!(g.first <= g.last);
                assert!(g.file.starts_with("frames"));
            }
            let _ = wingbeat_formats::sequence::describe_gaps(&gaps);
        }
        Err(e) => assert!(e.to_string().starts_with("frames")),
    }
});
