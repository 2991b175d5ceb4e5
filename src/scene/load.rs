//! [`SceneDesc`] → render-ready [`Scene`]: resolves material names, applies transforms,
//! expands cubes into rectangles, creates area lights, builds the acceleration structure.

use super::description::*;
use super::error::{SceneError, SpanError};
use super::limits::{Budget, Limit, LoadOptions};
use super::load_material::{build_materials, ImageCache};
use super::load_mesh::{MaterialLibrary, MeshCache};
use super::parse::parse_scene;
use super::{FilmSettings, PrimInfo, Scene};
use crate::accel::Accel;
use crate::camera::{tan_half_extents, Camera, Perspective, ThinLens};
use crate::integrator::{AmbientOcclusion, Aov, Direct, IntegratorConfig, PathTracer, PhotonMapper, Sppm, Whitted};
use crate::light::{
    AreaLight, ConstantEnvironment, DirectionalLight, EnvMap, EnvMapping, Light, PointLight, SpotLight,
};
use crate::material::Material;
use crate::math::Frame;
use crate::math::{Affine3A, Mat4, Transform, Vec3, Vec3A, Vec4};
use crate::sampling::Distribution1D;
use crate::shape::{Cylinder, Disk, Plane, Rectangle, Shape, Sphere, Triangle};
use crate::spectrum::{EmissionSpectrum, Spectrum};
use std::collections::HashMap;
use std::path::Path;
use toml::Spanned;

/// The most pixels an image may have by default (64 Mpixel: the film then needs about 1 GiB);
/// [`Limit::FilmPixels`] raises it.
pub const MAX_PIXELS: u64 = 1 << 26;

/// Reads and loads a scene file, with the default [`Limits`](super::Limits) and no memory
/// budget: [`load_file_with`] with `LoadOptions::default()`.
pub fn load_file(path: &Path) -> Result<Scene, SceneError> {
    load_file_with(path, &LoadOptions::default())
}

/// Reads and loads a scene file under `opts`: every count the scene asks for is checked
/// against `opts.limits`, and its meshes, images and volumes against `opts.max_memory`, from
/// their headers, before they are allocated. Errors name the limit, the value found and the
/// command-line option that raises it.
pub fn load_file_with(path: &Path, opts: &LoadOptions) -> Result<Scene, SceneError> {
    let bytes = crate::files::read_regular(path).map_err(|error| SceneError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let src = String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let src = String::from_utf8_lossy(e.as_bytes()).into_owned();
        SceneError::at(path, &src, valid..valid + 1, "the file is not valid UTF-8 text")
    })?;
    load_str_with(&src, path, opts)
}

/// Loads a scene from its text; `path` names it in errors, and files it refers to (meshes)
/// are found relative to its folder. Default limits, no memory budget.
pub fn load_str(src: &str, path: &Path) -> Result<Scene, SceneError> {
    load_str_with(src, path, &LoadOptions::default())
}

/// [`load_str`] under `opts` (see [`load_file_with`]).
pub fn load_str_with(src: &str, path: &Path, opts: &LoadOptions) -> Result<Scene, SceneError> {
    let desc = parse_scene(src).map_err(|e| e.in_file(path, src))?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    build(&desc, &dir, opts, src, HashMap::new()).map_err(|e| e.in_file(path, src))
}

/// Loads the lancer text of an imported scene (Mitsuba, pbrt): `path` is the original file
/// (files are found relative to its folder) and `inline` holds the meshes that were inline in
/// it, under the file names the text gives them. Errors are spans in `src`, for
/// [`Imported::map_error`](super::import::Imported::map_error) to place in the original.
pub fn load_imported(
    src: &str,
    path: &Path,
    inline: Vec<(String, crate::mesh::TriangleMesh)>,
    opts: &LoadOptions,
) -> Result<Scene, SpanError> {
    let desc = parse_scene(src)?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    build(&desc, &dir, opts, src, inline.into_iter().collect())
}

