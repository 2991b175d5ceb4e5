//! Text → [`SceneDesc`]: parses the TOML with spans, then dispatches every tagged table on
//! its `type` key itself (instead of serde's internally tagged enums, which buffer their
//! content and lose positions), so each error points at the offending key or value.

use super::description::*;
use super::error::SpanError;
use serde::Deserialize;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

/// A TOML value with its byte range.
pub(super) type Val<'i> = Spanned<DeValue<'i>>;

/// Parses a whole scene file.
pub fn parse_scene(src: &str) -> Result<SceneDesc, SpanError> {
    let doc = DeTable::parse(src).map_err(|e| SpanError::from_toml(e, 0..src.len().min(1)))?;
    let whole = doc.span();
    let mut camera = None;
    let mut film = None;
    let mut integrator = IntegratorDesc::Whitted(WhittedDesc::default());
    let mut sampler = crate::sampling::SamplerKind::default();
    let mut materials = Vec::new();
    let mut shapes = Vec::new();
    let mut lights = Vec::new();
    let mut entries: Vec<_> = doc.into_inner().into_iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    for (key, value) in entries {
        match key.get_ref().as_ref() {
            "camera" => camera = Some(parse_camera(value)?),
            "film" => {
                let span = value.span();
                film = Some(Located { span: span.clone(), value: de::<FilmDesc>(value)? });
            }
            "integrator" => integrator = parse_integrator(value)?,
            "sampler" => {
                let (kind, rest) = tagged::<crate::sampling::SamplerKind>(value, "the sampler")?;
                de::<EmptyDesc>(rest)?;
                sampler = kind;
            }
            "materials" => materials = parse_materials(value)?,
            "shapes" => shapes = array_of(value, "shapes", parse_shape)?,
            "lights" => lights = array_of(value, "lights", parse_light)?,
            other => {
                return Err(SpanError::new(
                    key.span(),
                    format!("unknown section `{other}`, expected one of `camera`, `film`, `integrator`, `sampler`, `materials`, `shapes`, `lights`"),
                ))
            }
        }
    }
    let camera = camera.ok_or_else(|| SpanError::new(whole.start..whole.start, "the scene has no [camera] table"))?;
    let film = film.unwrap_or(Located {
        span: whole.start..whole.start,
        value: FilmDesc::default(),
    });
    Ok(SceneDesc {
        camera,
        film,
        integrator,
        sampler,
        materials,
        shapes,
        lights,
    })
}

/// Deserialises a value with its own position information.
pub(super) fn de<'i, T: Deserialize<'i>>(v: Val<'i>) -> Result<T, SpanError> {
    let span = v.span();
    T::deserialize(ValueDeserializer::from(v)).map_err(|e| SpanError::from_toml(e, span))
}

/// Splits a tagged table into its `type` and the remaining keys.
pub(super) fn tagged<'i, K: Deserialize<'i>>(mut v: Val<'i>, what: &str) -> Result<(K, Val<'i>), SpanError> {
    let span = v.span();
    let found = v.get_ref().type_str();
    let DeValue::Table(t) = v.get_mut() else {
        return Err(SpanError::new(
            span,
            format!("expected a table for {what}, found {found}"),
        ));
    };
    let Some(ty) = t.remove("type") else {
        return Err(SpanError::new(span, format!("{what} has no `type` key")));
    };
    Ok((de::<K>(ty)?, v))
}

fn array_of<'i, T>(
    v: Val<'i>,
    what: &str,
    each: impl Fn(Val<'i>) -> Result<T, SpanError>,
) -> Result<Vec<Located<T>>, SpanError> {
    let span = v.span();
    match v.into_inner() {
        DeValue::Array(items) => items
            .into_iter()
            .map(|item| {
                let span = item.span();
                each(item).map(|value| Located { span, value })
            })
            .collect(),
        other => Err(SpanError::new(
            span,
            format!(
                "expected `{what}` to be an array of tables ([[{what}]]), found {}",
                other.type_str()
            ),
        )),
    }
}

