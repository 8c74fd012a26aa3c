//! Fuzz target `data_json`: see `lmi::fuzzing::data_json` for the input and the invariant.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lmi::fuzzing::data_json(data));