/// The film limit's error for a `width` × `height` image, when it exceeds `limit` pixels.
pub fn check_film_pixels(width: u32, height: u32, limit: u64) -> Result<(), String> {
    let n = width as u64 * height as u64;
    if n > limit {
        let found = format!(
            "an image of {width} × {height} = {} pixels is too large",
            super::grouped(n)
        );
        return Err(Limit::FilmPixels.exceeded(found, limit));
    }
    Ok(())
}

fn v3(p: [f32; 3]) -> Vec3A {
    Vec3A::from_array(p)
}

/// Composes the steps of a `to_world` in the order written.
pub fn transform(desc: &Spanned<TransformDesc>) -> Result<Transform, SpanError> {
    let span = desc.span();
    let bad = |m: &str| SpanError::new(span.clone(), m.to_string());
    let mut total = Transform::IDENTITY;
    for step in &desc.get_ref().0 {
        let m = match step {
            TransformStep::Translate(t) => Affine3A::from_translation(Vec3::from_array(t.0)),
            TransformStep::Scale(s) => {
                let s = match s {
                    ScaleDesc::Uniform(v) => Vec3::splat(*v),
                    ScaleDesc::PerAxis(v) => Vec3::from_array(*v),
                };
                if !s.is_finite() || s.cmpeq(Vec3::ZERO).any() {
                    return Err(bad("a scale must be finite and non-zero on every axis"));
                }
                Affine3A::from_scale(s)
            }
            TransformStep::Rotate(r) => {
                Affine3A::from_axis_angle(Vec3::from_array(r.axis.0).normalize(), r.angle.0.to_radians())
            }
            TransformStep::Matrix(rows) => {
                let r = |i: usize| Vec4::new(rows[i][0].0, rows[i][1].0, rows[i][2].0, rows[i][3].0);
                if r(3) != Vec4::W {
                    return Err(bad("the last row of a to_world matrix must be [0, 0, 0, 1] (projective matrices are not supported)"));
                }
                Affine3A::from_mat4(Mat4::from_cols(r(0), r(1), r(2), r(3)).transpose())
            }
            TransformStep::LookAt(l) => {
                Transform::look_at(v3(l.origin.0), v3(l.target.0), v3(l.up.0))
                    .ok_or_else(|| {
                        bad("look_at needs distinct origin and target and an up direction not parallel to the view")
                    })?
                    .m
            }
        };
        let t = Transform::new(m).ok_or_else(|| bad("this transform is singular (not invertible)"))?;
        total = total.then(&t);
    }
    Transform::new(total.m).ok_or_else(|| bad("the composed transform is singular (not invertible)"))
}

