//! pbrt's alpha masks: a shape's `"float alpha"` or `"texture alpha"`, and the float textures
//! it names (`imagemap`, `checkerboard`, `constant`, `scale`), → lancer's `opacity`.

use super::lexer::{Param, Value};
use super::params::Ps;
use super::{err, Origin, Parser, R};
use crate::scene::import::relative_to;
use crate::scene::import::toml_out::{num, string};

impl Parser<'_> {
    /// A float texture as a lancer opacity (a number or an opacity table), kept for the
    /// shapes whose `alpha` names it; lancer reads float textures nowhere else.
    pub(super) fn float_texture(&mut self, name: &str, class: &str, ps: &[Param], at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("Texture \"{name}\""));
        let v = match class {
            "imagemap" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(at, "an imagemap needs a \"string filename\"");
                };
                let to_uv = super::texture::uv_mapping(&p)?
                    .map(|m| format!(", to_uv = {m}"))
                    .unwrap_or_default();
                self.uv_mapping_kind(&p, at)?;
                for k in ["filter", "wrap", "maxanisotropy", "encoding"] {
                    p.get(k);
                }
                if p.bool("invert", false)? || p.float("scale", 1.0)? != 1.0 {
                    self.notes.note(
                        at.clone(),
                        "\"invert\" and \"scale\" on a float imagemap are not supported and were ignored",
                    );
                }
                // pbrt-v4 reads a float texture from an image's first channel.
                let file = relative_to(&self.dir, &file, self.base.as_deref());
                format!(
                    "{{ type = \"bitmap\", file = {}, channel = \"red\"{to_uv} }}",
                    string(&file)
                )
            }
            "checkerboard" => {
                let v0 = self.float_value(&p, "tex1", 1.0)?;
                let v1 = self.float_value(&p, "tex2", 0.0)?;
                let (us, vs) = (p.float("uscale", 1.0)?, p.float("vscale", 1.0)?);
                if us != vs || p.float("udelta", 0.0)? != 0.0 || p.float("vdelta", 0.0)? != 0.0 {
                    self.notes.note(
                        at.clone(),
                        "only equal uscale and vscale are supported on checkerboards",
                    );
                }
                if p.int("dimension", 2)? != 2 {
                    self.notes
                        .note(at.clone(), "3-D checkerboards are not supported: a 2-D one is used");
                }
                self.uv_mapping_kind(&p, at)?;
                format!(
                    "{{ type = \"checkerboard\", value0 = {}, value1 = {}, scale = {} }}",
                    num(v0.clamp(0.0, 1.0)),
                    num(v1.clamp(0.0, 1.0)),
                    num(us.abs())
                )
            }
            "constant" => num(self.float_value(&p, "value", 1.0)?.clamp(0.0, 1.0)),
            "scale" => {
                let s = self.float_value(&p, "scale", 1.0)?;
                match p.get("tex") {
                    Some(q) if q.ty == "texture" => {
                        let t = self.alpha_texture(q)?;
                        if s != 1.0 {
                            self.notes.note(at.clone(), "a scaled float texture is used unscaled");
                        }
                        t
                    }
                    _ => num((self.float_value(&p, "tex", 1.0)? * s).clamp(0.0, 1.0)),
                }
            }
            k => {
                for q in ps {
                    q.used.set(true);
                }
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" float texture is not supported: 1 is used as an alpha"),
                );
                num(1.0)
            }
        };
        p.finish(self);
        self.float_textures.insert(name.to_string(), v);
        Ok(())
    }

    /// A float parameter that may also name a float texture (only constants are read).
    fn float_value(&mut self, p: &Ps, name: &str, default: f64) -> R<f64> {
        match p.get(name) {
            Some(q) if q.ty == "texture" => {
                let t = self.alpha_texture(q)?;
                match t.parse::<f64>() {
                    Ok(x) => Ok(x),
                    Err(_) => {
                        self.notes.note(
                            q.origin.clone(),
                            format!("a textured \"{name}\" is not supported here: {default} is used"),
                        );
                        Ok(default)
                    }
                }
            }
            Some(_) => p.float(name, default),
            None => Ok(default),
        }
    }

    /// The opacity named by a `"texture …"` parameter.
    fn alpha_texture(&mut self, q: &Param) -> R<String> {
        let Some(Value::Str(t)) = q.values.first() else {
            return err(&q.origin, "a texture parameter needs a texture name");
        };
        match self.float_textures.get(t) {
            Some(v) => Ok(v.clone()),
            None => err(
                &q.origin,
                format!("no float texture named \"{t}\" (Texture must come first)"),
            ),
        }
    }

    /// A shape's `alpha` as a lancer `opacity` (`None` when absent or 1).
    pub(super) fn shape_alpha(&mut self, p: &Ps) -> R<Option<String>> {
        let Some(q) = p.get("alpha") else { return Ok(None) };
        let v = match (q.ty.as_str(), q.values.as_slice()) {
            ("texture", _) => self.alpha_texture(q)?,
            ("float", [Value::Num(a)]) => {
                if !(0.0..=1.0).contains(a) {
                    self.notes
                        .note(q.origin.clone(), format!("alpha {a} clamped to [0, 1]"));
                }
                num(a.clamp(0.0, 1.0))
            }
            _ => return err(&q.origin, "\"alpha\" needs one number or a float texture"),
        };
        Ok((v != "1").then_some(v))
    }
}
