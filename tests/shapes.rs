//! Whole renders of the disk and cylinder shapes against closed-form answers, with the path,
//! direct and BDPT integrators: the irradiance an emissive disk, and the inside of an emissive
//! cylinder, give a point of a diffuse floor; and how much of the image a cylinder covers,
//! seen end-on and side-on, against its exact perspective projection.
//!
//! Every tolerance is 4 standard errors measured from independent seeds, plus a small
//! relative term for what the scenes approximate (the pixel footprint, f32).

mod common;
use common::{mean_and_se, render_scene, scene};
use std::f64::consts::PI;

/// Path tracing, direct lighting, and BDPT (whose light subpaths start on the emitter through
/// `sample_area` and the emission sampling).
const INTEGRATORS: [&str; 3] = ["type = \"path\"", "type = \"direct\"", "type = \"bdpt\""];

/// Mean and standard error of the image mean over `seeds` independent renders.
fn estimate(src: &str, spp: u32, seeds: u64) -> (f64, f64) {
    let s = scene(src);
    let means: Vec<f64> = (0..seeds)
        .map(|seed| render_scene(&s, spp, 0, seed).mean().0.x as f64)
        .collect();
    mean_and_se(&means)
}

/// A camera looking straight down at the origin from `height` through a 0.5° field of view
/// (every pixel sees, nearly, the floor point at the origin), a black-body `material`, a
/// diffuse floor of reflectance 0.8 in y = 0 and `shape`.
fn floor_scene(integrator: &str, camera_height: f64, shape: &str) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, {camera_height}, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov = 0.5
[film]
width = 4
height = 4
[integrator]
{integrator}
[materials.floor]
type = "diffuse"
reflectance = 0.8
[materials.black]
type = "diffuse"
reflectance = 0.0
[[shapes]]
type = "plane"
normal = [0.0, 1.0, 0.0]
material = "floor"
{shape}
"#
    )
}

/// A disk light of radius R and radiance L facing down at height h: the irradiance on its
/// axis is E = π·L·R²/(h² + R²) (the form factor of a coaxial disk), so the floor's radiance
/// there is ρ/π·E = ρ·L·R²/(h² + R²). An annulus r_i ≤ ρ ≤ R gives the difference of two
/// disks, and a half disk half of it.
#[test]
fn disk_light_irradiance_on_its_axis() {
    let (l, h) = (3.0, 1.5);
    let disk = |r: f64| r * r / (h * h + r * r);
    for (keys, fraction) in [
        ("radius = 0.8", disk(0.8)),
        ("radius = 0.8\ninner_radius = 0.5", disk(0.8) - disk(0.5)),
        ("radius = 0.8\nphi_max = 180", 0.5 * disk(0.8)),
    ] {
        let exact = 0.8 * l * fraction;
        for integrator in INTEGRATORS {
            // The camera sits under the disk (at y = 1 < h), so the disk does not hide the floor.
            let shape = format!(
                "[[shapes]]\ntype = \"disk\"\n{keys}\nemission = {l}\nmaterial = \"black\"\nto_world = [{{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = 90.0 }} }}, {{ translate = [0.0, {h}, 0.0] }}]\n"
            );
            let (m, se) = estimate(&floor_scene(integrator, 1.0, &shape), 16, 12);
            eprintln!(
                "disk ({}) {integrator}: {m} ± {se}, exact {exact}",
                keys.replace('\n', ", ")
            );
            assert!((m - exact).abs() < 4.0 * se + 2e-3 * exact, "{m} ± {se} vs {exact}");
        }
    }
}

