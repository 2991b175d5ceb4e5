//! `type = "implicit"` shapes: description → field, bounds and march settings, each mistake
//! reported at the key that makes it.

use super::error::SpanError;
use super::implicit_desc::*;
use super::load::transform;
use crate::math::{Aabb, Mat3A, Transform, Vec3A};
use crate::shape::implicit::metaballs::{Ball, Metaballs};
use crate::shape::implicit::sdf::{SdfKind, SdfNode, SdfPrim, SdfTransform};
use crate::shape::implicit::volume::{Volume, VoxelType};
use crate::shape::implicit::{
    expr, program::Program, Field, GradientMethod, Implicit, ImplicitSettings, ImplicitSurface, MarchMethod, Refinement,
};
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

fn v3(p: [f32; 3]) -> Vec3A {
    Vec3A::from_array(p)
}

/// Builds the shape; `span` is the whole `[[shapes]]` table.
pub(super) fn build_implicit(
    d: &ImplicitDesc,
    span: &Range<usize>,
    to_world: &Transform,
    dir: &Path,
    budget: &std::cell::RefCell<super::limits::Budget>,
) -> Result<Implicit, SpanError> {
    let limits = budget.borrow().opts.limits;
    let kind = match &d.field {
        Some(k) => *k.get_ref(),
        None if d.function.is_some() => FieldKind::Expression,
        None if d.sdf.is_some() => FieldKind::Sdf,
        None if d.balls.is_some() => FieldKind::Metaballs,
        None if d.file.is_some() => FieldKind::Volume,
        None => {
            return Err(SpanError::new(
                span.clone(),
                "an implicit shape needs a field: `function = \"…\"`, `field = \"sdf\"` with `sdf`, `field = \"metaballs\"` with `balls`, or `field = \"volume\"` with `file`",
            ))
        }
    };
    check_keys(d, kind)?;
    let need = |what: &str| {
        SpanError::new(
            d.field.as_ref().map_or(span.clone(), |f| f.span()),
            format!("field = \"{}\" needs `{what}`", kind_name(kind)),
        )
    };
    let given_bounds = match &d.bounds {
        Some(b) => {
            let (lo, hi) = (v3(b.get_ref().min.0), v3(b.get_ref().max.0));
            if !lo.cmplt(hi).all() {
                return Err(SpanError::new(
                    b.span(),
                    format!("bounds: min {lo} must be below max {hi} on every axis"),
                ));
            }
            Some(Aabb::from_points(lo, hi))
        }
        None => None,
    };
    let (field, bounds) = match kind {
        FieldKind::Expression => {
            let f = d.function.as_ref().ok_or_else(|| need("function"))?;
            let params: HashMap<String, f64> = d.params.iter().map(|(k, v)| (k.clone(), v.0 as f64)).collect();
            let e = expr::parse_with_depth(f.get_ref(), &params, limits.expression_depth as usize)
                .map_err(|e| SpanError::new(f.span(), format!("in the function `{}`: {e}", f.get_ref())))?;
            let prog =
                Program::compile_with(&e, limits.expression_ops as usize).map_err(|e| SpanError::new(f.span(), e))?;
            (Field::Expression(prog), given_bounds.ok_or_else(|| need("bounds"))?)
        }
        FieldKind::Sdf => {
            let s = d.sdf.as_ref().ok_or_else(|| need("sdf"))?;
            (
                Field::Sdf(sdf_node(s, 0, limits.csg_depth)?),
                given_bounds.ok_or_else(|| need("bounds"))?,
            )
        }
        FieldKind::Metaballs => {
            let b = d.balls.as_ref().ok_or_else(|| need("balls"))?;
            if b.get_ref().is_empty() {
                return Err(SpanError::new(
                    b.span(),
                    "`balls` is empty: expected at least one { center, radius }",
                ));
            }
            let m = Metaballs {
                balls: b
                    .get_ref()
                    .iter()
                    .map(|b| Ball {
                        center: v3(b.center.0),
                        radius: b.radius.0,
                        strength: b.strength.0,
                    })
                    .collect(),
                threshold: d.threshold.as_ref().map_or(0.5, |t| t.get_ref().0),
            };
            let bounds = given_bounds.unwrap_or_else(|| m.bounds());
            (Field::Metaballs(m), bounds)
        }
        FieldKind::Volume => {
            let f = d.file.as_ref().ok_or_else(|| need("file"))?;
            let iso = d.iso.as_ref().ok_or_else(|| need("iso"))?.get_ref().0;
            let path = dir.join(f.get_ref());
            let err = |e: crate::shape::implicit::volume::VolumeError| {
                SpanError::new(f.span(), format!("cannot read the volume: {e}"))
            };
            let is_nrrd = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("nrrd") || e.eq_ignore_ascii_case("nhdr"));
            let volume = if is_nrrd {
                for (key, given) in [
                    ("dims", d.dims.is_some()),
                    ("dtype", d.dtype.is_some()),
                    ("endian", d.endian.is_some()),
                ] {
                    if given {
                        return Err(SpanError::new(
                            f.span(),
                            format!("a NRRD file describes its own samples: remove `{key}`"),
                        ));
                    }
                }
                let check = |n: u64| budget.borrow().check_volume(n);
                Volume::read_nrrd_checked(&path, given_bounds.map(|b| (b.min, b.max)), &check).map_err(err)?
            } else {
                let dims = d.dims.as_ref().ok_or_else(|| need("dims (a raw file has no header)"))?;
                if dims.get_ref().iter().any(|&n| n < 2) {
                    return Err(SpanError::new(dims.span(), "every entry of `dims` must be at least 2"));
                }
                let dtype = match d.dtype.ok_or_else(|| need("dtype (a raw file has no header)"))? {
                    DtypeKind::U8 => VoxelType::U8,
                    DtypeKind::U16 => VoxelType::U16,
                    DtypeKind::F32 => VoxelType::F32,
                };
                let b = given_bounds.ok_or_else(|| need("bounds (a raw file has no header)"))?;
                let dims = dims.get_ref().map(|n| n as usize);
                let big = d.endian == Some(Endian::Big);
                let check = |n: u64| budget.borrow().check_volume(n);
                Volume::read_raw_checked(&path, dims, dtype, big, (b.min, b.max), &check).map_err(err)?
            };
            budget.borrow_mut().add_volume(volume.data().len() as u64);
            let bounds = Aabb::from_points(volume.min(), volume.max());
            (Field::Volume { volume, iso }, bounds)
        }
    };
    // A clip box caps the cut: the field becomes max(F, d_box), inside bounds enlarged a little
    // so that the caps lie strictly inside them.
    let (field, bounds) = match &d.clip {
        None => (field, bounds),
        Some(c) => {
            let (lo, hi) = (v3(c.get_ref().min.0), v3(c.get_ref().max.0));
            if !lo.cmplt(hi).all() {
                return Err(SpanError::new(
                    c.span(),
                    format!("clip: min {lo} must be below max {hi} on every axis"),
                ));
            }
            let (lo_c, hi_c) = (lo.max(bounds.min), hi.min(bounds.max));
            if !lo_c.cmplt(hi_c).all() {
                return Err(SpanError::new(
                    c.span(),
                    "this clip box does not overlap the surface's bounds",
                ));
            }
            let pad = Vec3A::splat(0.01 * bounds.extent().max_element());
            let clip = Aabb::from_points(lo, hi);
            let grown = Aabb::from_points((lo_c - pad).max(bounds.min - pad), (hi_c + pad).min(bounds.max + pad));
            (Field::Clipped(Box::new(field), clip), grown)
        }
    };
    let march = match d.march.as_ref().map(|m| *m.get_ref()) {
        Some(MarchKind::FixedStep) => MarchMethod::FixedStep {
            step: d
                .step
                .as_ref()
                .ok_or_else(|| {
                    SpanError::new(
                        d.march.as_ref().expect("given").span(),
                        "march = \"fixed_step\" needs `step`",
                    )
                })?
                .get_ref()
                .0,
        },
        _ => {
            if let Some(s) = &d.step {
                return Err(SpanError::new(
                    s.span(),
                    "`step` is only used with march = \"fixed_step\"",
                ));
            }
            MarchMethod::Lipschitz
        }
    };
    // f32 cannot place points closer than a few ulps of the largest coordinate.
    let coord = bounds.min.abs().max(bounds.max.abs()).max_element();
    let floor = 8.0 * f32::EPSILON * coord.max(1e-3);
    let tolerance = d
        .tolerance
        .as_ref()
        .map_or(1e-5 * bounds.extent().length(), |t| t.get_ref().0)
        .max(floor);
    let settings = ImplicitSettings {
        march,
        lipschitz: d.lipschitz.as_ref().map(|l| l.get_ref().0),
        refine: match d.refine {
            Some(RefineKind::None) => Refinement::None,
            Some(RefineKind::Bisection) => Refinement::Bisection,
            Some(RefineKind::Newton) | None => Refinement::Newton,
        },
        gradient: match d.gradient {
            Some(GradientKind::FiniteDifference) => GradientMethod::FiniteDifference,
            Some(GradientKind::Analytic) | None => GradientMethod::Analytic,
        },
        tolerance,
        second_order: d.second_order.unwrap_or(true),
    };
    let surface = Arc::new(ImplicitSurface::new(field, bounds, settings));
    let t = (*to_world != Transform::IDENTITY).then_some(*to_world);
    Ok(Implicit::new(surface, t))
}

