//! Coefficient tables and planform outlines (CSV): read, with finite values
//! at every angle for a table, or refused with an error naming the file.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let path = Path::new("fuzz.csv");
    match wingbeat_formats::coefficients::parse_table(text, path) {
        Ok(table) => {
            let model = wingbeat_core::CoefficientModel::Table(table);
            for i in -360..=360 {
                let a = (i as f64).to_radians() * 0.5;
                let (cl, cd) = model.eval(a);
                assert!(cl.is_finite() && cd.is_finite(), "{a}: {cl} {cd}");
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz.csv")),
    }
    if let Err(e) = wingbeat_formats::scenario::parse_outline(text, path) {
        assert!(e.to_string().contains("fuzz.csv"));
    }
});
