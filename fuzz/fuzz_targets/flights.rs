//! Tables of several flights and templates of fixed points (CSV): read,
//! every sequence with as many times, channel values and markers as rows,
//! or refused with an error naming the file; never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use wingbeat_formats::flights::{parse_flights, parse_template, FlightColumns};

fuzz_target!(|text: &str| {
    let path = Path::new("fuzz.csv");
    let spec = FlightColumns {
        sequence: "seq",
        time: "t",
        channels: &["h", "p"],
    };
    match parse_flights(text, path, &spec) {
        Ok(t) => {
            for f in &t.flights {
                let rows = f.times.len();
                assert!(f.channels.iter().all(|c| c.len() == rows));
                assert_eq!(f.markers.len(), rows * t.names.len());
                let _ = wingbeat_mocap::timeline::on_grid(&f.times, 0.005)
                    .map(|frames| wingbeat_mocap::timeline::pieces(&frames, 10));
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz.csv")),
    }
    if let Err(e) = parse_template(text, path) {
        assert!(e.to_string().contains("fuzz.csv"));
    }
});