/// `src` (the scene's text, or "") locates the errors of keys whose spans the description
/// does not keep.
fn build(
    desc: &SceneDesc,
    dir: &Path,
    opts: &LoadOptions,
    src: &str,
    inline: HashMap<String, crate::mesh::TriangleMesh>,
) -> Result<Scene, SpanError> {
    let limits = &opts.limits;
    let budget = std::cell::RefCell::new(Budget::new(opts));
    let film_desc = &desc.film.value;
    let (width, height) = (film_desc.width.0, film_desc.height.0);
    check_film_pixels(width, height, limits.film_pixels).map_err(|m| SpanError::new(desc.film.span.clone(), m))?;
    check_photons(desc, limits.photons, src)?;
    let film = FilmSettings {
        width,
        height,
        spp: film_desc.spp.0,
        filter: film_desc.filter,
        adaptive_threshold: film_desc.adaptive_threshold.map(|t| t.0),
        min_spp: film_desc.min_spp.0,
        spectral: film_desc.spectral,
    };
    let (camera, fov) = build_camera(&desc.camera, width, height)?;
    let integrator = match &desc.integrator {
        IntegratorDesc::Whitted(w) => IntegratorConfig::Whitted(Whitted {
            max_depth: w.max_depth.0,
            light_samples: w.light_samples.0,
        }),
        IntegratorDesc::Path(p) => {
            let d = *p.max_depth.get_ref();
            let max_depth = match d {
                -1 => None,
                0..=100_000 => Some(d as u32),
                _ => {
                    return Err(SpanError::new(
                        p.max_depth.span(),
                        format!("expected max_depth = -1 (unlimited) or from 0 to 100000, found {d}"),
                    ))
                }
            };
            IntegratorConfig::Path(PathTracer {
                max_depth,
                rr_depth: p.rr_depth.0,
            })
        }
        IntegratorDesc::Direct(d) => IntegratorConfig::Direct(Direct {
            emitter_samples: d.emitter_samples.0,
            bsdf_samples: d.bsdf_samples.0,
        }),
        IntegratorDesc::Ao(a) => IntegratorConfig::Ao(AmbientOcclusion {
            samples: a.samples.0,
            max_distance: a.max_distance.map_or(f32::INFINITY, |d| d.0),
        }),
        IntegratorDesc::Normals(_) => IntegratorConfig::Aov(Aov::Normals),
        IntegratorDesc::Albedo(_) => IntegratorConfig::Aov(Aov::Albedo),
        // Radii left out are set from the scene's size once it is known (`default_radii`).
        IntegratorDesc::Photon(p) => IntegratorConfig::Photon(PhotonMapper {
            photons: p.photons.0 as u64,
            caustic_photons: p.caustic_photons.unwrap_or(p.photons).0 as u64,
            k: p.k.0,
            gather_k: p.gather_k.0,
            max_radius: p.max_radius.map_or(f32::NAN, |r| r.0),
            filter: p.filter,
            final_gather: p.final_gather.0,
            max_depth: p.max_depth.0,
        }),
        IntegratorDesc::Sppm(p) => IntegratorConfig::Sppm(Sppm {
            photons: p.photons.0 as u64,
            alpha: p.alpha.0,
            initial_radius: p.initial_radius.map_or(f32::NAN, |r| r.0),
            max_depth: p.max_depth.0,
        }),
        IntegratorDesc::Bdpt(b) => IntegratorConfig::Bdpt(crate::integrator::Bdpt {
            max_depth: b.max_depth.0,
            strategy: match &b.strategy {
                None => None,
                Some(st) => {
                    let [s, t] = *st.get_ref();
                    let depth = (s as i64) + (t as i64) - 2;
                    if t == 0 || depth < 0 || (s, t) == (1, 1) || depth > b.max_depth.0 as i64 {
                        return Err(SpanError::new(
                            st.span(),
                            format!(
                                "expected a strategy [s, t] with t ≥ 1, s + t ≥ 2, not [1, 1], and s + t − 2 ≤ max_depth ({}), found [{s}, {t}]",
                                b.max_depth.0
                            ),
                        ));
                    }
                    Some((s, t))
                }
            },
        }),
        // The patches are cut once the geometry is built (`cut_patches`).
        IntegratorDesc::Radiosity(r) => IntegratorConfig::Radiosity(radiosity_config(&r.value, dir)),
        IntegratorDesc::Mlt(m) => IntegratorConfig::Mlt(crate::integrator::Mlt {
            max_depth: m.max_depth.0,
            bootstrap_samples: m.bootstrap_samples.0,
            chains: m.chains.0,
            large_step_probability: m.large_step_probability.0,
            sigma: m.sigma.0,
        }),
    };

    let mut images = ImageCache {
        dir,
        images: HashMap::new(),
        budget: &budget,
    };
    let (mut materials, mut material_names, by_name) = build_materials(&desc.materials, &mut images)?;

    let mut shapes = Vec::new();
    let mut prims = Vec::new();
    let mut lights = Vec::new();
    let mut default_material = None;
    let mut masks = super::load_opacity::MaskCache::default();
    let mut meshes = MeshCache::new(inline);
    for (source, s) in desc.shapes.iter().enumerate() {
        let common = &s.value.common;
        let material = match &common.material {
            Some(name) => *by_name.get(name.get_ref()).ok_or_else(|| {
                let mut known: Vec<_> = by_name.keys().map(|k| format!("`{k}`")).collect();
                known.sort();
                let known = if known.is_empty() {
                    "no materials are defined".to_string()
                } else {
                    format!("defined: {}", known.join(", "))
                };
                SpanError::new(name.span(), format!("unknown material `{}` ({known})", name.get_ref()))
            })?,
            None => *default_material.get_or_insert_with(|| {
                materials.push(Material::diffuse(Spectrum::splat(0.5)));
                material_names.push("<default diffuse>".to_string());
                materials.len() as u32 - 1
            }),
        };
        let to_world = match &common.to_world {
            Some(t) => transform(t)?,
            None => Transform::IDENTITY,
        };
        let emission = match &common.emission {
            Some(e) => Some(e.get_ref().build(e.span())?).filter(|(rgb, _)| !rgb.is_black()),
            None => None,
        };
        let (new_shapes, face_materials) = match &s.value.geometry {
            GeometryDesc::Mesh(m) => {
                let mut lib = MaterialLibrary {
                    materials: &mut materials,
                    names: &mut material_names,
                    budget: &budget,
                };
                let (instance, faces) = meshes.instance(m, dir, &to_world, emission.is_some(), material, &mut lib)?;
                (vec![Shape::Mesh(instance)], faces)
            }
            GeometryDesc::Implicit(d) => {
                if let Some(e) = &common.emission {
                    return Err(SpanError::new(
                        e.span(),
                        "an implicit surface cannot emit light (its area is not known in closed form); use a sphere, rectangle or mesh as the light",
                    ));
                }
                let shape = super::load_implicit::build_implicit(d, &s.span, &to_world, dir, &budget)?;
                (vec![Shape::Implicit(shape)], None)
            }
            GeometryDesc::Triangle(_) => {
                budget
                    .borrow()
                    .check_mesh(1, 3, false)
                    .map_err(|m| SpanError::new(s.span.clone(), m))?;
                budget.borrow_mut().add_mesh(1, 3);
                (build_geometry(s, &to_world)?, None)
            }
            _ => (build_geometry(s, &to_world)?, None),
        };
        let opacity = match &common.opacity {
            Some(o) => {
                if let Some(e) = &common.emission {
                    return Err(SpanError::new(
                        e.span(),
                        "a shape with an `opacity` mask cannot emit light (light sampling would pick points the mask removes); remove one of them",
                    ));
                }
                if let GeometryDesc::Implicit(_) = &s.value.geometry {
                    return Err(SpanError::new(
                        o.span(),
                        "opacity masks are not supported on implicit surfaces; cut the surface with CSG instead",
                    ));
                }
                Some(masks.build(o.get_ref(), o.span(), dir, &budget)?)
            }
            None => None,
        };
        if let (Some(e), GeometryDesc::Plane(_)) = (&common.emission, &s.value.geometry) {
            return Err(SpanError::new(
                e.span(),
                "an infinite plane cannot emit light (it would have infinite power); use a rectangle",
            ));
        }
        for shape in new_shapes {
            let prim = shapes.len() as u32;
            let shape = match &opacity {
                Some(o) => Shape::Masked(Box::new(crate::shape::Masked {
                    shape,
                    opacity: o.clone(),
                    salt: prim,
                })),
                None => shape,
            };
            let light = emission.clone().map(|(emission, spectrum)| {
                lights.push(Light::Area(AreaLight {
                    prim,
                    emission,
                    two_sided: common.two_sided,
                    spectrum,
                }));
                lights.len() as u32 - 1
            });
            shapes.push(shape);
            prims.push(PrimInfo {
                material,
                face_materials: face_materials.clone(),
                light,
                source: source as u32,
            });
        }
    }
    let mut environment = None;
    for l in &desc.lights {
        let light = match &l.value {
            LightDesc::Point(p) => {
                let (p_rgb, p_spectrum) = p.intensity.get_ref().build(p.intensity.span())?;
                Light::Point(PointLight {
                    position: v3(p.position.0),
                    intensity: p_rgb,
                    spectrum: p_spectrum,
                })
            }
            LightDesc::Spot(s) => {
                let (s_rgb, s_spectrum) = s.intensity.get_ref().build(s.intensity.span())?;
                let position = v3(s.position.0);
                let axis = match (&s.target, &s.direction) {
                    (Some(t), None) => (v3(t.0) - position).try_normalize(),
                    (None, Some(d)) => v3(d.0).try_normalize(),
                    (None, None) => Some(-Vec3A::Y),
                    (Some(_), Some(_)) => {
                        return Err(SpanError::new(
                            l.span.clone(),
                            "give a spot light `target` or `direction`, not both",
                        ))
                    }
                }
                .ok_or_else(|| SpanError::new(l.span.clone(), "the spot light's target is its position"))?;
                let cutoff = s.cutoff_angle.0.min(179.0);
                let start = s.falloff_start.map_or(0.75 * cutoff, |f| f.0).min(cutoff);
                Light::Spot(SpotLight {
                    position,
                    frame: Frame::from_normal(axis),
                    intensity: s_rgb,
                    spectrum: s_spectrum,
                    cos_cutoff: cutoff.to_radians().cos(),
                    cos_falloff_start: start.to_radians().cos(),
                })
            }
            LightDesc::Directional(d) => {
                let (d_rgb, d_spectrum) = d.irradiance.get_ref().build(d.irradiance.span())?;
                Light::Directional(DirectionalLight {
                    direction: v3(d.direction.0).normalize(),
                    irradiance: d_rgb,
                    spectrum: d_spectrum,
                })
            }
            LightDesc::Envmap(e) => {
                if environment.is_some() {
                    return Err(SpanError::new(
                        l.span.clone(),
                        "a scene has at most one environment light",
                    ));
                }
                let image = images.get(e.file.get_ref(), e.file.span())?;
                let to_world = match &e.to_world {
                    Some(t) => transform(t)?,
                    None => Transform::IDENTITY,
                };
                let mapping = match e.mapping {
                    EnvmapMapping::LatLong => EnvMapping::LatLong,
                    EnvmapMapping::EqualArea if image.width != image.height => {
                        return Err(SpanError::new(
                            e.file.span(),
                            format!(
                                "an equal_area map must be square; this one is {} × {}",
                                image.width, image.height
                            ),
                        ));
                    }
                    EnvmapMapping::EqualArea => EnvMapping::EqualArea,
                };
                environment = Some(lights.len() as u32);
                match EnvMap::with_mapping(image, e.scale.0, to_world, mapping) {
                    Some(map) => Light::EnvMap(map),
                    None => Light::Environment(ConstantEnvironment {
                        radiance: Spectrum::ZERO,
                        spectrum: EmissionSpectrum::from_rgb(Spectrum::ZERO),
                    }),
                }
            }
            LightDesc::Constant(c) => {
                if environment.is_some() {
                    return Err(SpanError::new(
                        l.span.clone(),
                        "a scene has at most one environment light",
                    ));
                }
                environment = Some(lights.len() as u32);
                let (c_rgb, c_spectrum) = c.radiance.get_ref().build(c.radiance.span())?;
                Light::Environment(ConstantEnvironment {
                    radiance: c_rgb,
                    spectrum: c_spectrum,
                })
            }
        };
        lights.push(light);
    }
    let accel = Accel::build(&shapes);
    let radius = {
        let b = accel.bounds();
        if b.is_empty() {
            1.0
        } else {
            (0.5 * b.extent().length()).max(1.0)
        }
    };
    let integrator = default_radii(integrator, radius);
    let powers: Vec<f32> = lights.iter().map(|l| l.power(&shapes, radius).luminance()).collect();
    let light_distribution = Distribution1D::new(&powers).or_else(|| Distribution1D::new(&vec![1.0; lights.len()]));
    let mut scene = Scene {
        camera,
        fov,
        film,
        sampler: desc.sampler,
        integrator,
        shapes,
        prims,
        materials,
        material_names,
        lights,
        light_distribution,
        environment,
        source_shapes: desc.shapes.len(),
        meshes: meshes.summaries,
        accel,
    };
    if let IntegratorDesc::Radiosity(r) = &desc.integrator {
        cut_patches(&mut scene, r, limits)?;
    }
    Ok(scene)
}