/// A two-sided emissive cylinder of radius R and height h standing on the floor, seen from
/// above through its open top: the floor point at its centre sees the inner wall at polar
/// angles θ > θ₀ = atan(R/h), so E = L·∫ cos θ dω = π·L·cos²θ₀ = π·L·h²/(h² + R²), the
/// complement of the top opening's disk. One-sided, it emits outwards only and the floor
/// inside stays black.
#[test]
fn cylinder_light_irradiance_inside() {
    let (l, r, h) = (2.0, 0.6, 1.2);
    let exact = 0.8 * l * h * h / (h * h + r * r);
    for integrator in INTEGRATORS {
        let shape = format!(
            "[[shapes]]\ntype = \"cylinder\"\np0 = [0.0, 0.0, 0.0]\np1 = [0.0, {h}, 0.0]\nradius = {r}\nemission = {l}\ntwo_sided = true\nmaterial = \"black\"\n"
        );
        let (m, se) = estimate(&floor_scene(integrator, 3.0, &shape), 16, 12);
        eprintln!("cylinder inside, {integrator}: {m} ± {se}, exact {exact}");
        assert!((m - exact).abs() < 4.0 * se + 2e-3 * exact, "{m} ± {se} vs {exact}");
        let one_sided = shape.replace("two_sided = true\n", "");
        let (m, _) = estimate(&floor_scene(integrator, 3.0, &one_sided), 4, 2);
        assert_eq!(m, 0.0, "a one-sided cylinder lights nothing inside");
    }
}

/// A black scene but for a cylinder of radiance 1 seen by a square pinhole camera of field of
/// view `fov` (box filter): the image mean is the fraction of the tangent plane
/// [−tan(fov/2), tan(fov/2)]² whose rays hit the cylinder.
fn coverage_scene(integrator: &str, camera: &str, fov: f64, cylinder: &str) -> String {
    format!(
        r#"
[camera]
type = "perspective"
{camera}
fov = {fov}
[film]
width = 48
height = 48
filter = "box"
[integrator]
{integrator}
[materials.black]
type = "diffuse"
reflectance = 0.0
[[shapes]]
type = "cylinder"
{cylinder}
emission = 1.0
two_sided = true
material = "black"
"#
    )
}

/// End-on, from distance D in front of the near end on the axis: a ray at tan α from the axis
/// enters the near opening when tan α < R/D and hits the inner wall unless it leaves through
/// the far opening, tan α < R/(D + h). The image is the annulus between those radii:
/// coverage π·R²·(1/D² − 1/(D + h)²) / (2·tan(fov/2))².
#[test]
fn cylinder_seen_end_on_covers_an_annulus() {
    let (r, h, d, fov) = (0.5f64, 2.0f64, 3.0f64, 30.0f64);
    let tan = (fov.to_radians() / 2.0).tan();
    let exact = PI * r * r * (1.0 / (d * d) - 1.0 / ((d + h) * (d + h))) / (4.0 * tan * tan);
    let camera = format!("origin = [0.0, 0.0, {}]\ntarget = [0.0, 0.0, 0.0]", h + d);
    let cylinder = format!("p0 = [0.0, 0.0, 0.0]\np1 = [0.0, 0.0, {h}]\nradius = {r}");
    for integrator in INTEGRATORS {
        let (m, se) = estimate(&coverage_scene(integrator, &camera, fov, &cylinder), 4, 8);
        eprintln!("cylinder end-on, {integrator}: coverage {m} ± {se}, exact {exact}");
        assert!((m - exact).abs() < 4.0 * se + 1e-3 * exact, "{m} ± {se} vs {exact}");
    }
}

