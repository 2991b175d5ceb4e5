//! A BK7 prism deviates a white slit by the angles Snell's law and the Sellmeier formula give,
//! to the pixel, with red deviated least.
//!
//! Why: the other spectral tests check that dispersion *separates* colours; this one checks that
//! each wavelength goes *where physics says*, in a rendered image, so a wrong index (wrong glass,
//! nm vs µm, the index of the wrong wavelength lane), an inverted η at one face, or a colour
//! landing on the wrong side would all be caught.
//!
//! Geometry (everything in the y = 0 plane; y is the prism's axis and the image's vertical):
//!
//! ```text
//!                     camera C (looking along d_in, 4° horizontal field)
//!                      \
//!             B1 +------\ ------------------ face 1 (apex P → B1), outward normal (sin A/2, cos A/2)
//!    base        |       \ E = (0, +l)
//!  x = −a        |        |   internal ray along −z, parallel to the base (minimum deviation)
//!                |        |                          P = (a, 0): apex, A = 60°
//!             B2 +-------/ X = (0, −l) ------------ face 2 (P → B2), outward normal (sin A/2, −cos A/2)
//!                       /
//!                      /  d_out: deviated by D_min(550 nm) towards the base (−x)
//!                     S: the slit, 1000 units away, facing the prism
//! ```
//!
//! An equilateral (A = 60°) BK7 prism of side 1, 1 unit tall, a closed surface of eight
//! triangles (three rectangular faces and two caps) with outward normals — lancer's dielectric
//! takes the side its geometric normal points to as the outside. Its apex points to +x, so the
//! base is on the −x side. The camera's central ray is placed by the minimum-deviation formula
//! D_min = 2·asin(n·sin(A/2)) − A at n(550 nm): it meets face 1 in its middle E at
//! (D_min + A)/2 from the normal, runs inside along −z, parallel to the base, and leaves through
//! the middle X of face 2 along d_out, where the slit S is (a 3-pixel-wide emissive rectangle,
//! emitting on both sides, nothing else in the scene, black background).
//!
//! The test traces, in f64, the camera ray of every image column through both faces (Snell's law
//! with the Sellmeier index) and solves for the column whose ray ends on the slit's centre line:
//! that is where the slit must appear at each wavelength. A higher index bends the ray further
//! towards the base; to still reach the slit the camera ray must turn the other way (towards +x,
//! the image's right), so blue appears right of green and red left of it. Renders (spectral, path
//! tracer, 256 × 8) with a narrow-band slit (a ±5 nm triangle spectrum around 450, 550 and
//! 650 nm) must put the slit's brightness centroid within one pixel of the prediction; an RGB
//! render of a white slit (RGB mode uses the 550 nm index) must put it at the 550 nm column.

mod common;
use common::*;
use lancer::film::Film;
use lancer::spectrum::cie::cie_xyz;
use lancer::spectrum::ior::named_glass;

/// Apex angle of the prism, degrees.
const APEX_DEG: f64 = 60.0;
/// Side of the prism's triangular cross-section.
const SIDE: f64 = 1.0;
/// Half the prism's height (along y).
const HALF_HEIGHT: f64 = 0.5;
/// Image size: wide along the dispersion direction.
const WIDTH: u32 = 256;
const HEIGHT: u32 = 8;
/// Horizontal field of view, degrees (`fov_axis = "x"`): 4°/256 ≈ 0.0156° a pixel.
const FOV_DEG: f64 = 4.0;
/// Camera distance to the entry point E.
const CAMERA_DISTANCE: f64 = 3.0;
/// Slit distance from the exit point X: far, so the slit's angular position is well defined
/// (the exit point moves by a few hundredths between wavelengths: < 0.1 pixel at this distance).
const SLIT_DISTANCE: f64 = 1000.0;
/// Slit width in pixels (its angular width as seen from the prism).
const SLIT_PIXELS: f64 = 3.0;
/// Samples per pixel and seed of every render.
const SPP: u32 = 64;
const SEED: u64 = 7;

/// Schott N-BK7's Sellmeier index at `lambda_nm`, in f64 from the catalogue coefficients
/// (independently of lancer's table, which is compared with it below).
fn bk7(lambda_nm: f64) -> f64 {
    const B: [f64; 3] = [1.039_612_12, 0.231_792_344, 1.010_469_45];
    const C: [f64; 3] = [0.006_000_698_67, 0.020_017_914_4, 103.560_653];
    let l2 = (lambda_nm * 1e-3).powi(2);
    (1.0 + (0..3).map(|i| B[i] * l2 / (l2 - C[i])).sum::<f64>()).sqrt()
}

