//! Replays the fuzzers' committed inputs on the stable toolchain: every file of
//! `fuzz/corpus/TARGET/` (the seed corpora) and of `tests/fuzz_regressions/TARGET/` (inputs
//! that once crashed, hung or exhausted memory under `cargo fuzz run TARGET`) goes through the
//! same entry point as the fuzz target (`lancer::fuzzing`), which must return, not panic.

use std::path::Path;

/// A fuzz target's entry point: true when the input was accepted.
type Entry = fn(&[u8]) -> bool;

/// The fuzz targets and their entry points.
const TARGETS: &[(&str, Entry)] = &[
    ("scene", lancer::fuzzing::scene),
    ("mesh_obj", lancer::fuzzing::mesh_obj),
    ("mesh_ply", lancer::fuzzing::mesh_ply),
    ("mesh_gltf", lancer::fuzzing::mesh_gltf),
    ("volume_nrrd", lancer::fuzzing::volume_nrrd),
    ("expr", lancer::fuzzing::expr),
    ("image", lancer::fuzzing::image),
    ("film_state", lancer::fuzzing::film_state),
    ("scene_mitsuba", lancer::fuzzing::scene_mitsuba),
    ("scene_pbrt", lancer::fuzzing::scene_pbrt),
];

/// Runs `entry` on every file of `dir` (if it exists); returns (files, accepted).
fn replay(dir: &Path, entry: Entry) -> (usize, usize) {
    let Ok(list) = std::fs::read_dir(dir) else {
        return (0, 0);
    };
    let mut paths: Vec<_> = list.map(|e| e.unwrap().path()).filter(|p| p.is_file()).collect();
    paths.sort();
    let mut accepted = 0;
    for p in &paths {
        let bytes = std::fs::read(p).unwrap();
        let t = std::time::Instant::now();
        if entry(&bytes) {
            accepted += 1;
        }
        assert!(
            t.elapsed().as_secs_f64() < 20.0,
            "{} took {:.1} s",
            p.display(),
            t.elapsed().as_secs_f64()
        );
    }
    (paths.len(), accepted)
}

#[test]
fn every_committed_fuzz_input_is_handled_without_a_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (target, entry) in TARGETS {
        let (n, ok) = replay(&root.join("fuzz/corpus").join(target), *entry);
        assert!(n > 0, "no seed corpus for {target}");
        // The seeds hold valid files of each format: some are accepted.
        assert!(ok > 0, "{target}: none of the {n} seeds is accepted");
        let (r, _) = replay(&root.join("tests/fuzz_regressions").join(target), *entry);
        eprintln!("{target}: {n} seeds ({ok} accepted), {r} regression inputs");
    }
}

/// Found by `cargo fuzz run image` (out of memory): a 611-byte OpenEXR file whose header
/// declares an image of 3 GB. It is now refused from its header, before any allocation.
#[test]
fn an_exr_header_larger_than_its_file_can_hold_is_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let input = std::fs::read(root.join("tests/fuzz_regressions/image/exr-header-3gb-oom")).unwrap();
    assert_eq!(input[0], 1, "the selector byte picks OpenEXR");
    let path = std::env::temp_dir().join(format!("lancer-oom-{}.exr", std::process::id()));
    std::fs::write(&path, &input[1..]).unwrap();
    let e = lancer::image::Image::load(&path).unwrap_err().to_string();
    std::fs::remove_file(&path).unwrap();
    // 134,217,732 × 29 pixels: past the size limit, refused before the 3 GB buffer.
    assert!(e.contains("unsupported image size 134217732 × 29"), "{e}");
    // Within the size limit but more than its bytes can hold: refused too.
    let mut small = input[1..].to_vec();
    let tiny = std::env::temp_dir().join(format!("lancer-oom-small-{}.exr", std::process::id()));
    // Rewrite the data window's x max (134217731) to 8191: 8192 × 29 pixels in 610 bytes is
    // still within the codecs' reach, so only the limit check applies; the header's other
    // sizes are left as the fuzzer made them.
    if let Some(i) = small.windows(4).position(|w| w == 134217731u32.to_le_bytes()) {
        small[i..i + 4].copy_from_slice(&8191u32.to_le_bytes());
        std::fs::write(&tiny, &small).unwrap();
        // Whatever it gives, it returns (an error or an image) without a panic.
        let _ = lancer::image::Image::load(&tiny);
        std::fs::remove_file(&tiny).unwrap();
    }
}

/// Found by `cargo fuzz run film_state` (out of memory): a state file whose EXR header
/// declares more than the file can hold. `--resume` and `lancer merge` refuse it from its
/// header.
#[test]
fn a_film_state_header_larger_than_its_file_can_hold_is_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let input = std::fs::read(root.join("tests/fuzz_regressions/film_state/state-header-oom")).unwrap();
    let path = std::env::temp_dir().join(format!("lancer-state-oom-{}.exr", std::process::id()));
    std::fs::write(&path, &input).unwrap();
    let e = lancer::film::state::read(&path).unwrap_err().to_string();
    std::fs::remove_file(&path).unwrap();
    assert!(e.contains("not a lancer film state"), "{e}");
    assert!(
        e.contains("unsupported image size") || e.contains("more than a file of"),
        "{e}"
    );
}

/// Found by `cargo fuzz run scene_pbrt` (timeout): 1.9 KB of pbrt whose `loopsubdiv` asks for
/// 9 levels, a million triangles from a tetrahedron. That is legitimate (about 2 s in a release
/// build), so it is not refused by default; it counts against the triangle limit, which stops
/// it at once when lowered, at the shape's line.
#[test]
fn a_deep_loop_subdivision_counts_against_the_triangle_limit() {
    use lancer::scene::{import, Limit, LoadOptions};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let input = root.join("tests/fuzz_regressions/scene_pbrt/timeout-loopsubdiv-levels-9.pbrt");
    let mut opts = LoadOptions::default();
    opts.limits.set(Limit::Triangles, 1 << 18).unwrap();
    let t = std::time::Instant::now();
    let e = import::load_any(&input, &opts, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(t.elapsed().as_secs_f64() < 2.0);
    assert!(
        e.contains("levels-9.pbrt:19:3") && e.contains("1,048,580 triangles"),
        "{e}"
    );
    assert!(e.contains("--limit triangles=N"), "{e}");
}
