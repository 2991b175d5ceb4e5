//! Scene-parser robustness: thousands of random corruptions of valid scene files (byte edits,
//! deleted and duplicated lines, truncation) must each load or fail with an error, never
//! panic. (A property-based stand-in for a coverage-guided fuzzer, run on every `cargo test`.)

use proptest::prelude::*;

const SOURCES: [&str; 5] = [
    include_str!("../scenes/example.toml"),
    include_str!("../scenes/cornell.toml"),
    include_str!("../scenes/implicit-csg.toml"),
    include_str!("../scenes/metaballs-glass.toml"),
    SPECTRAL,
];

/// Every spectral construct of the format in one scene (rendered spectrally).
const SPECTRAL: &str = r#"
[camera]
type = "perspective"
origin = [0.0, 1.0, 4.0]
target = [0.0, 0.5, 0.0]
[film]
width = 8
height = 6
spectral = true
[integrator]
type = "path"
max_depth = 6
[materials.prism]
type = "dielectric"
ior = "SF11"
thin_film = { thickness = 250.0, ior = 1.38 }
[materials.flint]
type = "rough_dielectric"
ior = { cauchy = [1.5046, 0.0042] }
alpha = 0.1
[materials.custom]
type = "dielectric"
ior = { sellmeier = { B = [1.03961212, 0.231792344, 1.01046945], C = [0.00600069867, 0.0200179144, 103.560653] } }
[materials.bubble]
type = "thin_dielectric"
ior = 1.33
thickness = 400.0
[materials.metal]
type = "conductor"
preset = "Au"
alpha = 0.2
thin_film = { thickness = 320.0, ior = 1.6 }
[materials.plastic]
type = "plastic"
diffuse = [0.2, 0.4, 0.7]
thin_film = { thickness = 500.0 }
[[shapes]]
type = "sphere"
center = [0.0, 0.5, 0.0]
radius = 0.5
material = "prism"
[[shapes]]
type = "sphere"
center = [1.2, 0.5, 0.0]
radius = 0.4
material = "bubble"
[[shapes]]
type = "cube"
material = "metal"
to_world = [{ scale = 0.3 }, { translate = [-1.2, 0.3, 0.0] }]
[[shapes]]
type = "plane"
normal = [0.0, 1.0, 0.0]
material = "plastic"
[[shapes]]
type = "rectangle"
emission = { type = "blackbody", temperature = 3200.0, scale = 10.0 }
to_world = [{ rotate = { axis = [1.0, 0.0, 0.0], angle = 90.0 } }, { translate = [0.0, 3.0, 0.0] }]
[[shapes]]
type = "sphere"
center = [0.0, 2.0, 1.5]
radius = 0.1
emission = { wavelengths = [400.0, 500.0, 600.0, 700.0], values = [1.0, 2.0, 2.0, 1.0] }
[[lights]]
type = "point"
position = [1.0, 2.0, 1.0]
intensity = { type = "F11", scale = 2.0 }
[[lights]]
type = "constant"
radiance = { type = "D65", scale = 0.2 }
"#;

/// Characters that matter to TOML and to our validators.
const ALPHABET: &[u8] = b"[]{}=\",.#-+0123456789eEnaifxyz \n\t'_\\";

fn mutate(src: &str, edits: &[(usize, usize, u8)]) -> String {
    let mut bytes = src.as_bytes().to_vec();
    for &(kind, pos, b) in edits {
        if bytes.is_empty() {
            break;
        }
        let pos = pos % bytes.len();
        let c = ALPHABET[b as usize % ALPHABET.len()];
        match kind % 5 {
            0 => bytes[pos] = c,
            1 => {
                bytes.insert(pos, c);
            }
            2 => {
                bytes.remove(pos);
            }
            3 => bytes.truncate(pos),
            _ => {
                // Duplicate or delete the line holding `pos`.
                let start = bytes[..pos].iter().rposition(|&x| x == b'\n').map_or(0, |i| i + 1);
                let end = bytes[pos..]
                    .iter()
                    .position(|&x| x == b'\n')
                    .map_or(bytes.len(), |i| pos + i + 1);
                let line: Vec<u8> = bytes[start..end].to_vec();
                if b % 2 == 0 {
                    bytes.splice(start..start, line);
                } else {
                    bytes.drain(start..end);
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]
    #[test]
    fn corrupted_scenes_never_panic(which in 0usize..5, edits in prop::collection::vec((0usize..5, 0usize..100_000, 0u8..255), 1..6)) {
        let text = mutate(SOURCES[which], &edits);
        match lancer::scene::load_str(&text, "fuzz.toml".as_ref()) {
            Ok(scene) => {
                // A scene that loads must also render (tiny, so this stays fast).
                let mut scene = scene;
                scene.set_resolution(4, 3);
                let opts = lancer::render::RenderOptions::new(1, 1, 0);
                let out = lancer::render::render(&scene, &opts, &std::sync::atomic::AtomicBool::new(false), &|_| {}).unwrap();
                prop_assert!(out.film.mean().is_finite());
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("fuzz.toml:"), "{msg}");
            }
        }
    }
}

/// Characters of the expression language, and some that are not.
const EXPR_ALPHABET: &[u8] = b"xyz0123456789.e+-*/^(),  sqrtabsincoexplgmnp_#";

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, rng_seed: proptest::test_runner::RngSeed::Fixed(12), ..ProptestConfig::default() })]
    /// Random expressions parse or give an error; those that compile evaluate in every number
    /// type without panicking, and the interval range contains the f32 value at the box centre.
    #[test]
    fn random_expressions_never_panic(bytes in prop::collection::vec(0u8..255, 1..40)) {
        let src: String = bytes.iter().map(|b| EXPR_ALPHABET[*b as usize % EXPR_ALPHABET.len()] as char).collect();
        let params = std::collections::HashMap::from([("p".to_string(), 0.5)]);
        if let Ok(e) = lancer::shape::implicit::expr::parse(&src, &params) {
            if let Ok(prog) = lancer::shape::implicit::program::Program::compile(&e) {
                let c = lancer::math::Vec3A::new(0.25, -0.5, 0.75);
                let b = lancer::math::Aabb::from_points(c - lancer::math::Vec3A::splat(0.1), c + lancer::math::Vec3A::splat(0.1));
                let v = prog.value(c) as f64;
                let r = prog.range(&b);
                let _ = prog.value_grad(c);
                let _ = prog.gradient_bound(&b);
                if v.is_finite() && r.lo.is_finite() && r.hi.is_finite() {
                    let slack = 1e-4 * (1.0 + v.abs());
                    prop_assert!(r.lo - slack <= v && v <= r.hi + slack, "{src}: {v} outside {r:?}");
                }
            }
        }
    }
}

/// The spectral source is itself a valid scene (so its corruptions start from one).
#[test]
fn the_spectral_source_loads_and_renders() {
    let mut s = lancer::scene::load_str(SPECTRAL, "spectral.toml".as_ref()).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.film.spectral);
    s.set_resolution(8, 6);
    let opts = lancer::render::RenderOptions::new(2, 1, 0);
    let out = lancer::render::render(&s, &opts, &std::sync::atomic::AtomicBool::new(false), &|_| {}).unwrap();
    assert!(out.film.mean().is_finite() && out.film.mean().max_component() > 0.0);
    assert_eq!(out.film.rejected, 0);
}