/// Refuses photon counts past `limit` (the scene format itself takes up to
/// [`MAX_PHOTONS`]), at the key in `src`.
fn check_photons(desc: &SceneDesc, limit: u64, src: &str) -> Result<(), SpanError> {
    let counts = match &desc.integrator {
        IntegratorDesc::Photon(p) => vec![
            ("photons", p.photons.0),
            ("caustic_photons", p.caustic_photons.unwrap_or(p.photons).0),
        ],
        IntegratorDesc::Sppm(p) => vec![("photons", p.photons.0)],
        _ => return Ok(()),
    };
    for (key, n) in counts {
        if n as u64 > limit {
            let found = format!("{key} = {} asks for more photon paths", super::grouped(n as u64));
            return Err(SpanError::new(
                integrator_key_span(src, key),
                Limit::Photons.exceeded(found, limit),
            ));
        }
    }
    Ok(())
}

/// Where `[integrator] key` (or, when absent, the `[integrator]` table) is in `src`.
fn integrator_key_span(src: &str, key: &str) -> std::ops::Range<usize> {
    use toml::de::{DeTable, DeValue};
    let Ok(doc) = DeTable::parse(src) else { return 0..0 };
    let Some(table) = doc.get_ref().get("integrator") else {
        return 0..0;
    };
    match table.get_ref() {
        DeValue::Table(t) => t.get(key).map_or(table.span(), |v| v.span()),
        _ => table.span(),
    }
}