fn parse_camera(v: Val<'_>) -> Result<Located<CameraDesc>, SpanError> {
    let span = v.span();
    let (kind, rest) = tagged::<CameraKind>(v, "the camera")?;
    let mut cam: CameraDesc = de(rest)?;
    cam.kind = kind;
    Ok(Located { span, value: cam })
}

fn parse_integrator(v: Val<'_>) -> Result<IntegratorDesc, SpanError> {
    let span = v.span();
    let (kind, rest) = tagged::<IntegratorKind>(v, "the integrator")?;
    Ok(match kind {
        IntegratorKind::Whitted => IntegratorDesc::Whitted(de(rest)?),
        IntegratorKind::Path => IntegratorDesc::Path(de(rest)?),
        IntegratorKind::Direct => IntegratorDesc::Direct(de(rest)?),
        IntegratorKind::Ao => IntegratorDesc::Ao(de(rest)?),
        IntegratorKind::Normals => IntegratorDesc::Normals(de(rest)?),
        IntegratorKind::Albedo => IntegratorDesc::Albedo(de(rest)?),
        IntegratorKind::Photon => IntegratorDesc::Photon(de(rest)?),
        IntegratorKind::Sppm => IntegratorDesc::Sppm(de(rest)?),
        IntegratorKind::Bdpt => IntegratorDesc::Bdpt(de(rest)?),
        IntegratorKind::Mlt => IntegratorDesc::Mlt(de(rest)?),
        IntegratorKind::Radiosity => IntegratorDesc::Radiosity(Located { span, value: de(rest)? }),
    })
}

fn parse_materials(v: Val<'_>) -> Result<Vec<NamedMaterial>, SpanError> {
    let span = v.span();
    let DeValue::Table(t) = v.into_inner() else {
        return Err(SpanError::new(span, "expected [materials.NAME] tables"));
    };
    let mut out = Vec::new();
    let mut entries: Vec<_> = t.into_iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    for (name, value) in entries {
        let name = Spanned::new(name.span(), name.get_ref().to_string());
        let span = value.span();
        let what = format!("material `{}`", name.get_ref());
        let (kind, rest) = tagged::<MaterialKind>(value, &what)?;
        let m = match kind {
            MaterialKind::Diffuse => MaterialDesc::Diffuse(de(rest)?),
            MaterialKind::Mirror => MaterialDesc::Mirror(de(rest)?),
            MaterialKind::Dielectric => MaterialDesc::Dielectric(de(rest)?),
            MaterialKind::Phong => MaterialDesc::Phong(de(rest)?),
            MaterialKind::Conductor => MaterialDesc::Conductor(de(rest)?),
            MaterialKind::RoughDielectric => MaterialDesc::RoughDielectric(de(rest)?),
            MaterialKind::Plastic => MaterialDesc::Plastic(de(rest)?),
            MaterialKind::Blend => MaterialDesc::Blend(de(rest)?),
            MaterialKind::ThinDielectric => MaterialDesc::ThinDielectric(de(rest)?),
            MaterialKind::CoatedDiffuse => MaterialDesc::CoatedDiffuse(de(rest)?),
            MaterialKind::CoatedConductor => MaterialDesc::CoatedConductor(de(rest)?),
        };
        out.push((name, Located { span, value: m }));
    }
    Ok(out)
}

const COMMON_SHAPE_KEYS: [&str; 5] = ["material", "emission", "two_sided", "to_world", "opacity"];

