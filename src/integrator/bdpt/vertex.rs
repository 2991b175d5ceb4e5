//! Path vertices and the densities bidirectional MIS needs (pbrt-v3 §16.3.1, `Vertex`):
//! every vertex keeps the density with which it was sampled from its predecessor on its own
//! subpath (`pdf_fwd`) and the density with which the other direction would have sampled it
//! (`pdf_rev`), both per unit area (per unit solid angle for vertices at infinity).

use crate::light::{Light, SceneSphere};
use crate::material::{Bsdf, TransportMode};
use crate::math::{offset_ray_origin, Frame, Ray, Vec3A, PI};
use crate::scene::{Interaction, Scene};
use crate::spectrum::{Spectrum, Wavelengths};

/// What a vertex is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The camera's lens point.
    Camera,
    /// A point on a light (the start of a light subpath, or a point sampled on a light), or
    /// where a camera ray escaped to the environment.
    Light,
    /// A scattering point on a surface.
    Surface,
}

/// One vertex of a camera or light subpath.
#[derive(Clone, Copy, Debug)]
pub struct Vertex {
    /// What it is.
    pub kind: Kind,
    /// Position (for a vertex at infinity: a point one unit along its direction, or on the
    /// disk a light at infinity shoots through).
    pub p: Vec3A,
    /// Rounding error bound of `p`.
    pub p_err: Vec3A,
    /// Geometric normal; zero for points not on a surface (camera, point lights).
    pub n: Vec3A,
    /// Shading frame (surfaces).
    pub frame: Frame,
    /// Unit direction towards the previous vertex of its subpath (surfaces).
    pub wo: Vec3A,
    /// The BSDF (surfaces).
    pub bsdf: Option<Bsdf>,
    /// The light: the emitter of a surface, the source of a light vertex (`None` for an
    /// escaped camera ray with no environment).
    pub light: Option<u32>,
    /// The primitive of a surface vertex (`u32::MAX` elsewhere).
    pub prim: u32,
    /// A light vertex at infinity (environment or directional light).
    pub infinite: bool,
    /// Throughput from the subpath's start up to this vertex (importance or radiance over
    /// the densities).
    pub beta: Spectrum,
    /// Area density of sampling this vertex from the previous one of its subpath.
    pub pdf_fwd: f32,
    /// Area density of sampling it from the next one (the reverse direction).
    pub pdf_rev: f32,
    /// Sampled by a delta BSDF lobe.
    pub delta: bool,
}

impl Vertex {
    fn base(kind: Kind, p: Vec3A, beta: Spectrum, pdf_fwd: f32) -> Self {
        Self {
            kind,
            p,
            p_err: Vec3A::ZERO,
            n: Vec3A::ZERO,
            frame: Frame::from_normal(Vec3A::Z),
            wo: Vec3A::ZERO,
            bsdf: None,
            light: None,
            prim: u32::MAX,
            infinite: false,
            beta,
            pdf_fwd,
            pdf_rev: 0.0,
            delta: false,
        }
    }

    /// The camera vertex at `p` with throughput `beta`.
    pub fn camera(p: Vec3A, beta: Spectrum) -> Self {
        Self::base(Kind::Camera, p, beta, 0.0)
    }

    /// A light vertex at `p` (normal `n`, zero for none) of light `light`.
    pub fn light(light: u32, p: Vec3A, n: Vec3A, infinite: bool, beta: Spectrum, pdf_fwd: f32) -> Self {
        let mut v = Self::base(Kind::Light, p, beta, pdf_fwd);
        v.n = n;
        v.light = Some(light);
        v.infinite = infinite;
        // No intersection error bound comes with a light sample: a relative 2⁻¹⁹.
        v.p_err = Vec3A::splat(p.abs().max_element() * 2e-6 + 1e-7);
        v
    }

    /// Where the camera ray `ray` (leaving `prev`) escaped: a light vertex at infinity.
    pub fn escaped(scene: &Scene, ray: &Ray, beta: Spectrum, pdf_fwd: f32) -> Self {
        let mut v = Self::base(Kind::Light, ray.o + ray.d, beta, pdf_fwd);
        v.n = -ray.d;
        // The exact direction back, which ray.o + ray.d − prev.p only approximates.
        v.wo = -ray.d;
        v.light = scene.environment;
        v.infinite = true;
        v
    }

