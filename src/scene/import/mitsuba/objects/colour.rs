//! Mitsuba colours (rgb, srgb, spectra), reflectances, emissions and textures → lancer values.

use super::super::props::{numbers, value, value_f64, Props};
use super::super::{err, Elem, R};
use super::{Colour, Converter};
use crate::scene::import::relative_to;
use crate::scene::import::toml_out::{arr, num, string};

impl Converter<'_> {
    /// A colour property (`<rgb>`, `<srgb>`, `<spectrum>`, `<float>`, a named `<texture>` or
    /// `<ref>`), or `None` when absent.
    pub(super) fn colour(&mut self, p: &Props, name: &str, emission: bool) -> R<Option<Colour>> {
        let Some(e) = p.get(name) else { return Ok(None) };
        let o = e.origin.clone();
        Ok(Some(match e.tag.as_str() {
            "rgb" | "color" => Colour::Rgb(rgb3(e)?),
            "srgb" => {
                let c = rgb3(e)?;
                Colour::Rgb(c.map(srgb_to_linear))
            }
            "float" | "integer" => Colour::Rgb([value_f64(e)?; 3]),
            "spectrum" => self.spectrum(e, emission)?,
            "texture" => {
                if emission {
                    self.note(&o, "a textured emission is not supported: its mean (0.5) is used");
                    Colour::Rgb([0.5; 3])
                } else {
                    Colour::Texture(self.texture(e)?)
                }
            }
            "ref" => {
                let r = self.deref(e)?;
                if r.tag == "texture" && !emission {
                    Colour::Texture(self.texture(&r)?)
                } else {
                    return err(&o, format!("`{name}` refers to a <{}>, expected a <texture>", r.tag));
                }
            }
            t => return err(&o, format!("`{name}` must be a colour, found <{t}>")),
        }))
    }

    pub(super) fn spectrum(&mut self, e: &Elem, emission: bool) -> R<Colour> {
        let o = e.origin.clone();
        if let Some(kind) = e.attr("type") {
            let p = self.props(e)?;
            return match kind {
                "blackbody" if emission => {
                    let t = p.float("temperature", 6504.0)?;
                    self.note(
                        &o,
                        "a blackbody is normalised to luminance 1 in lancer (Mitsuba uses its physical scale)",
                    );
                    p.finish(self.notes);
                    Ok(Colour::Spectrum(format!(
                        "{{ type = \"blackbody\", temperature = {} }}",
                        num(t)
                    )))
                }
                "d65" if emission => {
                    let s = p.float("scale", 1.0)?;
                    p.finish(self.notes);
                    Ok(Colour::Spectrum(format!("{{ type = \"D65\", scale = {} }}", num(s))))
                }
                k => {
                    self.note(
                        &o,
                        format!("a \"{k}\" spectrum is not supported here: grey 0.5 is used"),
                    );
                    Ok(Colour::Rgb([0.5; 3]))
                }
            };
        }
        let from_file;
        let v = match e.attr("filename") {
            Some(f) => {
                from_file = spd_pairs(&self.dir.join(self.find(f)), f, &o)?;
                from_file.as_str()
            }
            None => value(e)?,
        };
        if !v.contains(':') {
            let n = numbers(v, &o)?;
            return match n.as_slice() {
                [a] => Ok(Colour::Rgb([*a; 3])),
                _ => err(
                    &o,
                    format!("a <spectrum> value is one number or wavelength:value pairs, found \"{v}\""),
                ),
            };
        }
        let mut wl = Vec::new();
        let mut vals = Vec::new();
        for pair in v.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let Some((a, b)) = pair.split_once(':') else {
                return err(&o, format!("expected wavelength:value, found \"{pair}\""));
            };
            wl.push(super::super::props::parse_f64(a.trim(), &o)?);
            vals.push(super::super::props::parse_f64(b.trim(), &o)?);
        }
        if emission {
            Ok(Colour::Spectrum(format!(
                "{{ wavelengths = {}, values = {} }}",
                arr(&wl),
                arr(&vals)
            )))
        } else {
            let Some(rgb) = crate::scene::import::reflectance_rgb(&wl, &vals) else {
                return err(
                    &o,
                    "a reflectance spectrum needs increasing wavelengths and finite values",
                );
            };
            self.note(
                &o,
                format!(
                    "a tabulated reflectance spectrum is rendered as its sRGB colour [{:.4}, {:.4}, {:.4}]",
                    rgb[0], rgb[1], rgb[2]
                ),
            );
            Ok(Colour::Rgb(rgb))
        }
    }

    /// A reflectance as TOML (a colour clamped to [0, 1], or a texture table).
    pub(super) fn reflectance(&mut self, p: &Props, name: &str, default: f64) -> R<String> {
        let o = p.get(name).map(|e| e.origin.clone());
        Ok(match self.colour(p, name, false)? {
            None => num(default),
            Some(Colour::Texture(t)) => t,
            Some(Colour::Spectrum(_)) => num(default),
            Some(Colour::Rgb(c)) => {
                let clamped = c.map(|x| x.clamp(0.0, 1.0));
                if clamped != c {
                    if let Some(o) = o {
                        self.note(&o, format!("reflectance {c:?} clamped to [0, 1]"));
                    }
                }
                arr(&clamped)
            }
        })
    }

    /// An emitted radiance or intensity as TOML.
    pub(super) fn emission(&mut self, p: &Props, name: &str, default: f64) -> R<String> {
        Ok(match self.colour(p, name, true)? {
            None => num(default),
            Some(Colour::Rgb(c)) => {
                if c.iter().any(|&x| x < 0.0) {
                    return err(p.origin(), format!("`{name}` {c:?} is negative"));
                }
                arr(&c)
            }
            Some(Colour::Spectrum(s)) | Some(Colour::Texture(s)) => s,
        })
    }

    pub(super) fn texture(&mut self, e: &Elem) -> R<String> {
        self.texture_as(e, false)
    }

    /// A texture as TOML: a colour texture, or with `opacity` the opacity table of a `mask`
    /// (a bitmap read by luminance, as Mitsuba reads a texture for a float; a checkerboard
    /// of the colours' means).
    pub(super) fn texture_as(&mut self, e: &Elem, opacity: bool) -> R<String> {
        let p = self.props(e)?;
        let out = match p.kind() {
            "bitmap" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(&e.origin, "a bitmap texture needs a `filename`");
                };
                if p.bool("raw", false)? && file.to_ascii_lowercase().ends_with(".png") {
                    self.note(&e.origin, "raw = true: lancer still decodes this PNG as sRGB");
                }
                // Mitsuba looks images up with v = 0 at the top row, lancer at the bottom.
                let [a, b, _] = self.uv_rows(&p)?;
                let to_uv = format!("[{}, {}]", arr(&a), arr(&[0.0 - b[0], 0.0 - b[1], 1.0 - b[2]]));
                for k in ["filter_type", "wrap_mode", "format"] {
                    p.get(k);
                }
                let file = relative_to(&self.dir, &self.find(&file), self.base.as_deref());
                if opacity {
                    format!(
                        "{{ type = \"bitmap\", file = {}, channel = \"luminance\", to_uv = {to_uv} }}",
                        string(&file)
                    )
                } else {
                    format!("{{ type = \"bitmap\", file = {}, to_uv = {to_uv} }}", string(&file))
                }
            }
            "checkerboard" => {
                let c0 = self.plain_colour(&p, "color0", 0.4)?;
                let c1 = self.plain_colour(&p, "color1", 0.2)?;
                // A uniform scale s is lancer's scale 2s; any other map is lancer's to_uv.
                let [a, b, _] = self.uv_rows(&p)?;
                let uniform = a[0] == b[1] && a[1] == 0.0 && b[0] == 0.0 && a[2] == 0.0 && b[2] == 0.0;
                let scale = if uniform { a[0].abs() } else { 1.0 };
                let to_uv = if uniform {
                    String::new()
                } else {
                    format!(", to_uv = [{}, {}]", arr(&a), arr(&b))
                };
                // Mitsuba's checkerboard has period 1 in uv: two squares per unit.
                if opacity {
                    if !uniform {
                        self.note(
                            &e.origin,
                            "only a uniform scale in to_uv is supported for checkerboard masks",
                        );
                    }
                    let grey = |c: [f64; 3]| ((c[0] + c[1] + c[2]) / 3.0).clamp(0.0, 1.0);
                    let out = format!(
                        "{{ type = \"checkerboard\", value0 = {}, value1 = {}, scale = {} }}",
                        num(grey(c0)),
                        num(grey(c1)),
                        num(2.0 * scale)
                    );
                    p.finish(self.notes);
                    return Ok(out);
                }
                format!(
                    "{{ type = \"checkerboard\", color0 = {}, color1 = {}, scale = {}{to_uv} }}",
                    arr(&c0),
                    arr(&c1),
                    num(2.0 * scale)
                )
            }
            k => {
                let (what, value) = if opacity { ("opacity 1", 1.0) } else { ("grey 0.5", 0.5) };
                self.note(
                    &e.origin,
                    format!("the \"{k}\" texture is not supported: {what} is used"),
                );
                return Ok(num(value));
            }
        };
        p.finish(self.notes);
        Ok(out)
    }

    pub(super) fn plain_colour(&mut self, p: &Props, name: &str, default: f64) -> R<[f64; 3]> {
        Ok(match self.colour(p, name, false)? {
            Some(Colour::Rgb(c)) => c.map(|x| x.clamp(0.0, 1.0)),
            None => [default; 3],
            Some(_) => {
                self.note(
                    p.origin(),
                    format!("`{name}` must be a plain colour here: {default} is used"),
                );
                [default; 3]
            }
        })
    }
}