fn kind_name(k: FieldKind) -> &'static str {
    match k {
        FieldKind::Expression => "expression",
        FieldKind::Sdf => "sdf",
        FieldKind::Metaballs => "metaballs",
        FieldKind::Volume => "volume",
    }
}

/// Keys that belong to another field kind are errors, not silently ignored.
fn check_keys(d: &ImplicitDesc, kind: FieldKind) -> Result<(), SpanError> {
    let mut stray: Vec<(&str, Option<Range<usize>>, FieldKind)> = vec![
        ("function", d.function.as_ref().map(|v| v.span()), FieldKind::Expression),
        ("balls", d.balls.as_ref().map(|v| v.span()), FieldKind::Metaballs),
        (
            "threshold",
            d.threshold.as_ref().map(|v| v.span()),
            FieldKind::Metaballs,
        ),
        ("file", d.file.as_ref().map(|v| v.span()), FieldKind::Volume),
        ("dims", d.dims.as_ref().map(|v| v.span()), FieldKind::Volume),
        ("iso", d.iso.as_ref().map(|v| v.span()), FieldKind::Volume),
        ("sdf", d.sdf.as_ref().map(|v| v.span.clone()), FieldKind::Sdf),
    ];
    stray.retain(|(_, s, k)| s.is_some() && *k != kind);
    if let Some((key, Some(s), owner)) = stray.into_iter().next() {
        return Err(SpanError::new(
            s,
            format!(
                "`{key}` belongs to field = \"{}\", but this shape's field is \"{}\"",
                kind_name(owner),
                kind_name(kind)
            ),
        ));
    }
    if kind != FieldKind::Expression && !d.params.is_empty() {
        return Err(SpanError::new(
            d.field.as_ref().map_or(0..0, |f| f.span()),
            "`params` are only used by field = \"expression\"",
        ));
    }
    Ok(())
}