    /// The unit direction from this vertex to `other`: for an escaped camera ray (towards the
    /// vertex it left), the ray's own direction reversed.
    #[inline]
    fn towards(&self, other: &Vertex) -> Vec3A {
        if self.infinite && self.wo != Vec3A::ZERO {
            self.wo
        } else {
            (other.p - self.p).normalize_or_zero()
        }
    }

    /// The surface vertex at `it` with BSDF `bsdf`, sampled from `prev` with solid-angle
    /// density `pdf` (converted here to area).
    pub fn surface(it: &Interaction, bsdf: Bsdf, beta: Spectrum, pdf: f32, prev: &Vertex) -> Self {
        let mut v = Self::base(Kind::Surface, it.geo.p, beta, 0.0);
        v.p_err = it.geo.p_err;
        v.n = it.geo.n;
        v.frame = it.frame;
        v.wo = it.wo;
        v.bsdf = Some(bsdf);
        v.light = it.light;
        v.prim = it.prim;
        v.pdf_fwd = prev.convert_density(pdf, &v);
        v
    }

    /// True unless the vertex is a point (camera, point and spot lights).
    #[inline]
    pub fn on_surface(&self) -> bool {
        self.n != Vec3A::ZERO
    }

    /// The shading normal (the geometric one off surfaces).
    #[inline]
    pub fn ns(&self) -> Vec3A {
        match self.kind {
            Kind::Surface => self.frame.n,
            _ => self.n,
        }
    }

    /// True when a deterministic connection can reach it: surfaces with a non-delta part,
    /// the camera, and lights other than directional ones.
    pub fn connectible(&self, scene: &Scene) -> bool {
        match self.kind {
            Kind::Camera => true,
            Kind::Surface => self.bsdf.is_some_and(|b| b.has_smooth_part()),
            Kind::Light => !matches!(
                self.light.map(|l| &scene.lights[l as usize]),
                Some(Light::Directional(_))
            ),
        }
    }

    /// True for light vertices and emissive surfaces.
    #[inline]
    pub fn is_light(&self) -> bool {
        self.kind == Kind::Light || (self.kind == Kind::Surface && self.light.is_some())
    }

    /// A light vertex of a point, spot or directional light.
    pub fn is_delta_light(&self, scene: &Scene) -> bool {
        self.kind == Kind::Light && self.light.is_some_and(|l| scene.lights[l as usize].is_delta())
    }

    /// A light vertex at infinity.
    #[inline]
    pub fn is_infinite_light(&self) -> bool {
        self.kind == Kind::Light && self.infinite
    }

    /// The BSDF value towards `next` (times the shading-normal correction of importance
    /// transport, Veach 1997 §5.3); zero off surfaces.
    pub fn f(&self, next: &Vertex, mode: TransportMode) -> Spectrum {
        let Some(bsdf) = &self.bsdf else {
            return Spectrum::ZERO;
        };
        let wi = (next.p - self.p).normalize_or_zero();
        if wi == Vec3A::ZERO {
            return Spectrum::ZERO;
        }
        let f = bsdf.eval(self.frame.to_local(self.wo), self.frame.to_local(wi), mode);
        f * correct_shading_normal(self.n, self.frame.n, self.wo, wi, mode)
    }

    /// Converts the solid-angle density `pdf` of the direction from here to `next` into an
    /// area density at `next` (unchanged for a vertex at infinity).
    pub fn convert_density(&self, pdf: f32, next: &Vertex) -> f32 {
        if next.is_infinite_light() {
            return pdf;
        }
        let w = next.p - self.p;
        let d2 = w.length_squared();
        if d2 == 0.0 {
            return 0.0;
        }
        let mut pdf = pdf / d2;
        if next.on_surface() {
            pdf *= next.n.dot(w).abs() / d2.sqrt();
        }
        pdf
    }

    /// The area density with which this vertex samples `next` after arriving from `prev`
    /// (`None` only for the camera).
    pub fn pdf(&self, scene: &Scene, sphere: &SceneSphere, prev: Option<&Vertex>, next: &Vertex) -> f32 {
        if self.kind == Kind::Light {
            return self.pdf_light(scene, sphere, next);
        }
        let wn = (next.p - self.p).normalize_or_zero();
        if wn == Vec3A::ZERO {
            return 0.0;
        }
        let pdf = match self.kind {
            Kind::Camera => scene.camera.pdf_we(&Ray::new(self.p, wn)).1,
            _ => {
                let (Some(bsdf), Some(prev)) = (&self.bsdf, prev) else {
                    return 0.0;
                };
                let wp = (prev.p - self.p).normalize_or_zero();
                bsdf.pdf(self.frame.to_local(wp), self.frame.to_local(wn))
            }
        };
        self.convert_density(pdf, next)
    }

