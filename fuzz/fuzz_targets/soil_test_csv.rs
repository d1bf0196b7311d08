//! Fuzz target `soil_test_csv`: `rover_io::untrusted::parse("soil_test_csv", data)` must return, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = rover_io::untrusted::parse("soil_test_csv", data);
});
