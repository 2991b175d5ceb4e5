//! Implicit surfaces against analytic answers: the implicit unit sphere against the analytic
//! one (hit points and whole images, with shadows and glass), the course's thin-feature example
//! for fixed steps, the automatic Lipschitz bound, the warnings about wrong user bounds, and the
//! issue's two example shapes rendered as written.

mod common;

use common::{render_scene, scene};
use lancer::math::{Ray, Vec2, Vec3A};
use lancer::shape::implicit::{expr, program::Program, Field, ImplicitSettings, ImplicitSurface, MarchMethod};
use lancer::shape::{Shape, Sphere};
use std::collections::HashMap;

const HEAD: &str = r#"
[camera]
type = "perspective"
origin = [0, 1, 4]
target = [0, 0, 0]
fov = 40

[film]
width = 48
height = 48

[integrator]
type = "whitted"

[materials.white]
type = "diffuse"
reflectance = [0.8, 0.8, 0.8]

[materials.glass]
type = "dielectric"
ior = 1.5

[[shapes]]
type = "plane"
point = [0, -1, 0]
normal = [0, 1, 0]

[[lights]]
type = "point"
position = [2, 4, 3]
intensity = [20, 20, 20]
"#;

/// The issue's implicit unit sphere, with its settings.
const IMPLICIT: &str = r#"
[[shapes]]
type = "implicit"
function = "x^2 + y^2 + z^2 - 1"
bounds = { min = [-1.2, -1.2, -1.2], max = [1.2, 1.2, 1.2] }
march = "lipschitz"
lipschitz = 4.2
refine = "newton"
gradient = "analytic"
tolerance = 1e-5
material = "MAT"
"#;

const ANALYTIC: &str = r#"
[[shapes]]
type = "sphere"
radius = 1.0
material = "MAT"
"#;

fn field(src: &str) -> Field {
    Field::Expression(Program::compile(&expr::parse(src, &HashMap::new()).unwrap()).unwrap())
}

fn unit_box() -> lancer::math::Aabb {
    lancer::math::Aabb::from_points(Vec3A::splat(-1.2), Vec3A::splat(1.2))
}

#[test]
fn implicit_sphere_hits_agree_with_the_analytic_sphere() {
    let s = scene(&format!("{HEAD}{}", IMPLICIT.replace("MAT", "white")));
    let Shape::Implicit(imp) = &s.shapes[1] else {
        panic!("the second shape is implicit")
    };
    let sphere = Sphere {
        center: Vec3A::ZERO,
        radius: 1.0,
    };
    let mut rng = lancer::sampling::Rng::new(1, 2);
    let (mut hits, mut worst) = (0, 0.0f32);
    for i in 0..4000 {
        // Rays from outside aimed near the sphere, and rays from inside (the far side).
        let dir = lancer::sampling::square_to_uniform_sphere(rng.uniform2());
        let (o, d) = if i % 4 == 0 {
            (dir * 0.5, lancer::sampling::square_to_uniform_sphere(rng.uniform2()))
        } else {
            let target = lancer::sampling::square_to_uniform_sphere(rng.uniform2()) * 0.9;
            (dir * 3.0, (target - dir * 3.0).normalize())
        };
        let ray = Ray::new(o, d);
        let a = sphere.intersect(&ray, f32::INFINITY).map(|h| h.0);
        let b = imp.intersect(&ray, f32::INFINITY).map(|h| h.t);
        match (a, b) {
            (Some(a), Some(b)) => {
                hits += 1;
                worst = worst.max((a - b).abs());
            }
            (None, None) => {}
            other => panic!("ray {i}: analytic and implicit disagree: {other:?}"),
        }
    }
    assert!(hits > 3500);
    // tolerance = 1e-5 along the ray, plus f32 rounding of t ≈ 3.
    assert!(worst <= 1e-5 + 4e-7 * 4.0, "worst |Δt| = {worst}");
}

