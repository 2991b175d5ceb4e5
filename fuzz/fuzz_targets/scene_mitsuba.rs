//! Fuzz target: `lancer::fuzzing::scene_mitsuba` (see src/fuzzing.rs). Run: `cargo fuzz run scene_mitsuba`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = lancer::fuzzing::scene_mitsuba(data);
});
