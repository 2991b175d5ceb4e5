//! Mitsuba BSDFs → lancer materials (named indices of refraction, roughness, wrappers).

use super::super::props::{value, value_f64, Props};
use super::super::{err, Elem, R};
use super::{Colour, Converter};
use crate::scene::import::toml_out::{arr, num, string, Table};
use crate::scene::import::Notes;

/// Mitsuba's named indices of refraction (its documentation's table, at 20 °C).
const IOR_NAMES: [(&str, f64); 23] = [
    ("vacuum", 1.0),
    ("helium", 1.000036),
    ("hydrogen", 1.000132),
    ("air", 1.000277),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.5750),
    ("diamond", 2.419),
];

impl Converter<'_> {
    /// Writes a BSDF as a material and returns its lancer name (once per id).
    pub(super) fn material(&mut self, e: &Elem) -> R<String> {
        let id = e.attr("id").map(str::to_string);
        if let Some(id) = &id {
            if let Some(n) = self.materials.get(id) {
                return Ok(n.clone());
            }
        }
        let wanted = id
            .clone()
            .unwrap_or_else(|| format!("{}_{}", e.attr("type").unwrap_or("bsdf"), self.names.len() + 1));
        let name = self.unique(&wanted);
        if let Some(id) = &id {
            self.materials.insert(id.clone(), name.clone());
        }
        let table = self.bsdf(e, &name)?;
        self.out.materials.push((name.clone(), table));
        Ok(name)
    }

    /// The nested BSDF of a wrapper (twosided, mask, bumpmap, …).
    pub(super) fn inner_bsdf<'a>(&self, p: &Props<'a>) -> R<Option<Elem>> {
        for n in &p.nested {
            match n.tag.as_str() {
                "bsdf" => return Ok(Some((*n).clone())),
                "ref" => {
                    let r = self.deref(n)?;
                    if r.tag == "bsdf" {
                        return Ok(Some(r));
                    }
                }
                _ => {}
            }
        }
        Ok(None)
    }

    /// The `opacity` of a `mask` BSDF (default 0.5) as a shape's TOML `opacity`.
    fn mask_opacity(&mut self, p: &Props) -> R<String> {
        let Some(e) = p.get("opacity") else { return Ok(num(0.5)) };
        let o = e.origin.clone();
        match e.tag.as_str() {
            "float" | "integer" => {
                let a = value_f64(e)?;
                if !(0.0..=1.0).contains(&a) {
                    self.note(&o, format!("opacity {a} clamped to [0, 1]"));
                }
                Ok(num(a.clamp(0.0, 1.0)))
            }
            "texture" => self.texture_as(e, true),
            "ref" => {
                let r = self.deref(e)?;
                if r.tag != "texture" {
                    return err(&o, format!("`opacity` refers to a <{}>, expected a <texture>", r.tag));
                }
                self.texture_as(&r, true)
            }
            "rgb" | "color" | "srgb" | "spectrum" => {
                let c = match self.colour(p, "opacity", false)? {
                    Some(super::Colour::Rgb(c)) => c,
                    _ => [1.0; 3],
                };
                let a = ((c[0] + c[1] + c[2]) / 3.0).clamp(0.0, 1.0);
                self.note(&o, format!("a coloured opacity: its mean {a} is used"));
                Ok(num(a))
            }
            t => err(&o, format!("`opacity` must be a number or a texture, found <{t}>")),
        }
    }

    pub(super) fn ior(&mut self, p: &Props, name: &str, default: f64) -> R<f64> {
        let Some(e) = p.get(name) else { return Ok(default) };
        let v = value(e)?.trim().to_string();
        if let Ok(x) = v.parse::<f64>() {
            if x > 0.0 && x.is_finite() {
                return Ok(x);
            }
            return err(
                &e.origin,
                format!("`{name}` = {v}: an index of refraction must be positive"),
            );
        }
        match IOR_NAMES.iter().find(|(n, _)| n.eq_ignore_ascii_case(&v)) {
            Some((_, x)) => Ok(*x),
            None => {
                let names: Vec<&str> = IOR_NAMES.iter().map(|(n, _)| *n).collect();
                err(
                    &e.origin,
                    format!(
                        "unknown material \"{v}\" for `{name}`: expected a number or one of {}",
                        names.join(", ")
                    ),
                )
            }
        }
    }

    /// Roughness from `alpha` (or `alpha_u`/`alpha_v`), noting what is approximated, and the
    /// `distribution` in `t` (Mitsuba's default for rough BSDFs is Beckmann).
    pub(super) fn alpha(&mut self, p: &Props, default: f64, t: &mut Table) -> R<Alpha> {
        let beckmann = match p.string("distribution")? {
            Some((d, _)) if d == "ggx" => false,
            Some((d, _)) if d == "beckmann" => true,
            Some((d, e)) => {
                self.note(
                    &e.origin,
                    format!("the \"{d}\" microfacet distribution is not known: GGX is used"),
                );
                false
            }
            None => true,
        };
        if beckmann {
            t.set("distribution", string("beckmann"));
        }
        if p.has("alpha_u") || p.has("alpha_v") {
            let u = p.float("alpha_u", default)?;
            let v = p.float("alpha_v", default)?;
            if u != v {
                self.note(
                    p.origin(),
                    format!("anisotropic roughness ({u}, {v}) is rendered isotropic with α = √(αu·αv)"),
                );
            }
            return Ok(Alpha::Number((u * v).sqrt()));
        }
        match p.get("alpha") {
            // Mitsuba reads a texture for a float by its luminance, as lancer's alpha maps.
            Some(e) if e.tag == "texture" || e.tag == "ref" => match self.colour(p, "alpha", false)? {
                Some(Colour::Texture(tex)) => Ok(Alpha::Texture(tex)),
                Some(Colour::Rgb(c)) => Ok(Alpha::Number((c[0] + c[1] + c[2]) / 3.0)),
                _ => Ok(Alpha::Number(default)),
            },
            Some(e) => Ok(Alpha::Number(value_f64(e)?)),
            None => Ok(Alpha::Number(default)),
        }
    }

    pub(super) fn bsdf(&mut self, e: &Elem, name: &str) -> R<Table> {
        let p = self.props(e)?;
        let mut t = Table::new(e.origin.clone());
        let kind = p.kind().to_string();
        match kind.as_str() {
            "diffuse" => {
                t.set("type", string("diffuse"));
                t.set("reflectance", self.reflectance(&p, "reflectance", 0.5)?);
            }
            "conductor" | "roughconductor" => {
                let alpha = if kind == "roughconductor" {
                    self.alpha(&p, 0.1, &mut t)?
                } else {
                    Alpha::Number(0.0)
                };
                let metal = p.string("material")?;
                let has_eta = p.has("eta") || p.has("k");
                match (&metal, has_eta) {
                    (_, true) => {
                        t.set("type", string("conductor"));
                        let eta = self.index(&p, "eta", 0.0, 1e-4)?;
                        let k = self.index(&p, "k", 1.0, 0.0)?;
                        t.set("eta", eta);
                        t.set("k", k);
                    }
                    (Some((m, _)), false) if ["Au", "Ag", "Cu", "Al"].contains(&m.as_str()) => {
                        t.set("type", string("conductor"));
                        t.set("preset", string(m));
                    }
                    (None, false) | (Some(_), false)
                        if metal.as_ref().is_none_or(|(m, _)| m == "none") && !alpha.is_rough() =>
                    {
                        t.set("type", string("mirror"));
                    }
                    (None, false) => {
                        // Mitsuba's default "none": a perfect reflector (η = 0, k = 1).
                        t.set("type", string("conductor"));
                        t.set("eta", arr(&[1e-4; 3]));
                        t.set("k", arr(&[1.0; 3]));
                    }
                    (Some((m, me)), false) => {
                        let o = me.origin.clone();
                        if m == "none" {
                            t.set("type", string("conductor"));
                            t.set("eta", arr(&[1e-4; 3]));
                            t.set("k", arr(&[1.0; 3]));
                        } else {
                            self.note(
                                &o,
                                format!("lancer has no data for the metal \"{m}\": aluminium (\"Al\") is used"),
                            );
                            t.set("type", string("conductor"));
                            t.set("preset", string("Al"));
                        }
                    }
                }
                if t.entries.iter().any(|(k, v)| k == "type" && v == "\"conductor\"") && alpha.is_rough() {
                    t.set("alpha", alpha.toml());
                } else {
                    t.remove("distribution");
                }
                if p.has("specular_reflectance") {
                    let o = p
                        .get("specular_reflectance")
                        .map(|x| x.origin.clone())
                        .unwrap_or(e.origin.clone());
                    self.note(
                        &o,
                        "specular_reflectance on a conductor is not supported and was ignored",
                    );
                }
                p.get("ext_eta");
            }
            "dielectric" | "roughdielectric" | "thindielectric" => {
                let int_ior = self.ior(&p, "int_ior", 1.5046)?;
                let ext_ior = self.ior(&p, "ext_ior", 1.000277)?;
                for k in ["specular_reflectance", "specular_transmittance"] {
                    if let Some(x) = p.get(k) {
                        self.note(&x.origin, format!("{k} is not supported on glass and was ignored"));
                    }
                }
                match kind.as_str() {
                    "dielectric" => {
                        t.set("type", string("dielectric"));
                        t.set("ior", num(int_ior));
                        t.set("ext_ior", num(ext_ior));
                    }
                    "roughdielectric" => {
                        let alpha = self.alpha(&p, 0.1, &mut t)?;
                        t.set("type", string("rough_dielectric"));
                        t.set("ior", num(int_ior));
                        t.set("ext_ior", num(ext_ior));
                        t.set("alpha", alpha.toml());
                    }
                    _ => {
                        t.set("type", string("thin_dielectric"));
                        t.set("ior", num(int_ior / ext_ior));
                    }
                }
            }
            "plastic" | "roughplastic" => {
                let int_ior = self.ior(&p, "int_ior", 1.49)?;
                let ext_ior = self.ior(&p, "ext_ior", 1.000277)?;
                t.set("type", string("plastic"));
                t.set("diffuse", self.reflectance(&p, "diffuse_reflectance", 0.5)?);
                t.set("ior", num(int_ior / ext_ior));
                if kind == "roughplastic" {
                    let alpha = self.alpha(&p, 0.1, &mut t)?;
                    t.set("alpha", alpha.toml());
                }
                if p.bool("nonlinear", false)? {
                    self.note(e, "nonlinear = true is not supported: the plastic is linear");
                }
                if let Some(x) = p.get("specular_reflectance") {
                    self.note(
                        &x.origin,
                        "specular_reflectance on plastic is not supported and was ignored",
                    );
                }
            }
            "twosided" | "mask" | "bumpmap" | "normalmap" => {
                let Some(inner) = self.inner_bsdf(&p)? else {
                    return err(&e.origin, format!("<bsdf type=\"{kind}\"> needs a nested <bsdf>"));
                };
                match kind.as_str() {
                    "mask" => {
                        let opacity = self.mask_opacity(&p)?;
                        self.opacities.insert(name.to_string(), opacity);
                    }
                    "bumpmap" | "normalmap" => {
                        for n in p.nested.iter().filter(|n| n.tag == "texture") {
                            let _ = n;
                        }
                        p.get("normalmap");
                        p.get("scale");
                        self.note(
                            e,
                            format!("{kind} is not supported: the surface is rendered unperturbed"),
                        );
                    }
                    _ => {}
                }
                // lancer's surfaces already scatter on both sides.
                let inner_t = self.bsdf(&inner, name)?;
                p.finish(self.notes);
                return Ok(inner_t);
            }
            "blendbsdf" => {
                let mut parts = Vec::new();
                for n in &p.nested {
                    let b = match n.tag.as_str() {
                        "bsdf" => (*n).clone(),
                        "ref" => self.deref(n)?,
                        _ => continue,
                    };
                    parts.push(b);
                }
                if parts.len() != 2 {
                    return err(
                        &e.origin,
                        format!("a blendbsdf needs two nested BSDFs, found {}", parts.len()),
                    );
                }
                let mut names = Vec::new();
                for (i, b) in parts.iter().enumerate() {
                    let n = if b.attr("id").is_some() {
                        self.material(b)?
                    } else {
                        let n = self.unique(&format!("{name}.{i}"));
                        let table = self.bsdf(b, &n)?;
                        self.out.materials.push((n.clone(), table));
                        n
                    };
                    names.push(string(&n));
                }
                // A number, or a texture read for a float (by its luminance, as lancer's
                // textured weights are).
                let weight = match p.get("weight") {
                    Some(w) if w.tag == "float" => num(value_f64(w)?.clamp(0.0, 1.0)),
                    Some(_) => self.reflectance(&p, "weight", 0.5)?,
                    None => num(0.5),
                };
                t.set("type", string("blend"));
                t.set("materials", format!("[{}]", names.join(", ")));
                t.set("weight", weight);
            }
            "principled" | "principledthin" => {
                self.note(
                    e,
                    "the principled BSDF is approximated by lancer's plastic (base_color, α = roughness²)",
                );
                let base = self.reflectance(&p, "base_color", 0.5)?;
                let r = p.float("roughness", 0.5)?;
                t.set("type", string("plastic"));
                t.set("diffuse", base);
                t.set("ior", num(p.float("eta", 1.5)?.max(1.0001)));
                t.set("alpha", num(r * r));
                for k in [
                    "metallic",
                    "specular",
                    "spec_tint",
                    "anisotropic",
                    "sheen",
                    "sheen_tint",
                    "clearcoat",
                    "clearcoat_gloss",
                    "spec_trans",
                ] {
                    p.get(k);
                }
            }
            k => {
                self.note(
                    e,
                    format!("the \"{k}\" BSDF is not supported: a diffuse grey (0.5) is used"),
                );
                t.set("type", string("diffuse"));
                t.set("reflectance", num(0.5));
                p.finish(&mut Notes::default());
                return Ok(t);
            }
        }
        p.finish(self.notes);
        Ok(t)
    }

    /// A conductor's eta or k as TOML: a colour (clamped to `min`), or a table of
    /// wavelength:value pairs (inline or from a `.spd` file), kept spectral.
    pub(super) fn index(&mut self, p: &Props, name: &str, default: f64, min: f64) -> R<String> {
        let colour = |c: [f64; 3]| arr(&c.map(|x| x.max(min)));
        Ok(match self.colour(p, name, true)? {
            Some(Colour::Rgb(c)) => colour(c),
            None => colour([default; 3]),
            Some(Colour::Spectrum(s)) if s.starts_with("{ wavelengths") => s,
            Some(_) => {
                self.note(
                    p.origin(),
                    format!("`{name}` must be a colour or a tabulated spectrum here: {default} is used"),
                );
                colour([default; 3])
            }
        })
    }
}

/// A Mitsuba roughness: a number, or a texture (TOML) read by its luminance.
pub(super) enum Alpha {
    /// α.
    Number(f64),
    /// A lancer texture table.
    Texture(String),
}

impl Alpha {
    /// Whether the surface is rough (a texture counts as rough).
    fn is_rough(&self) -> bool {
        match self {
            Alpha::Number(a) => *a > 0.0,
            Alpha::Texture(_) => true,
        }
    }

    /// The TOML value of `alpha`.
    fn toml(&self) -> String {
        match self {
            Alpha::Number(a) => num(*a),
            Alpha::Texture(t) => t.clone(),
        }
    }
}