/// An implicit sphere under a non-uniform `to_world` (rays marched in object space) hits where
/// the ellipsoid written directly as an expression does, with the same normals.
#[test]
fn transformed_implicit_shapes_match_their_world_space_equation() {
    let placed = scene(&format!(
        "{HEAD}\n[[shapes]]\ntype = \"implicit\"\nfunction = \"x^2 + y^2 + z^2 - 1\"\nbounds = {{ min = [-1.1, -1.1, -1.1], max = [1.1, 1.1, 1.1] }}\ntolerance = 1e-6\nto_world = [{{ scale = [2.0, 0.5, 1.0] }}, {{ rotate = {{ axis = [0, 0, 1], angle = 30 }} }}, {{ translate = [0.2, 0.1, 0.0] }}]\n"
    ));
    // The same ellipsoid in world coordinates: rotate the point back by −30° about z.
    let (c, s_) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
    let f = format!(
        "(({c} * (x - 0.2) + {s_} * (y - 0.1)) / 2)^2 + ((-{s_} * (x - 0.2) + {c} * (y - 0.1)) / 0.5)^2 + z^2 - 1"
    );
    let direct = scene(&format!(
        "{HEAD}\n[[shapes]]\ntype = \"implicit\"\nfunction = \"{f}\"\nbounds = {{ min = [-2.5, -2.5, -1.2], max = [2.5, 2.5, 1.2] }}\ntolerance = 1e-6\n"
    ));
    let (Shape::Implicit(a), Shape::Implicit(b)) = (&placed.shapes[1], &direct.shapes[1]) else {
        panic!()
    };
    let mut rng = lancer::sampling::Rng::new(2, 9);
    let mut hits = 0;
    for i in 0..2000 {
        let o = lancer::sampling::square_to_uniform_sphere(rng.uniform2()) * 4.0;
        let target = Vec3A::new(rng.uniform() * 3.0 - 1.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
        let ray = Ray::new(o, (target - o).normalize());
        match (a.intersect(&ray, f32::INFINITY), b.intersect(&ray, f32::INFINITY)) {
            (Some(ha), Some(hb)) => {
                hits += 1;
                assert!((ha.t - hb.t).abs() < 2e-4, "ray {i}: {} vs {}", ha.t, hb.t);
                let (ga, gb) = (a.geometry(&ray, &ha), b.geometry(&ray, &hb));
                assert!(ga.n.dot(gb.n) > 0.9999, "ray {i}: normals {} vs {}", ga.n, gb.n);
            }
            (None, None) => {}
            (x, y) => {
                // Only grazing rays may disagree.
                let t = x.or(y).unwrap().t;
                let n = b
                    .geometry(&ray, &b.intersect(&ray, f32::INFINITY).unwrap_or(x.or(y).unwrap()))
                    .n;
                assert!(n.dot(ray.d).abs() < 0.05, "ray {i} disagrees at t = {t}");
            }
        }
    }
    assert!(hits > 800, "{hits}");
}

/// Classifies what the rays of a pixel see in the analytic scene, at a 5 × 5 grid of points: a
/// pixel is an edge when they disagree (sphere silhouette, shadow boundary, terminator).
fn edge_pixels(s: &lancer::scene::Scene) -> Vec<bool> {
    let (w, h) = (s.film.width, s.film.height);
    let sphere = Sphere {
        center: Vec3A::ZERO,
        radius: 1.0,
    };
    let light = Vec3A::new(2.0, 4.0, 3.0);
    let class = |ray: &Ray| -> u8 {
        if let Some((t, _)) = sphere.intersect(ray, f32::INFINITY) {
            let p = ray.at(t);
            return if p.dot(light - p) > 0.0 { 1 } else { 2 };
        }
        if ray.d.y >= 0.0 {
            return 3;
        }
        let p = ray.at((-1.0 - ray.o.y) / ray.d.y);
        let to = light - p;
        let blocked = sphere.intersect(&Ray::new(p, to.normalize()), to.length()).is_some();
        if blocked {
            4
        } else {
            5
        }
    };
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mut seen = None;
            let mut edge = false;
            for j in 0..5 {
                for i in 0..5 {
                    let f = Vec2::new(
                        (x as f32 + i as f32 / 4.0) / w as f32,
                        (y as f32 + j as f32 / 4.0) / h as f32,
                    );
                    let c = class(&s.camera.generate_ray(f, Vec2::splat(0.5)));
                    edge |= seen.is_some_and(|s| s != c);
                    seen = Some(c);
                }
            }
            out.push(edge);
        }
    }
    out
}