/// The radiosity parameters of `d`, before the patches are cut (`cache` resolved against the
/// scene's folder).
fn radiosity_config(d: &super::radiosity_desc::RadiosityDesc, dir: &Path) -> crate::integrator::radiosity::Radiosity {
    use super::radiosity_desc::MethodDesc;
    use crate::integrator::radiosity::{Method, Radiosity};
    Radiosity {
        method: match d.method {
            MethodDesc::Hierarchical => Method::Hierarchical,
            MethodDesc::Progressive => Method::Progressive,
            MethodDesc::Matrix => Method::Matrix,
        },
        patch_size: d.patch_size.map_or(f32::NAN, |p| p.0),
        tolerance: d.tolerance.0,
        max_iterations: d.max_iterations.0,
        visibility_rays: d.visibility_rays.0,
        interpolate: d.interpolate,
        final_gather: d.final_gather.0,
        cache: d.cache.as_ref().map(|c| dir.join(c.get_ref())),
        max_patches: d.max_patches.0 as u64,
        patches: Default::default(),
        hash: 0,
        cached: None,
        save_cache: true,
    }
}

/// Cuts the scene into radiosity patches (the default size: 1/50 of the bounding diagonal),
/// and reads the cached solution if there is one.
fn cut_patches(
    scene: &mut Scene,
    desc: &Located<super::radiosity_desc::RadiosityDesc>,
    limits: &super::Limits,
) -> Result<(), SpanError> {
    use crate::integrator::radiosity::{cache, Method, Patches, Solution};
    let IntegratorConfig::Radiosity(mut cfg) = scene.integrator.clone() else {
        return Ok(());
    };
    let at = |m: String| SpanError::new(desc.span.clone(), m);
    if cfg.patch_size.is_nan() {
        let b = scene.bounds();
        let diagonal = if b.is_empty() { 1.0 } else { b.extent().length() };
        cfg.patch_size = diagonal / 50.0;
    }
    // The scene's own `max_patches`, within the command line's limit.
    let (max, raise) = if limits.patches < cfg.max_patches {
        (limits.patches, format!("raise it with --limit {}=N", Limit::Patches))
    } else {
        (cfg.max_patches, "raise `max_patches` in [integrator]".to_string())
    };
    let patches = Patches::build(scene, cfg.patch_size, max, &raise).map_err(at)?;
    let n = patches.elements.len() as u64;
    if cfg.method == Method::Matrix && n > limits.matrix_patches {
        let found = format!(
            "method = \"matrix\" stores every form factor (N² of them), and this scene has {} patches",
            super::grouped(n)
        );
        return Err(at(format!(
            "{} (or use \"hierarchical\", or a larger patch_size)",
            Limit::MatrixPatches.exceeded(found, limits.matrix_patches)
        )));
    }
    let settings = format!(
        "{} {} {} {}",
        cfg.method.name(),
        cfg.tolerance,
        cfg.max_iterations,
        cfg.visibility_rays
    );
    cfg.hash = cache::scene_hash(scene, &patches, &settings);
    let patches = std::sync::Arc::new(patches);
    if let Some(path) = &cfg.cache {
        let span = desc.value.cache.as_ref().map_or(desc.span.clone(), |c| c.span());
        if let Some((h, stats)) =
            cache::load(path, cfg.hash, patches.elements.len()).map_err(|m| SpanError::new(span, m))?
        {
            cfg.cached = Some(std::sync::Arc::new(Solution::new(patches.clone(), h, stats)));
        }
    }
    cfg.patches = patches;
    scene.integrator = IntegratorConfig::Radiosity(cfg);
    Ok(())
}

