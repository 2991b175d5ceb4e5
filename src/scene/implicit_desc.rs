//! The `type = "implicit"` shape of the scene format: its keys, the nested `sdf` tree, and the
//! parsing of that tree (each node a table with a `type`, dispatched here so that errors keep
//! their positions).

use super::description::TransformDesc;
use super::error::SpanError;
use super::parse::{de, tagged, Val};
use super::values::{Finite, Point3, Positive};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::ops::Range;
use toml::de::DeValue;
use toml::Spanned;

/// `field = …`: where F comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FieldKind {
    /// `function = "…"` (the default).
    Expression,
    /// `sdf = { … }`.
    Sdf,
    /// `balls = [ … ]`, `threshold`.
    Metaballs,
    /// `file`, `iso` (and `dims`, `dtype` for raw files).
    Volume,
}

/// `march = …`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MarchKind {
    /// Equal steps (`step`).
    FixedStep,
    /// |F|/L steps.
    Lipschitz,
}

/// `refine = …`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RefineKind {
    /// No refinement.
    None,
    /// Bisection.
    Bisection,
    /// Safeguarded Newton.
    Newton,
}

/// `gradient = …`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GradientKind {
    /// Differentiated from the formula.
    Analytic,
    /// Central differences.
    FiniteDifference,
}

/// `dtype = …` of a raw volume.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DtypeKind {
    /// Unsigned bytes.
    U8,
    /// Unsigned 16-bit integers.
    U16,
    /// 32-bit floats.
    F32,
}

/// `endian = …` of a raw volume.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Endian {
    /// Least significant byte first (the default).
    Little,
    /// Most significant byte first.
    Big,
}

/// `bounds = { min = […], max = […] }`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsDesc {
    /// Lower corner.
    pub min: Point3,
    /// Upper corner.
    pub max: Point3,
}

/// One blob of `balls = [ … ]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallDesc {
    /// Centre.
    pub center: Point3,
    /// Radius of influence.
    pub radius: Positive,
    /// Strength (default 1; negative carves).
    #[serde(default = "one")]
    pub strength: Finite,
}

fn one() -> Finite {
    Finite(1.0)
}

/// The keys of an implicit shape (see the README for their meaning and defaults).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImplicitDesc {
    /// Field source (default `expression`).
    pub field: Option<Spanned<FieldKind>>,
    /// F(x, y, z) for `field = "expression"`.
    pub function: Option<Spanned<String>>,
    /// Named constants the function may use.
    #[serde(default)]
    pub params: BTreeMap<String, Finite>,
    /// The box the surface is clipped to (required except for metaballs and NRRD volumes).
    pub bounds: Option<Spanned<BoundsDesc>>,
    /// A box that cuts the surface open (intersected with the bounds): shows the inside of a
    /// volume or a solid.
    pub clip: Option<Spanned<BoundsDesc>>,
    /// March method (default `lipschitz`).
    pub march: Option<Spanned<MarchKind>>,
    /// Step length of `fixed_step`.
    pub step: Option<Spanned<Positive>>,
    /// A global bound L ≥ max‖∇F‖ (default: computed by lancer per cell).
    pub lipschitz: Option<Spanned<Positive>>,
    /// Root refinement (default `newton`).
    pub refine: Option<RefineKind>,
    /// Gradient source (default `analytic`).
    pub gradient: Option<GradientKind>,
    /// Second-order steps from a range of the curvature of F where lancer has one (default true).
    pub second_order: Option<bool>,
    /// Accuracy of hit points in world units (default 1e-5 × the box diagonal).
    pub tolerance: Option<Spanned<Positive>>,
    /// The CSG tree of `field = "sdf"` (parsed by [`parse_sdf`]).
    #[serde(skip)]
    pub sdf: Option<SdfDesc>,
    /// Blobs of `field = "metaballs"`.
    pub balls: Option<Spanned<Vec<BallDesc>>>,
    /// Density of the metaball surface (default 0.5).
    pub threshold: Option<Spanned<Positive>>,
    /// Volume file (`.raw` or `.nrrd`), relative to the scene.
    pub file: Option<Spanned<String>>,
    /// Samples per axis of a raw volume.
    pub dims: Option<Spanned<[u32; 3]>>,
    /// Sample type of a raw volume.
    pub dtype: Option<DtypeKind>,
    /// Byte order of a raw volume (default little).
    pub endian: Option<Endian>,
    /// Iso value of a volume (the surface is where the interpolated samples equal it).
    pub iso: Option<Spanned<Finite>>,
}