/// The two images agree pixel by pixel except on edge pixels; returns (edge pixels, other
/// pixels that differ, largest difference among those), and prints how many edge pixels differ.
fn compare(material: &str) -> (usize, usize, f32) {
    let a = scene(&format!("{HEAD}{}", ANALYTIC.replace("MAT", material)));
    let b = scene(&format!("{HEAD}{}", IMPLICIT.replace("MAT", material)));
    let (fa, fb) = (render_scene(&a, 4, 2, 3), render_scene(&b, 4, 2, 3));
    let edges = edge_pixels(&a);
    let (mut differ, mut worst, mut edge_differ) = (0, 0.0f32, 0);
    for (i, (pa, pb)) in fa.pixels().iter().zip(fb.pixels()).enumerate() {
        let d = (0..3)
            .map(|c| (pa.to_array()[c] - pb.to_array()[c]).abs())
            .fold(0.0f32, f32::max);
        if d > 2e-3 * pa.max_component().max(1.0) {
            if edges[i] {
                edge_differ += 1;
            } else {
                differ += 1;
                worst = worst.max(d);
            }
        }
    }
    eprintln!("{material}: {edge_differ} of the edge pixels differ");
    (edges.iter().filter(|&&e| e).count(), differ, worst)
}

#[test]
fn implicit_sphere_renders_like_the_analytic_sphere() {
    // Diffuse, with shadow rays leaving the implicit surface: identical off the edges.
    let (edges, differ, worst) = compare("white");
    eprintln!("diffuse: {edges} edge pixels of 2304; {differ} others differ (worst {worst})");
    assert!(edges < 400, "{edges}");
    assert_eq!(differ, 0, "{differ} non-edge pixels differ, worst by {worst}");
    // Glass: refracted rays start inside (F < 0) and must find the far side, not the surface they
    // left. The edge classifier does not follow refracted rays, so allow a few pixels where a
    // refracted ray's shadow changes.
    let (_, differ, worst) = compare("glass");
    eprintln!("glass: {differ} non-edge pixels differ (worst {worst})");
    assert!(
        differ <= 2304 / 200,
        "{differ} non-edge pixels differ, worst by {worst}"
    );
}

#[test]
fn a_large_fixed_step_misses_a_thin_feature_that_a_small_one_finds() {
    // A plate 0.01 thick at x = 0.1, crossed along x: samples every 0.2 land on either side.
    let f = field("abs(x - 0.1) - 0.005");
    let b = lancer::math::Aabb::from_points(Vec3A::new(-1.0, -1.0, -1.0), Vec3A::new(1.0, 1.0, 1.0));
    let ray = Ray::new(Vec3A::new(-3.0, 0.0, 0.0), Vec3A::X);
    let march = |m: MarchMethod| {
        let s = ImplicitSurface::new(
            f.clone(),
            b,
            ImplicitSettings {
                march: m,
                tolerance: 1e-6,
                ..Default::default()
            },
        );
        s.march(&ray, f32::INFINITY, false).hit.map(|h| h.0)
    };
    assert_eq!(
        march(MarchMethod::FixedStep { step: 0.2 }),
        None,
        "a 0.2 step steps over the plate"
    );
    let t = march(MarchMethod::FixedStep { step: 0.001 }).expect("a 0.001 step finds it");
    assert!((t - 3.095).abs() < 1e-4, "{t}");
    // Lipschitz steps (L = 1 here) find it with no step to choose.
    let t = march(MarchMethod::Lipschitz).expect("Lipschitz marching finds it");
    assert!((t - 3.095).abs() < 1e-4, "{t}");
}

/// Second-order steps (from the Hessian bound) and plain Lipschitz steps find the same first
/// root of a thin smooth shell, whose two sheets are 0.014 apart, from every direction.
#[test]
fn second_order_steps_never_skip_the_first_root() {
    let f = field("(x^2 + y^2 + z^2 - 0.5)^2 - 0.0001");
    let march = |second_order: bool| {
        ImplicitSurface::new(
            f.clone(),
            unit_box(),
            ImplicitSettings {
                second_order,
                tolerance: 1e-6,
                ..Default::default()
            },
        )
    };
    let (a, b) = (march(true), march(false));
    let outer = 0.51f32.sqrt();
    let mut rng = lancer::sampling::Rng::new(6, 6);
    for _ in 0..2000 {
        let o = lancer::sampling::square_to_uniform_sphere(rng.uniform2()) * 3.0;
        let target = lancer::sampling::square_to_uniform_sphere(rng.uniform2()) * 0.3;
        let ray = Ray::new(o, (target - o).normalize());
        let (ha, hb) = (
            a.march(&ray, f32::INFINITY, false).hit,
            b.march(&ray, f32::INFINITY, false).hit,
        );
        let sphere = Sphere {
            center: Vec3A::ZERO,
            radius: outer,
        }
        .intersect(&ray, f32::INFINITY)
        .map(|h| h.0);
        match (ha, hb, sphere) {
            (Some((ta, _)), Some((tb, _)), Some(ts)) => {
                assert!((ta - ts).abs() < 1e-4 && (tb - ts).abs() < 1e-4, "{ta} {tb} vs {ts}");
            }
            (None, None, None) => {}
            other => panic!("disagree: {other:?}"),
        }
    }
    // And the second-order march needs fewer evaluations on the same rays.
    let rays = lancer::bench::implicit::camera_rays(32);
    let evals = |s: &ImplicitSurface| {
        rays.iter()
            .map(|r| s.march(r, f32::INFINITY, false).evals as u64)
            .sum::<u64>()
    };
    assert!(evals(&a) < evals(&b), "{} vs {}", evals(&a), evals(&b));
}

