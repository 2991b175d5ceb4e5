//! pbrt's `Texture` statements (colour textures) and texture parameters → lancer textures.

use super::lexer::{Param, Value};
use super::params::{Col, Ps};
use super::{err, Parser, R};
use crate::scene::import::relative_to;
use crate::scene::import::toml_out::{arr, num, string, Origin};

impl Parser<'_> {
    pub(super) fn texture(&mut self, name: &str, ty: &str, class: &str, ps: &[Param], at: &Origin) -> R<String> {
        let p = Ps::new(ps, format!("Texture \"{name}\""));
        debug_assert_ne!(ty, "float", "float textures are read by float_texture");
        let v = match class {
            "imagemap" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(at, "an imagemap needs a \"string filename\"");
                };
                let to_uv = uv_mapping(&p)?.map(|m| format!(", to_uv = {m}")).unwrap_or_default();
                self.uv_mapping_kind(&p, at)?;
                for k in ["filter", "wrap", "maxanisotropy", "encoding"] {
                    p.get(k);
                }
                let file = relative_to(&self.dir, &file, self.base.as_deref());
                let mut v = format!("{{ type = \"bitmap\", file = {}{to_uv} }}", string(&file));
                // pbrt-v4 scales the image, then inverts it (1 − v): lancer's scale and mix.
                let scale = p.float("scale", 1.0)?;
                if scale != 1.0 {
                    v = format!("{{ type = \"scale\", texture = {v}, scale = {} }}", num(scale.max(0.0)));
                }
                if p.bool("invert", false)? {
                    v = format!("{{ type = \"mix\", color0 = 1.0, color1 = 0.0, amount = {v} }}");
                }
                v
            }
            "checkerboard" => {
                let c1 = self.plain(&p, "tex1", 1.0)?;
                let c2 = self.plain(&p, "tex2", 0.0)?;
                let (us, vs) = (p.float("uscale", 1.0)?, p.float("vscale", 1.0)?);
                let uniform = us == vs && p.float("udelta", 0.0)? == 0.0 && p.float("vdelta", 0.0)? == 0.0;
                // Equal scales are lancer's scale; anything else is its to_uv.
                let (scale, to_uv) = match uniform {
                    true => (us.abs(), String::new()),
                    false => (1.0, format!(", to_uv = {}", uv_mapping(&p)?.unwrap_or_default())),
                };
                if p.int("dimension", 2)? != 2 {
                    self.notes
                        .note(at.clone(), "3-D checkerboards are not supported: a 2-D one is used");
                }
                self.uv_mapping_kind(&p, at)?;
                format!(
                    "{{ type = \"checkerboard\", color0 = {}, color1 = {}, scale = {}{to_uv} }}",
                    arr(&c1.map(|x| x.clamp(0.0, 1.0))),
                    arr(&c2.map(|x| x.clamp(0.0, 1.0))),
                    num(scale)
                )
            }
            "constant" => arr(&self.plain(&p, "value", 1.0)?.map(|x| x.clamp(0.0, 1.0))),
            "scale" => {
                let s = self.plain(&p, "scale", 1.0)?;
                match self.colour(&p, "tex", false)? {
                    Some(Col::Rgb(c)) => arr(&[c[0] * s[0], c[1] * s[1], c[2] * s[2]].map(|x| x.clamp(0.0, 1.0))),
                    Some(Col::Texture(t)) if s == [1.0; 3] => t,
                    Some(Col::Texture(t)) => format!(
                        "{{ type = \"scale\", texture = {t}, scale = {} }}",
                        arr(&s.map(|x| x.max(0.0)))
                    ),
                    _ => arr(&s.map(|x| x.clamp(0.0, 1.0))),
                }
            }
            "mix" => {
                let side = |s: &mut Self, name: &str, default: f64| -> R<String> {
                    Ok(match s.colour(&p, name, false)? {
                        Some(Col::Texture(t)) => t,
                        Some(Col::Rgb(c)) => arr(&c.map(|x| x.clamp(0.0, 1.0))),
                        _ => arr(&[default; 3]),
                    })
                };
                let (t1, t2) = (side(self, "tex1", 0.0)?, side(self, "tex2", 1.0)?);
                let amount = match p.get("amount") {
                    Some(q) if q.ty == "texture" => self.amount_texture(q, "mix amount")?,
                    _ => num(p.float("amount", 0.5)?.clamp(0.0, 1.0)),
                };
                format!("{{ type = \"mix\", color0 = {t1}, color1 = {t2}, amount = {amount} }}")
            }
            k => {
                for q in ps {
                    q.used.set(true);
                }
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" texture is not supported: grey 0.5 is used"),
                );
                num(0.5)
            }
        };
        p.finish(self);
        Ok(v)
    }

    /// A float texture named by `q` as a colour texture, for a mix amount (`what`): its
    /// colour where it is an image (noted: pbrt reads the first channel).
    pub(super) fn amount_texture(&mut self, q: &Param, what: &str) -> R<String> {
        let Some(Value::Str(name)) = q.values.first() else {
            return err(&q.origin, "a texture parameter needs a texture name");
        };
        match self.float_textures.get(name).map(|t| float_as_colour(t)) {
            Some((t, exact)) => {
                if !exact {
                    self.notes.note(
                        q.origin.clone(),
                        format!("a float image as a {what} is read by its colour (exact for grey images)"),
                    );
                }
                Ok(t)
            }
            None => err(
                &q.origin,
                format!("no float texture named \"{name}\" (Texture must come first)"),
            ),
        }
    }

    /// A texture's `"string mapping"`: lancer has pbrt's default, `uv`; the others
    /// (spherical, cylindrical, planar) are noted and read as uv.
    pub(super) fn uv_mapping_kind(&mut self, p: &Ps, at: &Origin) -> R<()> {
        if let Some((m, _)) = p.string("mapping")? {
            if m != "uv" {
                for k in ["v1", "v2", "udelta", "vdelta"] {
                    p.get(k);
                }
                self.notes.note(
                    at.clone(),
                    format!("the \"{m}\" texture mapping is not supported: the shape's uv are used"),
                );
            }
        }
        Ok(())
    }

    pub(super) fn plain(&mut self, p: &Ps, name: &str, default: f64) -> R<[f64; 3]> {
        Ok(match self.colour(p, name, false)? {
            Some(Col::Rgb(c)) => c,
            None => [default; 3],
            Some(_) => {
                self.notes.note(
                    p.get(name).map(|q| q.origin.clone()).expect("read"),
                    format!("\"{name}\" must be a plain colour here: {default} is used"),
                );
                [default; 3]
            }
        })
    }
}

/// A float texture's lancer opacity TOML (a number, a checkerboard of `value0`/`value1`, or a
/// bitmap read by one channel) as a colour texture, and whether that is exact (a bitmap's
/// colour is its channels, equal to the one channel only in grey images).
fn float_as_colour(t: &str) -> (String, bool) {
    if t.contains(", channel = \"red\"") {
        return (t.replacen(", channel = \"red\"", "", 1), false);
    }
    (t.replace("value0 =", "color0 =").replace("value1 =", "color1 ="), true)
}

/// pbrt's uv mapping (`uscale`, `vscale`, `udelta`, `vdelta`: s = su·u + du, t = sv·v + dv) as
/// lancer's `to_uv`; `None` for the identity.
pub(super) fn uv_mapping(p: &Ps) -> R<Option<String>> {
    let (su, sv) = (p.float("uscale", 1.0)?, p.float("vscale", 1.0)?);
    let (du, dv) = (p.float("udelta", 0.0)?, p.float("vdelta", 0.0)?);
    if (su, sv, du, dv) == (1.0, 1.0, 0.0, 0.0) {
        return Ok(None);
    }
    Ok(Some(format!("[{}, {}]", arr(&[su, 0.0, du]), arr(&[0.0, sv, dv]))))
}