/// An sdf description node → a render-ready node.
/// The field of an sdf tree whose root is `depth` levels down, refused past `max_depth`.
fn sdf_node(s: &SdfDesc, depth: usize, max_depth: u64) -> Result<SdfNode, SpanError> {
    if depth as u64 > max_depth {
        let found = format!("the sdf tree is nested {depth} levels deep");
        return Err(SpanError::new(
            s.span.clone(),
            super::Limit::CsgDepth.exceeded(found, max_depth),
        ));
    }
    let k = &s.node.keys;
    let name = format!("{:?}", s.node.kind).to_lowercase();
    let req = |v: &Option<toml::Spanned<super::values::Positive>>, key: &str| {
        v.as_ref()
            .map(|v| v.get_ref().0)
            .ok_or_else(|| SpanError::new(s.span.clone(), format!("this {name} node needs `{key}`")))
    };
    let allowed: &[&str] = match s.node.kind {
        SdfKindDesc::Sphere => &["radius"],
        SdfKindDesc::Box => &["size"],
        SdfKindDesc::RoundedBox => &["size", "radius"],
        SdfKindDesc::Torus => &["major_radius", "minor_radius"],
        SdfKindDesc::Cylinder | SdfKindDesc::Capsule => &["radius", "height"],
        SdfKindDesc::SmoothUnion => &["radius"],
        SdfKindDesc::Union | SdfKindDesc::Intersection | SdfKindDesc::Difference => &[],
    };
    let present = [
        ("radius", k.radius.as_ref().map(|v| v.span())),
        ("size", k.size.as_ref().map(|v| v.span())),
        ("major_radius", k.major_radius.as_ref().map(|v| v.span())),
        ("minor_radius", k.minor_radius.as_ref().map(|v| v.span())),
        ("height", k.height.as_ref().map(|v| v.span())),
    ];
    for (key, sp) in present {
        if let Some(sp) = sp {
            if !allowed.contains(&key) {
                return Err(SpanError::new(
                    sp,
                    format!("a {name} node has no `{key}` (it takes: {})", allowed.join(", ")),
                ));
            }
        }
    }
    let size = || {
        k.size
            .as_ref()
            .map(|v| Vec3A::from_array(v.get_ref().map(|c| c.0)))
            .ok_or_else(|| SpanError::new(s.span.clone(), format!("this {name} node needs `size` = [x, y, z]")))
    };
    let children = || {
        s.node
            .children
            .iter()
            .map(|c| sdf_node(c, depth + 1, max_depth))
            .collect::<Result<Vec<_>, _>>()
    };
    let kind = match s.node.kind {
        SdfKindDesc::Sphere => SdfKind::Prim(SdfPrim::Sphere {
            r: req(&k.radius, "radius")?,
        }),
        SdfKindDesc::Box => SdfKind::Prim(SdfPrim::Box {
            half: size()? * 0.5,
            r: 0.0,
        }),
        SdfKindDesc::RoundedBox => {
            let half = size()? * 0.5;
            let r = req(&k.radius, "radius")?;
            if r > half.min_element() {
                return Err(SpanError::new(
                    k.radius.as_ref().expect("given").span(),
                    format!(
                        "the rounding radius {r} exceeds half the smallest edge ({})",
                        half.min_element()
                    ),
                ));
            }
            SdfKind::Prim(SdfPrim::Box { half, r })
        }
        SdfKindDesc::Torus => SdfKind::Prim(SdfPrim::Torus {
            major: req(&k.major_radius, "major_radius")?,
            minor: req(&k.minor_radius, "minor_radius")?,
        }),
        SdfKindDesc::Cylinder => SdfKind::Prim(SdfPrim::Cylinder {
            r: req(&k.radius, "radius")?,
            half_h: 0.5 * req(&k.height, "height")?,
        }),
        SdfKindDesc::Capsule => SdfKind::Prim(SdfPrim::Capsule {
            r: req(&k.radius, "radius")?,
            half_h: 0.5 * req(&k.height, "height")?,
        }),
        SdfKindDesc::Union => SdfKind::Union(children()?),
        SdfKindDesc::Intersection => SdfKind::Intersection(children()?),
        SdfKindDesc::Difference => SdfKind::Difference(children()?),
        SdfKindDesc::SmoothUnion => SdfKind::SmoothUnion(req(&k.radius, "radius")?, children()?),
    };
    let xf = match &s.to_world {
        None => None,
        Some(t) => {
            let tr = transform(t)?;
            let scale = tr.uniform_scale().filter(|_| tr.linear().determinant() > 0.0).ok_or_else(|| {
                SpanError::new(
                    t.span(),
                    "an sdf node's to_world may only rotate, scale uniformly and translate (other maps do not keep distances)",
                )
            })?;
            Some(SdfTransform {
                to_local: tr.inv,
                rot: Mat3A::from_cols(
                    tr.linear().x_axis / scale,
                    tr.linear().y_axis / scale,
                    tr.linear().z_axis / scale,
                ),
                scale,
            })
        }
    };
    Ok(SdfNode { xf, kind })
}