/// The photon mappers' radii not given in the file: 5 % (photon) and 2 % (SPPM) of the
/// scene's bounding radius.
fn default_radii(mut integrator: IntegratorConfig, radius: f32) -> IntegratorConfig {
    match &mut integrator {
        IntegratorConfig::Photon(p) if p.max_radius.is_nan() => p.max_radius = 0.05 * radius,
        IntegratorConfig::Sppm(p) if p.initial_radius.is_nan() => p.initial_radius = 0.02 * radius,
        _ => {}
    }
    integrator
}

fn build_camera(
    c: &Located<CameraDesc>,
    width: u32,
    height: u32,
) -> Result<(Camera, (f32, crate::camera::FovAxis)), SpanError> {
    let d = &c.value;
    let to_world = match (&d.to_world, &d.origin, &d.target) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(SpanError::new(
                c.span.clone(),
                "give the camera either to_world or origin/target/up, not both",
            ))
        }
        (Some(t), None, None) => transform(t)?,
        (None, Some(o), Some(t)) => {
            let up = d.up.map_or(Vec3A::Y, |u| v3(u.0));
            Transform::look_at(v3(o.0), v3(t.0), up).ok_or_else(|| {
                SpanError::new(
                    c.span.clone(),
                    "the camera needs distinct origin and target and an up direction not parallel to the view",
                )
            })?
        }
        _ => {
            return Err(SpanError::new(
                c.span.clone(),
                "the camera needs `origin` and `target` (and optionally `up`), or `to_world`",
            ))
        }
    };
    let pinhole = Perspective {
        to_world,
        tan_half: tan_half_extents(d.fov.0, d.fov_axis, width, height),
    };
    let fov = (d.fov.0, d.fov_axis);
    let camera = match d.kind {
        CameraKind::Perspective => {
            if let Some(a) = d
                .aperture_radius
                .as_ref()
                .map(|a| a.span())
                .or(d.focus_distance.as_ref().map(|f| f.span()))
            {
                return Err(SpanError::new(
                    a,
                    "aperture_radius and focus_distance apply to type = \"thin_lens\" only",
                ));
            }
            Camera::Perspective(pinhole)
        }
        CameraKind::ThinLens => {
            let aperture = d
                .aperture_radius
                .as_ref()
                .ok_or_else(|| SpanError::new(c.span.clone(), "a thin_lens camera needs `aperture_radius`"))?;
            let focus = d
                .focus_distance
                .as_ref()
                .ok_or_else(|| SpanError::new(c.span.clone(), "a thin_lens camera needs `focus_distance`"))?;
            Camera::ThinLens(ThinLens {
                pinhole,
                aperture_radius: aperture.get_ref().0,
                focus_distance: focus.get_ref().0,
            })
        }
    };
    Ok((camera, fov))
}

