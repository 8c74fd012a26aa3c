//! Fuzz target `friction_inputs`: see `lmi::fuzzing::friction_inputs` for the input and the invariant.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lmi::fuzzing::friction_inputs(data));