/// A node of an `sdf` tree, with its position in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct SdfDesc {
    /// Byte range of the node's table.
    pub span: Range<usize>,
    /// The node's own placement.
    pub to_world: Option<Spanned<TransformDesc>>,
    /// What it is.
    pub node: SdfNodeDesc,
}

/// `type` of an sdf node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SdfKindDesc {
    /// `radius`.
    Sphere,
    /// `size` (full edge lengths).
    Box,
    /// `size`, `radius`.
    RoundedBox,
    /// `major_radius`, `minor_radius` (around y).
    Torus,
    /// `radius`, `height` (along y).
    Cylinder,
    /// `radius`, `height` of the axis segment (along y).
    Capsule,
    /// `children`.
    Union,
    /// `children`.
    Intersection,
    /// `children`: the first minus the others.
    Difference,
    /// `radius` (blend), `children`.
    SmoothUnion,
}

/// The keys of an sdf node besides `type`, `to_world` and `children`.
#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SdfKeys {
    /// Radius (sphere, rounded box corners, cylinder, capsule, smooth union blend).
    pub radius: Option<Spanned<Positive>>,
    /// Full edge lengths of a box.
    pub size: Option<Spanned<[Positive; 3]>>,
    /// Ring radius of a torus.
    pub major_radius: Option<Spanned<Positive>>,
    /// Tube radius of a torus.
    pub minor_radius: Option<Spanned<Positive>>,
    /// Height of a cylinder or capsule axis.
    pub height: Option<Spanned<Positive>>,
}

/// A parsed sdf node.
#[derive(Clone, Debug, PartialEq)]
pub struct SdfNodeDesc {
    /// Its type.
    pub kind: SdfKindDesc,
    /// Its numeric keys.
    pub keys: SdfKeys,
    /// Children of a CSG node.
    pub children: Vec<SdfDesc>,
}

/// Deepest sdf tree a file can write, a hard limit (the tree is parsed, built and evaluated
/// recursively); loading checks the user-raisable [`Limit::CsgDepth`](super::Limit::CsgDepth).
pub const MAX_SDF_DEPTH: usize = 1024;

/// Parses an `sdf = { type = …, … }` tree.
pub fn parse_sdf(v: Val<'_>, depth: usize) -> Result<SdfDesc, SpanError> {
    let span = v.span();
    if depth > MAX_SDF_DEPTH {
        return Err(SpanError::new(
            span,
            super::limits::format_limit(
                "the sdf tree is nested deeper",
                MAX_SDF_DEPTH as u64,
                "the tree is built and evaluated recursively",
            ),
        ));
    }
    let (kind, mut rest) = tagged::<SdfKindDesc>(v, "an sdf node")?;
    let composite = matches!(
        kind,
        SdfKindDesc::Union | SdfKindDesc::Intersection | SdfKindDesc::Difference | SdfKindDesc::SmoothUnion
    );
    let (mut children_val, mut to_world_val) = (None, None);
    if let DeValue::Table(t) = rest.get_mut() {
        children_val = t.remove("children");
        to_world_val = t.remove("to_world");
    }
    let mut children = Vec::new();
    match (composite, children_val) {
        (true, Some(c)) => {
            let cspan = c.span();
            match c.into_inner() {
                DeValue::Array(items) if !items.is_empty() => {
                    for item in items {
                        children.push(parse_sdf(item, depth + 1)?);
                    }
                }
                DeValue::Array(_) => {
                    return Err(SpanError::new(
                        cspan,
                        "`children` is empty: expected at least one sdf node",
                    ))
                }
                other => {
                    return Err(SpanError::new(
                        cspan,
                        format!(
                            "expected `children` to be an array of sdf node tables, found {}",
                            other.type_str()
                        ),
                    ))
                }
            }
        }
        (true, None) => return Err(SpanError::new(span, "this CSG node has no `children`")),
        (false, Some(c)) => {
            return Err(SpanError::new(
                c.span(),
                "only union, intersection, difference and smooth_union nodes have `children`",
            ))
        }
        (false, None) => {}
    }
    let to_world = match to_world_val {
        Some(t) => {
            let tspan = t.span();
            Some(Spanned::new(tspan, de::<TransformDesc>(t)?))
        }
        None => None,
    };
    let keys: SdfKeys = de(rest)?;
    Ok(SdfDesc {
        span,
        to_world,
        node: SdfNodeDesc { kind, keys, children },
    })
}
