//! `lancer info`: a readable summary of what a scene holds.

use super::Scene;
use crate::camera::Camera;
use crate::integrator::IntegratorConfig;
use crate::light::Light;
use crate::shape::Shape;
use std::collections::BTreeMap;
use std::fmt::Write;

/// A multi-line description of the scene: camera, film, integrator, materials, shapes,
/// lights and bounds.
pub fn describe(scene: &Scene) -> String {
    let mut s = String::new();
    let cam = match &scene.camera {
        Camera::Perspective(c) => format!("perspective at {:?}", c.to_world.point(Default::default()).to_array()),
        Camera::ThinLens(c) => format!(
            "thin lens at {:?}, aperture radius {}, focus distance {}",
            c.pinhole.to_world.point(Default::default()).to_array(),
            c.aperture_radius,
            c.focus_distance
        ),
    };
    let axis = format!("{:?}", scene.fov.1).to_lowercase();
    let _ = writeln!(s, "camera: {cam}, fov {}° along the {axis} image axis", scene.fov.0);
    let f = &scene.film;
    let _ = writeln!(
        s,
        "film: {} × {}, {} spp{}, {} filter{}",
        f.width,
        f.height,
        f.spp,
        match f.adaptive() {
            Some(a) => format!(
                " at most (adaptive: threshold {}, at least {} spp)",
                a.threshold, a.min_spp
            ),
            None => String::new(),
        },
        f.filter.name(),
        if f.spectral {
            ", spectral (four sampled wavelengths per sample)"
        } else {
            ""
        }
    );
    let params = match &scene.integrator {
        IntegratorConfig::Whitted(w) => format!("max_depth {}, light_samples {}", w.max_depth, w.light_samples),
        IntegratorConfig::Path(p) => format!(
            "max_depth {}, rr_depth {}",
            p.max_depth.map_or("unlimited".to_string(), |d| d.to_string()),
            p.rr_depth
        ),
        IntegratorConfig::Direct(d) => {
            format!("emitter_samples {}, bsdf_samples {}", d.emitter_samples, d.bsdf_samples)
        }
        IntegratorConfig::Ao(a) => format!("samples {}, max_distance {}", a.samples, a.max_distance),
        IntegratorConfig::Aov(_) => "a debugging view".to_string(),
        IntegratorConfig::Photon(p) => format!(
            "photons {}, caustic_photons {}, k {}, gather_k {}, max_radius {}, filter {:?}, final_gather {}, max_depth {}",
            p.photons, p.caustic_photons, p.k, p.gather_k, p.max_radius, p.filter, p.final_gather, p.max_depth
        ),
        IntegratorConfig::Sppm(p) => format!(
            "photons per pass {}, alpha {}, initial_radius {}, max_depth {}",
            p.photons, p.alpha, p.initial_radius, p.max_depth
        ),
        IntegratorConfig::Bdpt(b) => match b.strategy {
            Some((s, t)) => format!(
                "max_depth {}, only strategy s = {s}, t = {t} (unweighted); box pixel filter",
                b.max_depth
            ),
            None => format!(
                "max_depth {}, every strategy, balance-heuristic MIS; box pixel filter",
                b.max_depth
            ),
        },
        IntegratorConfig::Radiosity(r) => radiosity_params(r),
        IntegratorConfig::Mlt(m) => format!(
            "max_depth {}, bootstrap_samples {}, chains {}, large_step_probability {}, sigma {}; spp = mutations per pixel; box pixel filter",
            m.max_depth, m.bootstrap_samples, m.chains, m.large_step_probability, m.sigma
        ),
    };
    let _ = writeln!(s, "integrator: {} ({params})", scene.integrator.name());
    let _ = writeln!(s, "materials: {}", scene.materials.len());
    for (name, m) in scene.material_names.iter().zip(&scene.materials) {
        let _ = writeln!(s, "  {name}: {}", m.kind());
    }
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    for shape in &scene.shapes {
        *kinds.entry(shape.kind()).or_default() += 1;
    }
    let mut list: Vec<String> = kinds.iter().map(|(k, n)| format!("{n} {k}")).collect();
    let masked = scene.shapes.iter().filter(|s| matches!(s, Shape::Masked(_))).count();
    if masked > 0 {
        list.push(format!("{masked} with an opacity mask"));
    }
    let _ = writeln!(
        s,
        "shapes: {} in the file, {} primitives ({})",
        scene.source_shapes,
        scene.shapes.len(),
        list.join(", ")
    );
    for m in &scene.meshes {
        let _ = writeln!(
            s,
            "  mesh {}: {} vertices, {} triangles ({} degenerate dropped), used by {} shape(s), {:.1} MiB with its BVH (built in {:.3} s)",
            m.file.display(),
            m.vertices,
            m.triangles,
            m.degenerate_dropped,
            m.instances,
            m.bytes as f64 / (1024.0 * 1024.0),
            m.build_seconds
        );
    }
    for (i, shape) in scene.shapes.iter().enumerate() {
        if let crate::shape::Shape::Implicit(imp) = shape {
            let source = scene.prims[i].source + 1;
            let _ = writeln!(s, "  implicit, [[shapes]] entry {source}: {}", imp.surface.summary());
        }
    }
    let _ = writeln!(s, "lights: {}", scene.lights.len());
    for light in &scene.lights {
        let power = light.power(&scene.shapes, scene.radius()).to_array();
        match light {
            Light::Point(p) => {
                let _ = writeln!(
                    s,
                    "  point at {:?}, intensity {:?} W/sr, power {:?} W",
                    p.position.to_array(),
                    p.intensity.to_array(),
                    power
                );
            }
            Light::Area(a) => {
                let kind = scene.shapes[a.prim as usize].kind();
                let _ = writeln!(
                    s,
                    "  area ({kind} #{}), emission {:?} W/(m²·sr){}, power {:?} W",
                    a.prim,
                    a.emission.to_array(),
                    if a.two_sided { ", two-sided" } else { "" },
                    power
                );
            }
            Light::Spot(l) => {
                let _ = writeln!(
                    s,
                    "  spot at {:?} towards {:?}, intensity {:?} W/sr, cutoff {:.1}°, power {:?} W",
                    l.position.to_array(),
                    l.frame.n.to_array(),
                    l.intensity.to_array(),
                    l.cos_cutoff.acos().to_degrees(),
                    power
                );
            }
            Light::Directional(l) => {
                let _ = writeln!(
                    s,
                    "  directional along {:?}, irradiance {:?} W/m²",
                    l.direction.to_array(),
                    l.irradiance.to_array()
                );
            }
            Light::EnvMap(l) => {
                let _ = writeln!(
                    s,
                    "  environment map {} × {} ({}), scale {}, mean radiance {:?}",
                    l.image.width,
                    l.image.height,
                    match l.mapping {
                        crate::light::EnvMapping::LatLong => "lat-long",
                        crate::light::EnvMapping::EqualArea => "equal-area",
                    },
                    l.scale,
                    l.average().to_array()
                );
            }
            Light::Environment(l) => {
                let _ = writeln!(
                    s,
                    "  constant environment, radiance {:?} W/(m²·sr)",
                    l.radiance.to_array()
                );
            }
        }
    }
    let b = scene.bounds();
    if b.is_empty() {
        let _ = writeln!(s, "bounds: empty (only unbounded shapes)");
    } else {
        let _ = writeln!(s, "bounds: {:?} to {:?}", b.min.to_array(), b.max.to_array());
    }
    s
}

