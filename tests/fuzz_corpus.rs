//! The fuzz corpus as a regression test: every input committed under
//! `fuzz/corpus/<target>/` (the minimised corpus of the campaigns and every crasher
//! they found, see fuzz/README.md) replayed through the target's invariant in
//! `lmi::fuzzing`, on stable and without libFuzzer. A crasher that comes back fails
//! here with its file name.

mod common;

fn replay(target: &str, run: fn(&[u8])) {
    let dir = common::root().join("fuzz/corpus").join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{}: empty corpus", dir.display());
    for f in &files {
        let data = std::fs::read(f).unwrap();
        let caught = std::panic::catch_unwind(|| run(&data));
        assert!(caught.is_ok(), "{}: the invariant fails", f.display());
    }
}

#[test]
fn front_end_corpus() {
    replay("front_end", lmi::fuzzing::front_end);
}

#[test]
fn typed_spec_corpus() {
    replay("typed_spec", lmi::fuzzing::typed_spec);
}

#[test]
fn data_json_corpus() {
    replay("data_json", lmi::fuzzing::data_json);
}

#[cfg(feature = "simulate")]
#[test]
fn friction_inputs_corpus() {
    replay("friction_inputs", lmi::fuzzing::friction_inputs);
}