/// Side-on, the eye at distance D from the axis at mid-height: the ray (u, v, 1) in camera
/// space meets the infinite cylinder when its horizontal distance to the axis,
/// D·|u|/√(1 + u²), is below R, entering at depth z(u) = (D − √(1 + u²)·√(R² − p²))/(1 + u²)
/// with p that distance; it hits the finite one when |v|·z(u) ≤ h/2 there (it cannot reach
/// the wall through an end from mid-height). Coverage = ∫ h/z(u) du / (2·tan(fov/2))²,
/// integrated numerically. A half cylinder (φ_max = 180°) facing the camera covers the same.
#[test]
fn cylinder_seen_side_on_covers_its_perspective_silhouette() {
    let (r, h, d, fov) = (0.6f64, 1.5f64, 4.0f64, 40.0f64);
    let tan = (fov.to_radians() / 2.0).tan();
    let u_max = r / (d * d - r * r).sqrt();
    let n = 200_000;
    let area: f64 = (0..n)
        .map(|i| {
            let u = -u_max + (i as f64 + 0.5) / n as f64 * 2.0 * u_max;
            let k = (1.0 + u * u).sqrt();
            let p = d * u.abs() / k;
            let z = (d / k - (r * r - p * p).max(0.0).sqrt()) / k;
            (h / z).min(2.0 * tan) * (2.0 * u_max / n as f64)
        })
        .sum();
    let exact = area / (4.0 * tan * tan);
    // The axis along +y at x = z = 0, the camera on +z.
    let camera = format!("origin = [0.0, 0.0, {d}]\ntarget = [0.0, 0.0, 0.0]");
    let full = format!(
        "p0 = [0.0, {}, 0.0]\np1 = [0.0, {}, 0.0]\nradius = {r}",
        -h / 2.0,
        h / 2.0
    );
    // Mitsuba's frame about +y: s = (1, 0, 0)·…; a half turn from s covers the +z side when
    // rotated so: turn the half cylinder to face the camera with to_world.
    let half = format!(
        "{full}\nphi_max = 180\nto_world = {{ rotate = {{ axis = [0.0, 1.0, 0.0], angle = {} }} }}",
        half_turn_facing_z()
    );
    for integrator in INTEGRATORS {
        for (what, cyl) in [("full", &full), ("half", &half)] {
            let (m, se) = estimate(&coverage_scene(integrator, &camera, fov, cyl), 4, 8);
            eprintln!("cylinder side-on ({what}), {integrator}: coverage {m} ± {se}, exact {exact}");
            assert!(
                (m - exact).abs() < 4.0 * se + 1e-3 * exact,
                "{what}: {m} ± {se} vs {exact}"
            );
        }
    }
}

/// The rotation about +y (degrees) that turns the half cylinder φ ∈ [0°, 180°] of an axis
/// along +y to the +z side: Mitsuba's frame about n = +y has s = (1, 0, 0)·… computed here
/// as lancer computes it (Duff et al.), so the test does not depend on the formula by hand.
fn half_turn_facing_z() -> f64 {
    let f = lancer::math::Frame::from_normal(lancer::math::Vec3A::Y);
    // The half covers the directions cos φ·s + sin φ·t, φ ∈ [0, π]: its middle is t.
    let mid = f.t;
    // Rotate `mid` (in the x–z plane) onto +z: the angle from mid to +z about +y.
    // A right-handed rotation by θ about +y maps (x, z) to (x cos θ + z sin θ, −x sin θ + z cos θ).
    let theta = (mid.x as f64).atan2(mid.z as f64);
    -theta.to_degrees()
}

/// Disks and cylinders are cut into patches for radiosity (a grid over their uv) and lit as
/// the path tracer lights them: a disk light over a floor, a white open cylinder and a white
/// annulus, the image means within 5 %.
#[test]
fn radiosity_cuts_disks_and_cylinders_into_patches() {
    let src = |integrator: &str| {
        format!(
            r#"
[camera]
type = "perspective"
origin = [0.0, 1.6, 3.5]
target = [0.0, 0.4, 0.0]
fov = 50.0
[film]
width = 32
height = 32
[integrator]
{integrator}
[materials.white]
type = "diffuse"
reflectance = 0.7
[[shapes]]
type = "rectangle"
material = "white"
to_world = [{{ scale = 2.0 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}]
[[shapes]]
type = "disk"
radius = 0.5
emission = 6.0
to_world = [{{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = 90.0 }} }}, {{ translate = [0.0, 2.0, 0.0] }}]
[[shapes]]
type = "cylinder"
p0 = [-0.6, 0.0, 0.0]
p1 = [-0.6, 0.8, 0.0]
radius = 0.3
material = "white"
[[shapes]]
type = "disk"
radius = 0.4
inner_radius = 0.2
phi_max = 270
material = "white"
to_world = [{{ rotate = {{ axis = [0.0, 1.0, 0.0], angle = -30.0 }} }}, {{ translate = [0.6, 0.4, 0.0] }}]
"#
        )
    };
    let rad = scene(&src("type = \"radiosity\"\npatch_size = 0.08"));
    let path = scene(&src("type = \"path\"\nmax_depth = 16"));
    let mean = |f: &lancer::film::Film| f.mean().0.x as f64;
    let (a, b) = (
        mean(&render_scene(&rad, 16, 0, 1)),
        mean(&render_scene(&path, 256, 0, 1)),
    );
    eprintln!("radiosity {a}, path {b}, ratio {}", a / b);
    assert!((a / b - 1.0).abs() < 0.05, "radiosity / path = {}", a / b);
}
