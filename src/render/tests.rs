//! Unit tests of the render loop's pass planning and wavelength numbers.

use super::*;

#[test]
fn every_prefix_of_a_pixels_wavelength_numbers_is_stratified() {
    for pixel in [0u64, 17, 123_456] {
        for n in [1u32, 2, 4, 16, 64] {
            let mut strata = vec![0u32; n as usize];
            for i in 0..n {
                let u = wavelength_u(9, pixel, i);
                assert!((0.0..1.0).contains(&u));
                // Rotated strata: each of the n cells of [r, r + 1) mod 1 gets one number.
                let r = wavelength_u(9, pixel, 0);
                let cell = (((u - r).rem_euclid(1.0)) * n as f32 + 1e-4) as usize % n as usize;
                strata[cell] += 1;
            }
            assert!(strata.iter().all(|&c| c == 1), "pixel {pixel}, {n} samples: {strata:?}");
        }
    }
}

/// The passes a render of `spp` at `pixels` takes without a time limit.
fn passes(spp: u32, pixels: u64) -> Vec<u32> {
    let (mut done, mut last, mut out) = (0, 0, Vec::new());
    loop {
        last = next_pass(done, spp, last, 0.0, f64::INFINITY, pixels);
        if last == 0 {
            return out;
        }
        out.push(last);
        done += last;
    }
}

/// The passes of an adaptive render of at most `spp` with `active` pixels going, as
/// `render_progressive` plans them: each entry (pass size, whether the stopping test runs
/// after it).
fn adaptive_plan(spp: u32, min_spp: u32, active: u64) -> Vec<(u32, bool)> {
    let (mut done, mut target, mut v) = (0, min_spp.clamp(1, spp), vec![]);
    loop {
        let p = next_adaptive_pass(done, target, 0.0, f64::INFINITY, active, 0);
        if p == 0 {
            break v;
        }
        done += p;
        let test = done == target && done >= 2;
        v.push((p, test));
        if done == target {
            target = (2 * done).min(spp);
        }
    }
}

#[test]
fn adaptive_passes_reach_the_minimum_then_double_and_test_at_the_targets() {
    let sizes = |plan: Vec<(u32, bool)>| plan.iter().map(|p| p.0).collect::<Vec<_>>();
    let tests_at = |plan: Vec<(u32, bool)>| {
        let mut done = 0;
        plan.iter()
            .filter_map(|&(p, t)| {
                done += p;
                t.then_some(done)
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(sizes(adaptive_plan(256, 16, 1000)), [1, 1, 2, 4, 8, 16, 32, 64, 128]);
    assert_eq!(tests_at(adaptive_plan(256, 16, 1000)), [16, 32, 64, 128, 256]);
    assert_eq!(tests_at(adaptive_plan(100, 16, 1000)), [16, 32, 64, 100]);
    // One sample cannot be tested: the first test is at 2.
    assert_eq!(tests_at(adaptive_plan(8, 1, 1000)), [2, 4, 8]);
    assert_eq!(tests_at(adaptive_plan(8, 16, 1000)), [8]);
    // A full image of 1920 × 1080 is capped at 2 spp per pass, and still tests at the
    // targets only.
    let big = 1920 * 1080;
    assert!(adaptive_plan(64, 16, big)
        .iter()
        .all(|&(p, _)| p as u64 * big <= PASS_SAMPLES));
    assert_eq!(tests_at(adaptive_plan(64, 16, big)), [16, 32, 64]);
    // No active pixel: done.
    assert_eq!(next_adaptive_pass(16, 32, 0.0, f64::INFINITY, 0, 0), 0);
    // With a time limit: what fits at the measured speed (1 s for 1000 samples, 10 s left,
    // 100 pixels going: 100 spp), and nothing once the time is up.
    assert_eq!(next_adaptive_pass(128, 1024, 1.0, 11.0, 100, 1000), 100);
    assert_eq!(next_adaptive_pass(128, 1024, 11.0, 11.0, 100, 1000), 0);
    // The first pass is 1 spp, whatever the minimum, so the speed is known early.
    assert_eq!(next_adaptive_pass(0, 64, 0.0, 0.5, 1000, 0), 1);
}

#[test]
fn untimed_passes_double_up_to_the_cap() {
    // 256 × 256: 1, 2, 4, … up to 64 spp a pass (PASS_SAMPLES), the last one what remains.
    assert_eq!(passes(16, 65536), [1, 2, 4, 8, 1]);
    assert_eq!(passes(200, 65536), [1, 2, 4, 8, 16, 32, 64, 64, 9]);
    // Full HD: 2 spp a pass; huge and tiny images stay within 1..=1024.
    assert_eq!(passes(5, 1920 * 1080), [1, 2, 2]);
    assert_eq!(passes(3, 1 << 30), [1, 1, 1]);
    assert_eq!(passes(3000, 4), [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 953]);
    assert_eq!(passes(1, 100), [1]);
    assert!(passes(0, 100).is_empty());
}

#[test]
fn timed_passes_double_within_the_time_left() {
    // 1 spp first, then doubling while the time per sample (0.01 s) leaves room.
    assert_eq!(next_pass(0, 1000, 0, 0.0, 10.0, 100), 1);
    assert_eq!(next_pass(1, 1000, 1, 0.01, 10.0, 100), 2);
    assert_eq!(next_pass(3, 1000, 2, 0.03, 10.0, 100), 4);
    // Only 50 samples fit in the 0.5 s left; none once the time is up.
    assert_eq!(next_pass(950, 100_000, 512, 9.5, 10.0, 100), 50);
    assert_eq!(next_pass(1000, 100_000, 512, 10.0, 10.0, 100), 0);
    // Never more than remain, nor than the pass cap (1024 spp, PASS_SAMPLES).
    assert_eq!(next_pass(998, 1000, 512, 0.1, 10.0, 100), 2);
    assert_eq!(next_pass(10, 100_000, 1000, 0.0001, 1e9, 100), 1024);
    assert_eq!(next_pass(10, 100_000, 1000, 0.0001, 1e9, 1 << 20), 4);
}