fn build_geometry(s: &Located<ShapeDesc>, t: &Transform) -> Result<Vec<Shape>, SpanError> {
    let where_ = |span: Option<std::ops::Range<usize>>| span.unwrap_or_else(|| s.span.clone());
    let tw_span = s.value.common.to_world.as_ref().map(|t| t.span());
    Ok(match &s.value.geometry {
        GeometryDesc::Sphere(d) => {
            let scale = t.uniform_scale().ok_or_else(|| {
                SpanError::new(
                    where_(tw_span.clone()),
                    "a sphere's to_world may only rotate, scale uniformly and translate (a non-uniform scale or shear would make an ellipsoid)",
                )
            })?;
            vec![Shape::Sphere(Sphere {
                center: t.point(v3(d.center.0)),
                radius: d.radius.0 * scale,
            })]
        }
        GeometryDesc::Plane(d) => {
            let normal = t.normal(v3(d.normal.0)).normalize();
            vec![Shape::Plane(Plane {
                point: t.point(v3(d.point.0)),
                normal,
            })]
        }
        GeometryDesc::Rectangle(_) => {
            vec![Shape::Rectangle(Rectangle::new(t).ok_or_else(|| {
                SpanError::new(where_(tw_span), "this rectangle has zero area")
            })?)]
        }
        GeometryDesc::Cube(_) => {
            let mut faces = Vec::with_capacity(6);
            for axis in 0..3 {
                let (a, b, c) = (
                    Vec3A::AXES[axis],
                    Vec3A::AXES[(axis + 1) % 3],
                    Vec3A::AXES[(axis + 2) % 3],
                );
                for sign in [1.0f32, -1.0] {
                    let n = sign * a;
                    let face = Rectangle::from_edges(t.point(n), t.vector(b), t.vector(c), t.normal(n))
                        .ok_or_else(|| SpanError::new(where_(tw_span.clone()), "this cube is degenerate"))?;
                    faces.push(Shape::Rectangle(face));
                }
            }
            faces
        }
        GeometryDesc::Disk(d) => {
            let (r, ri) = (d.radius.0, d.inner_radius.get_ref().0);
            let phi_max = sweep_radians(d.phi_max.0);
            if ri >= r {
                let span = Some(d.inner_radius.span()).filter(|r| !r.is_empty());
                return Err(SpanError::new(
                    where_(span),
                    format!("a disk's inner_radius ({ri}) must be less than its radius ({r})"),
                ));
            }
            vec![Shape::Disk(Disk::new(t, r, ri, phi_max).ok_or_else(|| {
                SpanError::new(where_(tw_span), "this disk has zero area")
            })?)]
        }
        GeometryDesc::Cylinder(d) => {
            let (p0, p1) = (v3(d.p0.0), v3(d.p1.get_ref().0));
            if p0 == p1 {
                let span = Some(d.p1.span()).filter(|r| !r.is_empty());
                return Err(SpanError::new(
                    where_(span),
                    "a cylinder's p0 and p1 must differ (they are the ends of its axis)",
                ));
            }
            vec![Shape::Cylinder(
                Cylinder::new(t, p0, p1, d.radius.0, sweep_radians(d.phi_max.0)).ok_or_else(|| {
                    SpanError::new(
                        where_(tw_span),
                        "a cylinder's to_world may only rotate, translate, scale uniformly and scale along the cylinder's axis (a non-uniform scale across the axis or a shear would make an elliptic or oblique cylinder)",
                    )
                })?,
            )]
        }
        GeometryDesc::Mesh(_) => unreachable!("meshes are loaded by MeshCache"),
        GeometryDesc::Implicit(_) => unreachable!("implicit shapes are built by load_implicit"),
        GeometryDesc::Triangle(d) => {
            let p = d.vertices.get_ref().map(|v| t.point(v3(v.0)));
            let tri = Triangle { p };
            if tri.area().is_nan() || tri.area() <= 0.0 {
                return Err(SpanError::new(
                    d.vertices.span(),
                    "this triangle is degenerate (its vertices are collinear)",
                ));
            }
            vec![Shape::Triangle(tri)]
        }
    })
}

/// A `phi_max` in degrees, (0, 360], as radians in (0, 2π]: 360° is exactly 2π (the f32 product
/// 360·π/180 could round above it).
fn sweep_radians(degrees: f32) -> f32 {
    if degrees >= 360.0 {
        2.0 * crate::math::PI
    } else {
        degrees.to_radians()
    }
}
