//! Scenes: the file format (`description`, `parse`), loading into a render-ready [`Scene`]
//! (`load`), the scenes compiled into the binary (`builtin`) and `lancer info` (`info`).

mod bidir_desc;
pub mod builtin;
pub mod description;
mod error;
pub mod film_desc;
mod hash;
pub mod implicit_desc;
pub mod import;
mod info;
mod interaction;
pub mod ior_desc;
mod limits;
mod load;
mod load_implicit;
mod load_material;
mod load_mesh;
mod load_opacity;
mod material_desc;
pub mod opacity_desc;
mod parse;
mod photon_desc;
pub mod radiosity_desc;
pub mod spectrum_desc;
pub mod values;

pub use error::{SceneError, SpanError};
pub use info::describe;
pub use interaction::Interaction;
pub use limits::{
    available_memory, bytes, format_limit, grouped, parse_count, parse_memory, Limit, Limits, LoadOptions,
};
pub use load::{check_film_pixels, load_file, load_file_with, load_str, load_str_with, MAX_PIXELS};
pub use parse::parse_scene;

use crate::accel::Accel;
use crate::camera::{tan_half_extents, Camera, FovAxis};
use crate::film::Filter;
use crate::integrator::IntegratorConfig;
use crate::light::Light;
use crate::material::Material;
use crate::math::{Aabb, Ray};
use crate::shape::{Hit, Shape};
use crate::spectrum::Wavelengths;

/// Image settings of a scene: resolution, samples per pixel, filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Pixel filter.
    pub filter: Filter,
    /// Adaptive sampling's threshold (`[film] adaptive_threshold`), off when `None`.
    pub adaptive_threshold: Option<f32>,
    /// Adaptive sampling's first samples per pixel (`[film] min_spp`, default 16).
    pub min_spp: u32,
    /// Spectral rendering (`[film] spectral`, `--spectral`): each camera sample carries four
    /// wavelengths instead of three RGB channels.
    pub spectral: bool,
}

impl FilmSettings {
    /// The scene's adaptive sampling, if it asks for it.
    pub fn adaptive(&self) -> Option<crate::film::Adaptive> {
        self.adaptive_threshold.map(|threshold| crate::film::Adaptive {
            threshold,
            min_spp: self.min_spp,
        })
    }
}

/// What the renderer needs to know about each primitive besides its geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimInfo {
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Per-triangle material indices of a mesh that uses its file's materials.
    pub face_materials: Option<std::sync::Arc<[u32]>>,
    /// Index into [`Scene::lights`] when the primitive is emissive.
    pub light: Option<u32>,
    /// Index of the `[[shapes]]` entry it came from.
    pub source: u32,
}

/// What `lancer info` reports about a mesh file.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSummary {
    /// The file.
    pub file: std::path::PathBuf,
    /// Vertices kept.
    pub vertices: usize,
    /// Triangles kept.
    pub triangles: usize,
    /// Zero-area triangles dropped while loading.
    pub degenerate_dropped: usize,
    /// Shapes that use it.
    pub instances: usize,
    /// Bytes of vertices, indices and BVH.
    pub bytes: usize,
    /// Seconds to build its BVH.
    pub build_seconds: f64,
}

/// A render-ready scene: names resolved to indices, transforms applied, lights and the
/// acceleration structure built.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Field of view and its axis, to rebuild the camera at another resolution.
    pub fov: (f32, FovAxis),
    /// Resolution, spp, filter.
    pub film: FilmSettings,
    /// Where each sample's random numbers come from.
    pub sampler: crate::sampling::SamplerKind,
    /// The integrator and its parameters.
    pub integrator: IntegratorConfig,
    /// All primitives.
    pub shapes: Vec<Shape>,
    /// Per-primitive material and light, parallel to `shapes`.
    pub prims: Vec<PrimInfo>,
    /// Materials, referenced by index.
    pub materials: Vec<Material>,
    /// Material names, parallel to `materials`.
    pub material_names: Vec<String>,
    /// Lights: point lights and one area light per emissive primitive.
    pub lights: Vec<Light>,
    /// Probabilities of choosing each light for light sampling (∝ power).
    pub light_distribution: Option<crate::sampling::Distribution1D>,
    /// Index of the environment light, if any (what rays that escape see).
    pub environment: Option<u32>,
    /// Number of `[[shapes]]` entries in the file.
    pub source_shapes: usize,
    /// The mesh files loaded (each once, however many shapes use it).
    pub meshes: Vec<MeshSummary>,
    accel: Accel,
}