    /// The area density at `next` of light leaving this light vertex (or emissive surface)
    /// towards it: the emission's direction density converted to area, or for a light at
    /// infinity the density of the disk it shoots through, projected onto `next`.
    pub fn pdf_light(&self, scene: &Scene, sphere: &SceneSphere, next: &Vertex) -> f32 {
        let d2 = (next.p - self.p).length_squared();
        if d2 == 0.0 {
            return 0.0;
        }
        let w = self.towards(next);
        let mut pdf = if self.infinite {
            1.0 / (PI * sphere.radius * sphere.radius)
        } else {
            let Some(l) = self.light else {
                return 0.0;
            };
            scene.lights[l as usize].pdf_le(&scene.shapes, sphere, self.n, w).1 / d2
        };
        if next.on_surface() {
            pdf *= next.n.dot(w).abs();
        }
        pdf
    }

    /// The density with which a light subpath starts at this light vertex (or emissive
    /// surface) and heads for `next`: the light's selection probability times its area
    /// density, or for a light at infinity the solid-angle density of the direction.
    pub fn pdf_light_origin(&self, scene: &Scene, sphere: &SceneSphere, next: &Vertex) -> f32 {
        let w = self.towards(next);
        if self.infinite {
            return infinite_light_density(scene, w);
        }
        let (Some(l), Some(dist)) = (self.light, &scene.light_distribution) else {
            return 0.0;
        };
        let pos = scene.lights[l as usize].pdf_le(&scene.shapes, sphere, self.n, w).0;
        pos * dist.pmf(l as usize)
    }

    /// Radiance this light vertex (or emissive surface) sends towards `to`.
    pub fn le(&self, scene: &Scene, to: &Vertex, wl: &Wavelengths) -> Spectrum {
        if !self.is_light() {
            return Spectrum::ZERO;
        }
        let w = self.towards(to);
        if self.infinite {
            return scene.escaped(&Ray::new(to.p, -w), wl);
        }
        match self.light.map(|l| &scene.lights[l as usize]) {
            Some(Light::Area(a)) => a.le(self.n, w, wl),
            _ => Spectrum::ZERO,
        }
    }
}

/// The density of light paths starting at the environment and travelling along `w` (into the
/// scene): its selection probability times the density of the direction of arrival `-w`.
pub fn infinite_light_density(scene: &Scene, w: Vec3A) -> f32 {
    let (Some(e), Some(dist)) = (scene.environment, &scene.light_distribution) else {
        return 0.0;
    };
    let l = &scene.lights[e as usize];
    dist.pmf(e as usize) * l.pdf_li(&scene.shapes, Vec3A::ZERO, -w, Vec3A::ZERO)
}

/// Shading normals make importance transport non-symmetric (Veach 1997 §5.3): a light path
/// scattering from `wo` to `wi` is weighted by |wo·ns| |wi·ng| / (|wo·ng| |wi·ns|).
#[inline]
pub fn correct_shading_normal(ng: Vec3A, ns: Vec3A, wo: Vec3A, wi: Vec3A, mode: TransportMode) -> f32 {
    if mode == TransportMode::Radiance || ng == ns {
        return 1.0;
    }
    let den = wo.dot(ng).abs() * wi.dot(ns).abs();
    if den == 0.0 {
        return 0.0;
    }
    wo.dot(ns).abs() * wi.dot(ng).abs() / den
}

/// True when nothing blocks the segment between `a` and `b` (each end offset off its surface
/// by its error bound; a vertex at infinity is reached by an unbounded ray).
pub fn unoccluded(scene: &Scene, a: &Vertex, b: &Vertex) -> bool {
    let (a, b) = if a.is_infinite_light() { (b, a) } else { (a, b) };
    if b.is_infinite_light() {
        let d = (b.p - a.p).normalize_or_zero();
        let o = offset(a, d);
        return !scene.occluded(&Ray::new(o, d), f32::INFINITY);
    }
    let o = offset(a, b.p - a.p);
    let target = offset(b, o - b.p);
    let d = target - o;
    let dist = d.length();
    if dist.is_nan() || dist <= 0.0 {
        return true;
    }
    !scene.occluded(&Ray::new(o, d / dist), dist * (1.0 - 1e-4))
}

fn offset(v: &Vertex, w: Vec3A) -> Vec3A {
    if v.on_surface() {
        offset_ray_origin(v.p, v.p_err, v.n, w)
    } else {
        v.p
    }
}
