//! Fuzz target `front_end`: see `lmi::fuzzing::front_end` for the input and the invariant.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lmi::fuzzing::front_end(data));