impl Scene {
    /// The closest hit along `ray` with 0 < t < t_max.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        self.accel.intersect(&self.shapes, ray, t_max)
    }

    /// True when something blocks `ray` before `t_max`.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.accel.occluded(&self.shapes, ray, t_max)
    }

    /// The full description of a hit (second phase of intersection).
    #[inline]
    pub fn interaction(&self, ray: &Ray, hit: &Hit) -> Interaction {
        let sh = crate::shape::ShapeHit {
            t: hit.t,
            uv: hit.uv,
            sub: hit.sub,
        };
        let g = self.shapes[hit.prim as usize].geometry(ray, &sh);
        let info = &self.prims[hit.prim as usize];
        let material = match &info.face_materials {
            Some(m) => m[hit.sub as usize],
            None => info.material,
        };
        Interaction::new(g, -ray.d.normalize(), hit.prim, material, info.light)
    }

    /// Radius of a sphere around the bounded geometry (at least 1), for lights at infinity.
    pub fn radius(&self) -> f32 {
        let b = self.bounds();
        if b.is_empty() {
            1.0
        } else {
            (0.5 * b.extent().length()).max(1.0)
        }
    }

    /// The BSDF at a hit: its material evaluated at the hit's uv (textures resolved) and at
    /// the sample's wavelengths `wl` (which a dispersive material reduces to the hero).
    #[inline]
    pub fn bsdf(&self, it: &Interaction, wl: &mut Wavelengths) -> crate::material::Bsdf {
        self.materials[it.material as usize].bsdf(it.geo.uv, wl)
    }

    /// Radiance the surface at `it` emits towards `it.wo` (zero unless it is an area light,
    /// and on the back of a one-sided emitter).
    #[inline]
    pub fn emitted(&self, it: &Interaction, wl: &Wavelengths) -> crate::spectrum::Spectrum {
        match it.light.map(|l| &self.lights[l as usize]) {
            Some(Light::Area(a)) => a.le(it.geo.n, it.wo, wl),
            _ => crate::spectrum::Spectrum::ZERO,
        }
    }

    /// Radiance arriving along a ray that escapes the scene.
    #[inline]
    pub fn escaped(&self, ray: &Ray, wl: &Wavelengths) -> crate::spectrum::Spectrum {
        match self.environment.map(|i| &self.lights[i as usize]) {
            Some(Light::Environment(e)) => e.le(wl),
            Some(Light::EnvMap(e)) => e.le(ray.d, wl),
            _ => crate::spectrum::Spectrum::ZERO,
        }
    }

    /// Warnings gathered while rendering: implicit surfaces whose user-given Lipschitz bound was
    /// proved too low (or is far too high), and rays that ran out of march steps.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, shape) in self.shapes.iter().enumerate() {
            if let Shape::Implicit(imp) = shape {
                let source = self.prims[i].source + 1;
                if let Some(w) = imp.surface.warning() {
                    out.push(format!("implicit, [[shapes]] entry {source}: {w}"));
                }
                let capped = imp.surface.capped_rays();
                if capped > 0 {
                    out.push(format!(
                        "implicit, [[shapes]] entry {source}: {capped} rays spent {} field evaluations without finding the surface and were counted as misses (a larger tolerance or step helps)",
                        crate::shape::implicit::MAX_EVALS
                    ));
                }
            }
        }
        out
    }

    /// Bounds of everything bounded (planes excluded).
    pub fn bounds(&self) -> Aabb {
        self.accel.bounds()
    }

    /// Changes the resolution, keeping the field of view along its axis.
    pub fn set_resolution(&mut self, width: u32, height: u32) {
        self.film.width = width;
        self.film.height = height;
        let tan = tan_half_extents(self.fov.0, self.fov.1, width, height);
        match &mut self.camera {
            Camera::Perspective(c) => c.tan_half = tan,
            Camera::ThinLens(c) => c.pinhole.tan_half = tan,
        }
    }
}