/// Minimum deviation of a prism of apex `a` (radians) and index `n`.
fn d_min(n: f64, a: f64) -> f64 {
    2.0 * (n * (0.5 * a).sin()).asin() - a
}

/// 2-D vectors in the (x, z) plane.
type V2 = [f64; 2];
fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn mul(a: V2, s: f64) -> V2 {
    [a[0] * s, a[1] * s]
}
fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn cross(a: V2, b: V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn normalize(a: V2) -> V2 {
    mul(a, 1.0 / dot(a, a).sqrt())
}
fn angle_between(a: V2, b: V2) -> f64 {
    cross(normalize(a), normalize(b))
        .atan2(dot(normalize(a), normalize(b)))
        .abs()
}

/// Snell refraction of unit `d` at a surface of unit normal `n` facing the incident side, with
/// relative index η = n_incident / n_transmitted; `None` on total internal reflection.
fn refract(d: V2, n: V2, eta: f64) -> Option<V2> {
    let cos_i = -dot(n, d);
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    (k >= 0.0).then(|| add(mul(d, eta), mul(n, eta * cos_i - k.sqrt())))
}

/// Where the ray `o + t d` crosses the segment p–q (t > 0, inside the segment).
fn hit_segment(o: V2, d: V2, p: V2, q: V2) -> Option<V2> {
    let e = sub(q, p);
    let den = cross(d, e);
    if den.abs() < 1e-15 {
        return None;
    }
    let t = cross(sub(p, o), e) / den;
    let s = cross(sub(p, o), d) / den;
    (t > 0.0 && (0.0..=1.0).contains(&s)).then(|| add(o, mul(d, t)))
}

/// The scene's geometry, from the 550 nm minimum deviation.
struct Setup {
    /// Apex angle, radians.
    apex: f64,
    /// Minimum deviation at 550 nm, radians.
    d_min_550: f64,
    /// Prism apex P and base corners B1 (on face 1) and B2 (on face 2).
    p: V2,
    b1: V2,
    b2: V2,
    /// Outward normals of faces 1 (P–B1) and 2 (P–B2).
    n1: V2,
    n2: V2,
    /// Entry and exit points of the central ray, the middles of faces 1 and 2.
    entry: V2,
    exit: V2,
    /// Camera position, forward and right (image +x) directions.
    camera: V2,
    forward: V2,
    right: V2,
    /// Direction of the central ray after the prism, and the slit's centre.
    d_out: V2,
    slit: V2,
    /// tan of half the horizontal field of view.
    tan_half: f64,
}

fn setup() -> Setup {
    let apex = APEX_DEG.to_radians();
    let (s, c) = (0.5 * apex).sin_cos();
    // Apex at (a, 0), base at x = a − SIDE·cos(A/2); a = SIDE·cos(A/2)/2 puts the middles of
    // both faces on x = 0, where the central ray runs inside along −z.
    let a = 0.5 * SIDE * c;
    let p = [a, 0.0];
    let b1 = [a - SIDE * c, SIDE * s];
    let b2 = [a - SIDE * c, -SIDE * s];
    let n1 = [s, c];
    let n2 = [s, -c];
    let entry = mul(add(p, b1), 0.5);
    let exit = mul(add(p, b2), 0.5);
    let d = d_min(bk7(550.0), apex);
    // Rotating −z by +D/2 towards +x gives the incoming direction, by D/2 towards −x the
    // outgoing one: the ray turns by D towards the base.
    let (sd, cd) = (0.5 * d).sin_cos();
    let forward = [sd, -cd];
    let d_out = [-sd, -cd];
    let camera = sub(entry, mul(forward, CAMERA_DISTANCE));
    // lancer's look_at: camera +x (image left) = up × forward, so image right = forward × up,
    // which for up = +y is (−f_z, f_x) in (x, z).
    let right = [-forward[1], forward[0]];
    let slit = add(exit, mul(d_out, SLIT_DISTANCE));
    Setup {
        apex,
        d_min_550: d,
        p,
        b1,
        b2,
        n1,
        n2,
        entry,
        exit,
        camera,
        forward,
        right,
        d_out,
        slit,
        tan_half: (0.5 * FOV_DEG.to_radians()).tan(),
    }
}

impl Setup {
    /// The camera ray through continuous column `col` ∈ [0, WIDTH] (pixel k spans [k, k + 1)),
    /// as lancer's perspective camera makes it on the image's horizontal midline.
    fn camera_dir(&self, col: f64) -> V2 {
        let sx = 2.0 * col / WIDTH as f64 - 1.0;
        normalize(add(self.forward, mul(self.right, sx * self.tan_half)))
    }

    /// Traces the camera ray `d` through face 1 and face 2 at index `n`: the entry and exit
    /// points and the directions inside and after the prism.
    fn trace(&self, d: V2, n: f64) -> Option<(V2, V2, V2, V2)> {
        let e = hit_segment(self.camera, d, self.p, self.b1)?;
        let inside = refract(d, self.n1, 1.0 / n)?;
        let x = hit_segment(e, inside, self.p, self.b2)?;
        let out = refract(inside, mul(self.n2, -1.0), n)?;
        Some((e, inside, x, out))
    }

    /// Signed distance from the slit's centre at which the ray of column `col` crosses the
    /// slit's plane (perpendicular to `d_out` through `slit`).
    fn miss(&self, col: f64, n: f64) -> f64 {
        let (_, _, x, out) = self.trace(self.camera_dir(col), n).expect("the ray crosses the prism");
        let t = dot(sub(self.slit, x), self.d_out) / dot(out, self.d_out);
        cross(self.d_out, sub(add(x, mul(out, t)), self.slit))
    }

    /// The continuous column at which the slit appears at index `n`, by bisection.
    fn column(&self, n: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, WIDTH as f64);
        let (m_lo, m_hi) = (self.miss(lo, n), self.miss(hi, n));
        assert!(m_lo * m_hi < 0.0, "the slit is outside the image at n = {n}");
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if (self.miss(mid, n) < 0.0) == (m_lo < 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The brightness centroid expected for a slit emitting the ±5 nm triangle around `lambda`:
    /// the column of each wavelength weighted by emission × ȳ (the luminance the test measures).
    fn band_column(&self, lambda: f64) -> f64 {
        let (mut sw, mut sc) = (0.0, 0.0);
        for i in 0..=400 {
            let l = lambda - 5.0 + 10.0 * i as f64 / 400.0;
            let w = (1.0 - (l - lambda).abs() / 5.0) * cie_xyz(l as f32)[1] as f64;
            sw += w;
            sc += w * self.column(bk7(l));
        }
        sc / sw
    }

    /// The deviation of the light seen at column `col`: the angle between that camera ray and
    /// the direction from the prism to the slit.
    fn deviation_at(&self, col: f64) -> f64 {
        angle_between(self.camera_dir(col), self.d_out)
    }

    /// The scene: the prism, the slit with `emission`, a spectral or RGB path tracer.
    fn toml(&self, spectral: bool, emission: &str) -> String {
        let v3 = |q: V2, y: f64| format!("[{:.9}, {:.9}, {:.9}]", q[0], y, q[1]);
        let mut out = format!(
            r#"
[camera]
type = "perspective"
origin = {}
target = {}
up = [0.0, 1.0, 0.0]
fov = {FOV_DEG:.9}
fov_axis = "x"

[film]
width = {WIDTH}
height = {HEIGHT}
spp = {SPP}
spectral = {spectral}

[integrator]
type = "path"
max_depth = 16

[materials.glass]
type = "dielectric"
ior = "BK7"
"#,
            v3(self.camera, 0.0),
            v3(self.entry, 0.0),
        );
        // The closed prism: each quad face is two triangles, each cap one; the winding is
        // chosen so that (v1 − v0) × (v2 − v0) points away from the prism's centroid.
        let centre = [(self.p[0] + self.b1[0] + self.b2[0]) / 3.0, 0.0, 0.0];
        let h = HALF_HEIGHT;
        let p3 = |q: V2, y: f64| [q[0], y, q[1]];
        let mut tris: Vec<[[f64; 3]; 3]> = Vec::new();
        for (a, b) in [(self.p, self.b1), (self.b1, self.b2), (self.b2, self.p)] {
            tris.push([p3(a, -h), p3(b, -h), p3(b, h)]);
            tris.push([p3(a, -h), p3(b, h), p3(a, h)]);
        }
        tris.push([p3(self.p, h), p3(self.b1, h), p3(self.b2, h)]);
        tris.push([p3(self.p, -h), p3(self.b1, -h), p3(self.b2, -h)]);
        for t in &mut tris {
            let e1 = [t[1][0] - t[0][0], t[1][1] - t[0][1], t[1][2] - t[0][2]];
            let e2 = [t[2][0] - t[0][0], t[2][1] - t[0][1], t[2][2] - t[0][2]];
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let mid: Vec<f64> = (0..3)
                .map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0 - centre[k])
                .collect();
            if n[0] * mid[0] + n[1] * mid[1] + n[2] * mid[2] < 0.0 {
                t.swap(1, 2);
            }
            let v = |q: [f64; 3]| format!("[{:.9}, {:.9}, {:.9}]", q[0], q[1], q[2]);
            out += &format!(
                "\n[[shapes]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"glass\"\n",
                v(t[0]),
                v(t[1]),
                v(t[2])
            );
        }
        // The slit: the rectangle [-1, 1]² (facing +z) scaled to its width and a height that
        // covers the whole image, turned by look_at to face the prism's exit point.
        let pixel = 2.0 * self.tan_half / WIDTH as f64; // radians a pixel, at the centre
        let half_width = 0.5 * SLIT_PIXELS * pixel * SLIT_DISTANCE;
        out += &format!(
            r#"
[[shapes]]
type = "rectangle"
emission = {emission}
two_sided = true
to_world = [{{ scale = [{half_width:.9}, 20.0, 1.0] }}, {{ look_at = {{ origin = {}, target = {} }} }}]
"#,
            v3(self.slit, 0.0),
            v3(self.exit, 0.0),
        );
        out
    }
}

/// Luminance of each column (summed over rows), from the film's linear sRGB.
fn column_luminance(f: &Film) -> Vec<f64> {
    (0..f.width)
        .map(|x| {
            (0..f.height)
                .map(|y| {
                    let [r, g, b] = f.pixel(x, y).to_array();
                    0.212_672_9 * r as f64 + 0.715_152_2 * g as f64 + 0.072_175_0 * b as f64
                })
                .sum()
        })
        .collect()
}

/// The slit's position in the image: the brightness centroid (pixel k's centre at k + 0.5) in a
/// window of ±12 columns around the brightest 5-column stretch, and the fraction of the image's
/// luminance in that window.
fn slit_column(f: &Film) -> (f64, f64) {
    let lum = column_luminance(f);
    let n = lum.len();
    let smooth = |i: usize| (i.saturating_sub(2)..(i + 3).min(n)).map(|j| lum[j]).sum::<f64>();
    let peak = (0..n).max_by(|&a, &b| smooth(a).total_cmp(&smooth(b))).unwrap();
    let window = peak.saturating_sub(12)..(peak + 13).min(n);
    let (mut w, mut c) = (0.0, 0.0);
    for i in window {
        w += lum[i];
        c += lum[i] * (i as f64 + 0.5);
    }
    let total: f64 = lum.iter().sum();
    assert!(w > 0.0, "the slit is not in the image");
    (c / w, w / total)
}

fn band(lambda: f64) -> String {
    format!(
        "{{ wavelengths = [{:.1}, {lambda:.1}, {:.1}], values = [0.0, 1.0, 0.0] }}",
        lambda - 5.0,
        lambda + 5.0
    )
}

#[test]
fn the_prism_geometry_is_at_minimum_deviation_and_the_predictions_are_apart() {
    let s = setup();
    // lancer's BK7 is the catalogue's Sellmeier fit.
    let glass = named_glass("BK7").unwrap();
    for l in [450.0, 550.0, 587.5618, 650.0] {
        assert!((glass.ior(l as f32) as f64 - bk7(l)).abs() < 2e-6, "{l} nm");
    }
    assert!((bk7(587.5618) - 1.5168).abs() < 5e-5);
    // The central camera ray at 550 nm: refracted at 30° inside (the internal ray is along −z,
    // parallel to the base, through both face middles) and deviated by exactly D_min.
    let n = bk7(550.0);
    let (e, inside, x, out) = s.trace(s.forward, n).unwrap();
    eprintln!(
        "D_min(550) = {:.5}°, incidence {:.5}°",
        s.d_min_550.to_degrees(),
        ((s.d_min_550 + s.apex) / 2.0).to_degrees()
    );
    assert!(sub(e, s.entry).iter().all(|v| v.abs() < 1e-12), "{e:?}");
    assert!(sub(x, s.exit).iter().all(|v| v.abs() < 1e-12), "{x:?}");
    assert!(inside[0].abs() < 1e-12 && (inside[1] + 1.0).abs() < 1e-12, "{inside:?}");
    assert!(
        cross(normalize(sub(s.b2, s.b1)), inside).abs() < 1e-12,
        "parallel to the base"
    );
    assert!((angle_between(s.forward, out) - s.d_min_550).abs() < 1e-12);
    assert!(sub(out, s.d_out).iter().all(|v| v.abs() < 1e-12));
    // So the slit appears in the middle of the image at 550 nm.
    assert!((s.column(n) - WIDTH as f64 / 2.0).abs() < 1e-6, "{}", s.column(n));
    // The three wavelengths land well apart, blue right of green, red left of it (a larger
    // index needs a camera ray turned towards +x, the image's right), all inside the image.
    let cols: Vec<f64> = [450.0, 550.0, 650.0].iter().map(|&l| s.column(bk7(l))).collect();
    eprintln!("predicted columns 450/550/650 nm: {cols:?}");
    assert!(cols[0] - cols[1] > 10.0 && cols[1] - cols[2] > 10.0, "{cols:?}");
    assert!(
        cols.iter().all(|&c| (20.0..WIDTH as f64 - 20.0).contains(&c)),
        "{cols:?}"
    );
    // And the deviations there are the minimum deviations of their own index, within a
    // fraction of a pixel (near minimum deviation D depends on the incidence only to second
    // order; the slit's distance makes the parallax small).
    let pixel = 2.0 * s.tan_half / WIDTH as f64;
    for (l, c) in [450.0, 550.0, 650.0].iter().zip(&cols) {
        let dev = s.deviation_at(*c);
        let dm = d_min(bk7(*l), s.apex);
        eprintln!(
            "{l} nm: deviation {:.5}°, D_min {:.5}°",
            dev.to_degrees(),
            dm.to_degrees()
        );
        assert!((dev - dm).abs() < 0.5 * pixel, "{l} nm");
    }
}

#[test]
fn a_bk7_prism_deviates_each_wavelength_to_its_sellmeier_angle() {
    let s = setup();
    let mut measured = Vec::new();
    for lambda in [450.0, 550.0, 650.0] {
        let sc = scene(&s.toml(true, &band(lambda)));
        let film = render_scene(&sc, SPP, 2, SEED);
        let (col, frac) = slit_column(&film);
        let at_centre = s.column(bk7(lambda));
        let expect = s.band_column(lambda);
        eprintln!(
            "{lambda} nm: measured column {col:.3}, expected {expect:.3} (band-weighted; \
             {at_centre:.3} at {lambda} nm exactly), {:.1} % of the light in the window, \
             deviation {:.4}°",
            100.0 * frac,
            s.deviation_at(col).to_degrees()
        );
        assert!(frac > 0.95, "{lambda} nm: stray light, {frac}");
        assert!((col - expect).abs() < 1.0, "{lambda} nm: column {col} vs {expect}");
        assert!(
            (col - at_centre).abs() < 1.0,
            "{lambda} nm: column {col} vs {at_centre}"
        );
        measured.push(col);
    }
    // Red is deviated least, then green, then blue: on the image, red left of green left of blue.
    let dev: Vec<f64> = measured.iter().map(|&c| s.deviation_at(c)).collect();
    assert!(dev[2] < dev[1] && dev[1] < dev[0], "deviations 450/550/650 nm: {dev:?}");
    assert!(measured[2] < measured[1] && measured[1] < measured[0], "{measured:?}");
}

#[test]
fn an_rgb_render_puts_a_white_slit_at_the_550_nm_position() {
    let s = setup();
    let sc = scene(&s.toml(false, "[1.0, 1.0, 1.0]"));
    let film = render_scene(&sc, SPP, 2, SEED);
    let (col, frac) = slit_column(&film);
    let expect = s.column(bk7(550.0));
    eprintln!("RGB white slit: measured column {col:.3}, expected {expect:.3}");
    assert!(frac > 0.95, "stray light, {frac}");
    assert!((col - expect).abs() < 1.0, "column {col} vs {expect}");
}