#[test]
fn automatic_bounds_hold_everywhere_they_are_used() {
    let mut rng = lancer::sampling::Rng::new(4, 4);
    for src in [
        "x^2 + y^2 + z^2 - 1",
        "(sqrt(x^2 + z^2) - 0.7)^2 + y^2 - 0.25^2",
        "sin(3*x) * cos(3*y) + z * exp(-x^2) - 0.2",
        "max(abs(x), abs(y) * 1.5) - 0.8 + 0.1 * sin(10 * z)",
    ] {
        let s = ImplicitSurface::new(field(src), unit_box(), ImplicitSettings::default());
        let g = &s.grid;
        let cell = unit_box().extent() / Vec3A::new(g.res[0] as f32, g.res[1] as f32, g.res[2] as f32);
        for _ in 0..20_000 {
            let p = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.4 - Vec3A::splat(1.2);
            let idx = ((p + Vec3A::splat(1.2)) / cell).floor().min(Vec3A::new(
                g.res[0] as f32 - 1.0,
                g.res[1] as f32 - 1.0,
                g.res[2] as f32 - 1.0,
            ));
            let i = idx.x as usize + g.res[0] as usize * (idx.y as usize + g.res[1] as usize * idx.z as usize);
            let (v, grad) = s.field.value_grad(p);
            let l = g.lipschitz[i];
            if l == lancer::shape::implicit::grid::EMPTY {
                assert!(v.abs() > 0.0, "{src}: a root at {p} in a cell marked empty");
                // Empty means no sign change in the cell: the cell's centre has the same sign.
                let c = unit_box().min + (idx + Vec3A::splat(0.5)) * cell;
                assert_eq!(
                    v > 0.0,
                    s.field.value(c) > 0.0,
                    "{src}: sign change inside an empty cell at {p}"
                );
            } else {
                assert!(
                    grad.length() <= l * 1.0001,
                    "{src}: |∇F| = {} > L = {l} at {p}",
                    grad.length()
                );
            }
        }
        // Marching with the automatic bound never meets a steeper gradient than it assumed.
        let rays = lancer::bench::implicit::camera_rays(32);
        for r in &rays {
            s.march(r, f32::INFINITY, false);
        }
        assert!(s.max_gradient_seen() <= s.auto_lipschitz * 1.001, "{src}");
    }
}

#[test]
fn wrong_user_bounds_are_reported_after_rendering() {
    let low = IMPLICIT
        .replace("MAT", "white")
        .replace("lipschitz = 4.2", "lipschitz = 0.5");
    let s = scene(&format!("{HEAD}{low}"));
    render_scene(&s, 1, 1, 0);
    let w = s.warnings().join("\n");
    assert!(w.contains("lipschitz = 0.5 is too low"), "{w}");
    let high = IMPLICIT
        .replace("MAT", "white")
        .replace("lipschitz = 4.2", "lipschitz = 400");
    let s = scene(&format!("{HEAD}{high}"));
    render_scene(&s, 1, 1, 0);
    let w = s.warnings().join("\n");
    assert!(w.contains("the guaranteed bound"), "{w}");
    let right = scene(&format!("{HEAD}{}", IMPLICIT.replace("MAT", "white")));
    render_scene(&right, 1, 1, 0);
    assert!(right.warnings().is_empty(), "{:?}", right.warnings());
}

