//! Scenario files (TOML), of a bird and of an angle-driven wing: parsed and
//! checked, or refused with an error; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    if let Err(e) = wingbeat_bird::Scenario::from_toml(text) {
        assert!(!e.to_string().is_empty());
    }
    if let Err(e) = wingbeat_wing::WingScenario::from_toml(text) {
        assert!(!e.to_string().is_empty());
    }
});
