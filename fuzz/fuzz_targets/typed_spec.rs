//! Fuzz target `typed_spec`: see `lmi::fuzzing::typed_spec` for the input and the invariant.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lmi::fuzzing::typed_spec(data));