fn parse_shape(v: Val<'_>) -> Result<ShapeDesc, SpanError> {
    let (kind, mut rest) = tagged::<ShapeKind>(v, "a shape")?;
    let span = rest.span();
    let mut common_table = DeTable::new();
    if let DeValue::Table(t) = rest.get_mut() {
        for key in COMMON_SHAPE_KEYS {
            if let Some((k, val)) = t.remove_entry(key) {
                common_table.insert(k, val);
            }
        }
    }
    let common: ShapeCommon = de(Spanned::new(span, DeValue::Table(common_table)))?;
    let geometry = match kind {
        ShapeKind::Sphere => GeometryDesc::Sphere(de(rest)?),
        ShapeKind::Plane => GeometryDesc::Plane(de(rest)?),
        ShapeKind::Rectangle => GeometryDesc::Rectangle(de(rest)?),
        ShapeKind::Cube => GeometryDesc::Cube(de(rest)?),
        ShapeKind::Triangle => GeometryDesc::Triangle(de(rest)?),
        ShapeKind::Disk => GeometryDesc::Disk(de(rest)?),
        ShapeKind::Cylinder => GeometryDesc::Cylinder(de(rest)?),
        ShapeKind::Mesh => GeometryDesc::Mesh(de(rest)?),
        ShapeKind::Implicit => {
            let sdf = match rest.get_mut() {
                DeValue::Table(t) => t.remove("sdf"),
                _ => None,
            };
            let mut d: super::implicit_desc::ImplicitDesc = de(rest)?;
            d.sdf = sdf.map(|v| super::implicit_desc::parse_sdf(v, 0)).transpose()?;
            GeometryDesc::Implicit(Box::new(d))
        }
    };
    Ok(ShapeDesc { common, geometry })
}

fn parse_light(v: Val<'_>) -> Result<LightDesc, SpanError> {
    let (kind, rest) = tagged::<LightKind>(v, "a light")?;
    Ok(match kind {
        LightKind::Point => LightDesc::Point(de(rest)?),
        LightKind::Spot => LightDesc::Spot(de(rest)?),
        LightKind::Directional => LightDesc::Directional(de(rest)?),
        LightKind::Constant => LightDesc::Constant(de(rest)?),
        LightKind::Envmap => LightDesc::Envmap(de(rest)?),
    })
}

/// Byte range helper for tests.
#[cfg(test)]
fn find(src: &str, needle: &str) -> std::ops::Range<usize> {
    let i = src.find(needle).unwrap();
    i..i + needle.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = "[camera]\ntype = \"perspective\"\norigin = [0, 0, 5]\ntarget = [0, 0, 0]\n";

    #[test]
    fn errors_point_at_the_key_or_value() {
        let src = format!(
            "{MIN}\n[[shapes]]\ntype = \"sphere\"\nradius = 1.0\n\n[[shapes]]\ntype = \"sphere\"\nradus = 1.0\n"
        );
        let e = parse_scene(&src).unwrap_err();
        assert_eq!(e.span, find(&src, "radus"));
        assert!(e.message.contains("unknown field `radus`"), "{}", e.message);

        let src = format!("{MIN}\n[[shapes]]\ntype = \"sphere\"\nradius = -2\n");
        let e = parse_scene(&src).unwrap_err();
        assert_eq!(e.span, find(&src, "-2"));
        assert!(e.message.contains("positive"), "{}", e.message);

        let src = format!("{MIN}\n[[shapes]]\ntype = \"cone\"\n");
        let e = parse_scene(&src).unwrap_err();
        assert_eq!(e.span, find(&src, "\"cone\""));
        assert!(e.message.contains("unknown variant `cone`"), "{}", e.message);

        let src = format!("{MIN}\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"x\"\nemission = [1, 2]\n");
        let e = parse_scene(&src).unwrap_err();
        assert!(e.message.contains("three channels"), "{}", e.message);
    }

    #[test]
    fn parses_defaults_and_common_keys() {
        let src =
            format!("{MIN}\n[[shapes]]\ntype = \"cube\"\nmaterial = \"m\"\nto_world = {{ translate = [1, 2, 3] }}\n");
        let d = parse_scene(&src).unwrap();
        assert_eq!(d.film.value.width.0, 640);
        assert_eq!(d.shapes.len(), 1);
        let s = &d.shapes[0].value;
        assert_eq!(s.common.material.as_ref().unwrap().get_ref(), "m");
        assert_eq!(
            s.common.to_world.as_ref().unwrap().get_ref().0,
            vec![TransformStep::Translate(super::super::values::Point3([1.0, 2.0, 3.0]))]
        );
    }
}