/// The radiosity parameters, the patches and, for a cached solution, how its solve went.
fn radiosity_params(r: &crate::integrator::radiosity::Radiosity) -> String {
    let mut s = format!(
        "method {}, patch_size {}, tolerance {}, max_iterations {}, visibility_rays {}, interpolate {}, final_gather {}; {} patches ({:.1} MB)",
        r.method.name(),
        r.patch_size,
        r.tolerance,
        r.max_iterations,
        r.visibility_rays,
        r.interpolate,
        r.final_gather,
        r.patches.elements.len(),
        (r.patches.elements.len() * std::mem::size_of::<crate::integrator::radiosity::patches::Element>()
            + r.patches.positions.len() * 32) as f64
            / 1e6
    );
    for note in &r.patches.notes {
        s.push_str("; ");
        s.push_str(note);
    }
    match (&r.cache, &r.cached) {
        (Some(path), Some(sol)) => {
            let st = &sol.stats;
            s.push_str(&format!(
                "; solution cached in {}: {} links, {} iterations, residual {:.2e}, {:.1} MB, solved in {:.2} s",
                path.display(),
                st.links,
                st.iterations,
                st.residual,
                st.memory_bytes as f64 / 1e6,
                st.seconds
            ));
        }
        (Some(path), None) => s.push_str(&format!("; the solution will be saved to {}", path.display())),
        _ => {}
    }
    s
}
