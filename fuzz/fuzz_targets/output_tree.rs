//! Fuzz target `output_tree`: `rover_io::untrusted::parse("output_tree", data)` must return, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = rover_io::untrusted::parse("output_tree", data);
});