impl Converter<'_> {
    /// A texture's `to_uv` as the rows (u′, v′, 1) of its 2-D affine map: Mitsuba keeps the x,
    /// y and translation rows and columns of a 4 × 4 transform. Identity without one.
    fn uv_rows(&mut self, p: &Props) -> R<[[f64; 3]; 3]> {
        let Some(t) = p.get("to_uv") else {
            return Ok([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        };
        let (_, m) = self.transform(t)?;
        let m = m.0;
        Ok([
            [m[0][0], m[0][1], m[0][3]],
            [m[1][0], m[1][1], m[1][3]],
            [0.0, 0.0, 1.0],
        ])
    }
}

/// A `.spd` file (wavelength value lines, `#` comments) as Mitsuba's inline
/// `wavelength:value, …` list.
fn spd_pairs(path: &std::path::Path, file: &str, o: &crate::scene::import::toml_out::Origin) -> R<String> {
    let text = match crate::files::read_regular(path) {
        Ok(b) if b.len() < 1 << 24 => String::from_utf8_lossy(&b).into_owned(),
        Ok(_) => return err(o, format!("{file}: a spectrum file larger than 16 MiB")),
        Err(e) => return err(o, format!("cannot read the spectrum {file}: {e}")),
    };
    let words: Vec<&str> = text
        .lines()
        .flat_map(|l| l.split('#').next().unwrap_or("").split_whitespace())
        .collect();
    if words.len() < 2 || !words.len().is_multiple_of(2) {
        return err(
            o,
            format!("{file}: expected wavelength value pairs, found {} numbers", words.len()),
        );
    }
    Ok(words
        .chunks(2)
        .map(|w| format!("{}:{}", w[0], w[1]))
        .collect::<Vec<_>>()
        .join(", "))
}

/// An `<rgb>` value: one number or three.
pub(super) fn rgb3(e: &Elem) -> R<[f64; 3]> {
    let v = value(e)?;
    if let Some(hex) = v.trim().strip_prefix('#') {
        if hex.len() == 6 {
            if let Ok(x) = u32::from_str_radix(hex, 16) {
                let c = [(x >> 16) & 255, (x >> 8) & 255, x & 255].map(|c| srgb_to_linear(c as f64 / 255.0));
                return Ok(c);
            }
        }
    }
    match numbers(v, &e.origin)?.as_slice() {
        [a] => Ok([*a; 3]),
        [a, b, c] => Ok([*a, *b, *c]),
        _ => err(&e.origin, format!("a colour is one number or three, found \"{v}\"")),
    }
}

/// The sRGB transfer function, inverted.
pub(super) fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