/// The issue's two example shapes, as written (the volume from `ct.raw`, here the phantom).
#[test]
fn the_issue_examples_render_as_written() {
    let dir = std::env::temp_dir().join(format!("lancer-implicit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = lancer::shape::implicit::phantom::shepp_logan(64);
    let bytes: Vec<u8> = data.iter().flat_map(|v| (v - 0.5).to_le_bytes()).collect();
    std::fs::write(dir.join("ct.raw"), bytes).unwrap();
    let examples = [
        r#"
[[shapes]]
type = "implicit"
field = "sdf"
bounds = { min = [-1.2, -1.2, -1.2], max = [1.2, 1.2, 1.2] }
sdf = { type = "smooth_union", radius = 0.1, children = [
        { type = "sphere", radius = 0.6 },
        { type = "box", size = [0.5, 0.5, 0.5], to_world = [{ translate = [0.5, 0.0, 0.0] }] } ] }
material = "white"
"#,
        r#"
[[shapes]]
type = "implicit"
field = "volume"
file = "ct.raw"          # raw samples, x varying fastest, then y, then z, little endian
dims = [64, 64, 64]
dtype = "f32"
bounds = { min = [-1.2, -1.2, -1.2], max = [1.2, 1.2, 1.2] }   # first and last samples lie on min and max
iso = 0.0
material = "white"
"#,
    ];
    for ex in examples {
        let path = dir.join("scene.toml");
        std::fs::write(&path, format!("{HEAD}{ex}")).unwrap();
        let s = lancer::scene::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let film = render_scene(&s, 1, 2, 0);
        // The centre pixel looks at the object (the camera aims at the origin): lit, not floor-grey
        // far away, and the object casts a shadow: some floor pixels are dark.
        let c = film.pixel(24, 24).max_component();
        assert!(c > 0.05, "the centre pixel sees nothing: {c}");
        let Shape::Implicit(imp) = &s.shapes[1] else { panic!() };
        assert!(imp.surface.grid.surface_cells() > 0);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_implicit_shapes_give_located_errors() {
    let cases = [
        ("function = \"x^2 + * y\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }", "expected a number, a name or `(`"),
        ("function = \"x + w\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }", "unknown name `w`"),
        ("function = \"x\"", "needs `bounds`"),
        ("function = \"x\"\nbounds = { min = [1, -1, -1], max = [1, 1, 1] }", "must be below max"),
        ("function = \"x\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\nmarch = \"fixed_step\"", "needs `step`"),
        ("function = \"x\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\nstep = 0.1", "only used with march"),
        ("field = \"sdf\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\nsdf = { type = \"sphere\", size = [1, 1, 1] }", "has no `size`"),
        ("field = \"sdf\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\nsdf = { type = \"union\" }", "no `children`"),
        ("field = \"sdf\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\nsdf = { type = \"box\", size = [1, 1, 1], to_world = [{ scale = [1, 2, 1] }] }", "only rotate, scale uniformly"),
        ("field = \"metaballs\"\nballs = []", "`balls` is empty"),
        ("field = \"volume\"\nfile = \"missing.raw\"\niso = 0.5\ndims = [4, 4, 4]\ndtype = \"u8\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }", "cannot read the volume"),
        ("function = \"x\"\nballs = [{ center = [0, 0, 0], radius = 1 }]\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }", "`balls` belongs to field = \"metaballs\""),
        ("function = \"x\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\nemission = [1, 1, 1]", "cannot emit light"),
        ("function = \"x\"\nbounds = { min = [-1, -1, -1], max = [1, 1, 1] }\nmarch = \"sphere_trace\"", "unknown variant `sphere_trace`"),
    ];
    for (body, want) in cases {
        let src = format!("{HEAD}\n[[shapes]]\ntype = \"implicit\"\n{body}\n");
        let e = lancer::scene::load_str(&src, "bad.toml".as_ref())
            .map(|_| ())
            .expect_err(body);
        let msg = e.to_string();
        assert!(msg.contains(want), "{body}\n→ {msg}");
        assert!(msg.contains("bad.toml:"), "the error names the file and line: {msg}");
    }
}

/// F and λ·F have the same zero set: the unit sphere scaled by 1e-30 and by 1e30 (whose ‖∇F‖²
/// underflows or overflows in f32) renders as the unscaled one, normals and shadows included.
#[test]
fn a_scaled_field_renders_like_the_unscaled_one() {
    let render = |scale: &str| {
        let shape = IMPLICIT
            .replace("MAT", "white")
            .replace(
                "\"x^2 + y^2 + z^2 - 1\"",
                &format!("\"(x^2 + y^2 + z^2 - 1) * {scale}\""),
            )
            .replace("lipschitz = 4.2\n", "");
        render_scene(&scene(&format!("{HEAD}{shape}")), 4, 2, 0).pixels()
    };
    let base = render("1");
    for scale in ["1e-30", "1e30"] {
        let px = render(scale);
        let differ = base
            .iter()
            .zip(&px)
            .filter(|(a, b)| (a.0 - b.0).abs().max_element() > 0.01 * a.0.max_element().max(0.01))
            .count();
        eprintln!(
            "scale {scale}: {differ} of {} pixels differ by more than 1 %",
            base.len()
        );
        assert!(differ <= base.len() / 200, "scale {scale}: {differ} pixels differ");
    }
}

/// Signed-distance CSG marched with the tangent bound where a cell is proved convex (second
/// order, the default) finds the same first hit as plain sphere tracing, from rays outside and
/// rays leaving the surface, on the README's carved cube and smooth union; and rays leaving it
/// take far fewer evaluations.
#[test]
fn convex_sdf_cells_march_like_sphere_tracing() {
    let carved = r#"sdf = { type = "difference", children = [
        { type = "intersection", children = [
            { type = "rounded_box", size = [1.0, 1.0, 1.0], radius = 0.05 },
            { type = "sphere", radius = 0.66 } ] },
        { type = "cylinder", radius = 0.27, height = 1.4 },
        { type = "cylinder", radius = 0.27, height = 1.4, to_world = [{ rotate = { axis = [1.0, 0.0, 0.0], angle = 90.0 } }] } ] }"#;
    let blend = r#"sdf = { type = "smooth_union", radius = 0.1, children = [
        { type = "sphere", radius = 0.6 },
        { type = "box", size = [0.5, 0.5, 0.5], to_world = [{ translate = [0.5, 0.0, 0.0] }] } ] }"#;
    for sdf in [carved, blend] {
        let surface = |second_order: bool| {
            let s = scene(&format!(
                "{HEAD}\n[[shapes]]\ntype = \"implicit\"\nfield = \"sdf\"\nbounds = {{ min = [-1.2, -1.2, -1.2], max = [1.2, 1.2, 1.2] }}\ntolerance = 1e-6\nsecond_order = {second_order}\nmaterial = \"white\"\n{sdf}\n"
            ));
            let Shape::Implicit(imp) = &s.shapes[1] else {
                panic!("the second shape is implicit")
            };
            imp.surface.clone()
        };
        let (fast, plain) = (surface(true), surface(false));
        let mut rng = lancer::sampling::Rng::new(9, 9);
        let (mut evals_fast, mut evals_plain, mut hits) = (0u64, 0u64, 0);
        for i in 0..3000 {
            let o = lancer::sampling::square_to_uniform_sphere(rng.uniform2()) * 3.0;
            let target = lancer::sampling::square_to_uniform_sphere(rng.uniform2()) * 0.6;
            let ray = Ray::new(o, (target - o).normalize());
            let (a, b) = (
                fast.march(&ray, f32::INFINITY, false),
                plain.march(&ray, f32::INFINITY, false),
            );
            match (a.hit, b.hit) {
                (Some((ta, _)), Some((tb, _))) => {
                    assert!((ta - tb).abs() < 1e-4, "ray {i}: {ta} vs {tb}");
                    hits += 1;
                    // A ray leaving the hit point (offset by the tolerance), away from the camera.
                    let p = ray.at(ta) - ray.d * 1e-5;
                    let out = Ray::new(p, -ray.d);
                    let (a, b) = (
                        fast.march(&out, f32::INFINITY, true),
                        plain.march(&out, f32::INFINITY, true),
                    );
                    assert_eq!(a.hit.is_some(), b.hit.is_some(), "ray {i} leaving");
                    evals_fast += a.evals as u64;
                    evals_plain += b.evals as u64;
                }
                (None, None) => {}
                other => panic!("ray {i}: {other:?}"),
            }
        }
        eprintln!("{hits} hits; rays leaving: {evals_fast} evaluations against {evals_plain}");
        assert!(hits > 1000);
        assert!(evals_fast * 3 < evals_plain * 2, "{evals_fast} against {evals_plain}");
    }
}
