//! pbrt's colours, spectra (named, tabulated, `.spd` files) and materials → lancer tables
//! (textures: `texture.rs`).

use super::lexer::{Param, Value};
use super::params::{Col, Ps};
use super::{err, Parser, R};
use crate::scene::import::toml_out::{arr, int, num, string, Origin, Table};

impl Parser<'_> {
    /// A spectrum parameter: `rgb`, `blackbody`, `spectrum` (named or pairs), `float`, or a
    /// `texture` name.
    pub(super) fn colour(&mut self, p: &Ps, name: &str, emission: bool) -> R<Option<Col>> {
        let Some(q) = p.get(name) else { return Ok(None) };
        let o = q.origin.clone();
        let numsv: Vec<f64> = q
            .values
            .iter()
            .filter_map(|v| if let Value::Num(x) = v { Some(*x) } else { None })
            .collect();
        Ok(Some(match q.ty.as_str() {
            "rgb" => Col::Rgb([numsv[0], numsv[1], numsv[2]]),
            "float" => match numsv.as_slice() {
                [x] => Col::Rgb([*x; 3]),
                _ => return err(&o, format!("\"{name}\" needs one number")),
            },
            "blackbody" => {
                if emission {
                    Col::Spectrum(format!("{{ type = \"blackbody\", temperature = {} }}", num(numsv[0])))
                } else {
                    self.notes
                        .note(o, "a blackbody reflectance is not supported: grey 0.5 is used");
                    Col::Rgb([0.5; 3])
                }
            }
            "spectrum" => match q.values.as_slice() {
                [Value::Str(s)] => self.named_spectrum(s, emission, &o)?,
                v if v.len() >= 2 && v.len() % 2 == 0 && numsv.len() == v.len() => {
                    let wl: Vec<f64> = numsv.iter().step_by(2).copied().collect();
                    let vals: Vec<f64> = numsv.iter().skip(1).step_by(2).copied().collect();
                    if emission {
                        Col::Spectrum(format!("{{ wavelengths = {}, values = {} }}", arr(&wl), arr(&vals)))
                    } else {
                        let Some(rgb) = crate::scene::import::reflectance_rgb(&wl, &vals) else {
                            return err(
                                &o,
                                "a reflectance spectrum needs increasing wavelengths and finite values",
                            );
                        };
                        self.notes.note(
                            o,
                            format!(
                                "a tabulated reflectance is rendered as its sRGB colour [{:.4}, {:.4}, {:.4}]",
                                rgb[0], rgb[1], rgb[2]
                            ),
                        );
                        Col::Rgb(rgb)
                    }
                }
                _ => {
                    return err(
                        &o,
                        format!("\"spectrum {name}\" needs wavelength-value pairs or a named spectrum"),
                    )
                }
            },
            "texture" => {
                let Some(Value::Str(t)) = q.values.first() else {
                    return err(&o, "a texture parameter needs a texture name");
                };
                match self.textures.get(t) {
                    Some(v) if !emission => Col::Texture(v.clone()),
                    Some(_) => {
                        self.notes.note(o, "a textured emission is not supported: 1 is used");
                        Col::Rgb([1.0; 3])
                    }
                    None if self.float_textures.contains_key(t) => {
                        self.notes.note(
                            o,
                            format!("float textures (\"{t}\") are read only as a shape's alpha: 0.5 is used"),
                        );
                        Col::Rgb([0.5; 3])
                    }
                    None => return err(&o, format!("no texture named \"{t}\" (Texture must come first)")),
                }
            }
            t => return err(&o, format!("\"{name}\" cannot be a {t}")),
        }))
    }

    pub(super) fn named_spectrum(&mut self, s: &str, emission: bool, o: &Origin) -> R<Col> {
        let illum = |k: &str| Col::Spectrum(format!("{{ type = \"{k}\" }}"));
        if s.to_ascii_lowercase().ends_with(".spd") {
            let (wl, v) = self.spd(s, o)?;
            if emission {
                return Ok(Col::Spectrum(format!(
                    "{{ wavelengths = {}, values = {} }}",
                    arr(&wl),
                    arr(&v)
                )));
            }
            let rgb = [630.0, 532.0, 465.0].map(|l| sample(&wl, &v, l));
            self.notes.note(
                o.clone(),
                format!("the reflectance spectrum {s} is reduced to RGB (its values at 630, 532 and 465 nm)"),
            );
            return Ok(Col::Rgb(rgb));
        }
        Ok(match s {
            "stdillum-D65" if emission => illum("D65"),
            "stdillum-A" if emission => illum("A"),
            "stdillum-F11" if emission => illum("F11"),
            _ => {
                self.notes.note(
                    o.clone(),
                    format!(
                        "the named spectrum \"{s}\" is not known here: {} is used",
                        if emission { "white" } else { "grey 0.5" }
                    ),
                );
                Col::Rgb([if emission { 1.0 } else { 0.5 }; 3])
            }
        })
    }

    pub(super) fn reflectance(&mut self, p: &Ps, name: &str, default: f64) -> R<String> {
        Ok(match self.colour(p, name, false)? {
            None => num(default),
            Some(Col::Texture(t)) => t,
            Some(Col::Spectrum(_)) => num(default),
            Some(Col::Rgb(c)) => {
                let k = c.map(|x| x.clamp(0.0, 1.0));
                if k != c {
                    let o = p.get(name).map(|q| q.origin.clone()).expect("read above");
                    self.notes.note(o, format!("reflectance {c:?} clamped to [0, 1]"));
                }
                arr(&k)
            }
        })
    }

    pub(super) fn emission(&mut self, p: &Ps, name: &str, scale: f64) -> R<String> {
        Ok(match self.colour(p, name, true)? {
            None => arr(&[scale; 3]),
            Some(Col::Rgb(c)) => arr(&c.map(|x| x * scale)),
            Some(Col::Spectrum(s)) => {
                if scale == 1.0 {
                    s
                } else {
                    format!("{}, scale = {} }}", s.trim_end_matches('}').trim_end(), num(scale))
                }
            }
            Some(Col::Texture(_)) => arr(&[scale; 3]),
        })
    }

    // ------------------------------------------------------------ materials

    /// A roughness given by a float texture (`"texture roughness"`, or u/v), for the materials
    /// whose lancer twins take alpha maps: the texture as a colour texture (lancer's α is its
    /// luminance) and whether pbrt remaps it (α = √r); `None` when the roughness is a number.
    fn textured_alpha(&mut self, p: &Ps) -> R<Option<(String, bool)>> {
        let Some(q) = ["roughness", "uroughness", "vroughness"]
            .into_iter()
            .filter_map(|n| p.get(n))
            .find(|q| q.ty == "texture")
        else {
            return Ok(None);
        };
        let tex = self.amount_texture(q, "roughness")?;
        for n in ["roughness", "uroughness", "vroughness"] {
            if let Some(o) = p.get(n).filter(|o| o.name != q.name) {
                self.notes.note(
                    o.origin.clone(),
                    format!("\"{}\" is ignored: the textured \"{}\" is used", o.name, q.name),
                );
            }
        }
        Ok(Some((tex, p.bool("remaproughness", true)?)))
    }

    /// GGX α from "roughness" (or u/v), remapped as pbrt-v4 does (α = √r) unless
    /// "remaproughness" is false.
    pub(super) fn alpha(&mut self, p: &Ps, at: &Origin) -> R<f64> {
        let float_or_tex = |s: &mut Self, name: &str| -> R<Option<f64>> {
            match p.get(name) {
                None => Ok(None),
                Some(q) if q.ty == "texture" => {
                    s.notes.note(
                        q.origin.clone(),
                        format!("a textured \"{name}\" is not supported: 0 is used"),
                    );
                    Ok(Some(0.0))
                }
                Some(q) => match q.values.as_slice() {
                    [Value::Num(x)] => Ok(Some(*x)),
                    _ => err(&q.origin, format!("\"{name}\" needs one number")),
                },
            }
        };
        let r = float_or_tex(self, "roughness")?;
        let u = float_or_tex(self, "uroughness")?;
        let v = float_or_tex(self, "vroughness")?;
        let r = match (u, v) {
            (Some(u), Some(v)) if u != v => {
                self.notes.note(
                    at.clone(),
                    format!("anisotropic roughness ({u}, {v}) is rendered isotropic (their geometric mean)"),
                );
                (u * v).sqrt()
            }
            (Some(u), _) => u,
            (_, Some(v)) => v,
            _ => r.unwrap_or(0.0),
        };
        let remap = p.bool("remaproughness", true)?;
        Ok(if remap { r.max(0.0).sqrt() } else { r.max(0.0) })
    }

    pub(super) fn eta(&mut self, p: &Ps, default: f64) -> R<String> {
        let Some(q) = p.get("eta") else { return Ok(num(default)) };
        Ok(match q.values.as_slice() {
            [Value::Num(x)] if *x > 0.0 => num(*x),
            [Value::Str(s)] => match s.as_str() {
                "glass-BK7" => string("BK7"),
                "glass-BAF10" => string("BAF10"),
                "glass-SF11" | "glass-F11" => string("SF11"),
                other => {
                    self.notes.note(
                        q.origin.clone(),
                        format!("the glass \"{other}\" is not known here: η = 1.5 is used"),
                    );
                    num(1.5)
                }
            },
            _ => return err(&q.origin, "\"eta\" needs a positive number or a named glass spectrum"),
        })
    }

    /// The metal of a conductor: `PREFIXeta`/`PREFIXk` as pbrt's named metals (lancer's
    /// presets), RGB values, or spectra (`.spd` files, inline pairs) as lancer's tables;
    /// `PREFIXreflectance` is approximated by silver. pbrt-v4's default is copper.
    pub(super) fn conductor(&mut self, p: &Ps, prefix: &str, t: &mut Table, at: &Origin) -> R<()> {
        // A bare conductor's keys are `preset`, `eta`, `k`; a coated one's `conductor_…`.
        let out = if prefix.is_empty() { "" } else { "conductor_" };
        if prefix.is_empty() {
            t.set("type", string("conductor"));
        }
        let preset = |s: &str| -> Option<&'static str> {
            match s {
                "metal-Au-eta" | "metal-Au-k" => Some("Au"),
                "metal-Ag-eta" | "metal-Ag-k" => Some("Ag"),
                "metal-Cu-eta" | "metal-Cu-k" => Some("Cu"),
                "metal-Al-eta" | "metal-Al-k" => Some("Al"),
                _ => None,
            }
        };
        let (ek, kk, rk) = (
            format!("{prefix}eta"),
            format!("{prefix}k"),
            format!("{prefix}reflectance"),
        );
        let named = |name: &str| match p.list.iter().find(|q| q.name == name).map(|q| q.values.as_slice()) {
            Some([Value::Str(s)]) => Some(s.clone()),
            _ => None,
        };
        let given = |name: &str| p.list.iter().any(|q| q.name == name);
        if given(&rk) {
            // pbrt-v4: η = 1 and k = 2√r/√(1 − r), the metal of normal reflectance r.
            match self.colour(p, &rk, false)? {
                Some(Col::Rgb(c)) => {
                    let k = c.map(|r| {
                        let r = r.clamp(0.0, 0.9999);
                        2.0 * r.sqrt() / (1.0 - r).sqrt()
                    });
                    t.set(&format!("{out}eta"), arr(&[1.0; 3]));
                    t.set(&format!("{out}k"), arr(&k));
                }
                _ => {
                    self.notes.note(
                        at.clone(),
                        "a conductor given by a textured reflectance is rendered as silver",
                    );
                    t.set(&format!("{out}preset"), string("Ag"));
                }
            }
            return Ok(());
        }
        if !given(&ek) && !given(&kk) {
            t.set(&format!("{out}preset"), string("Cu"));
            return Ok(());
        }
        if let Some(pr) = named(&ek)
            .as_deref()
            .and_then(preset)
            .or(named(&kk).as_deref().and_then(preset))
        {
            p.get(&ek);
            p.get(&kk);
            t.set(&format!("{out}preset"), string(pr));
            return Ok(());
        }
        // pbrt's other named metal spectra (metal-CuZn-eta, metal-MgO-eta, …): no data here.
        if let Some(unknown) = [named(&ek), named(&kk)]
            .into_iter()
            .flatten()
            .find(|n| n.starts_with("metal-") && !n.contains('/') && !n.ends_with(".spd"))
        {
            p.get(&ek);
            p.get(&kk);
            self.notes.note(
                at.clone(),
                format!(
                    "lancer has no data for pbrt's named spectrum \"{unknown}\": copper (pbrt's default metal) is used"
                ),
            );
            t.set(&format!("{out}preset"), string("Cu"));
            return Ok(());
        }
        // A TOML value: a colour, or a table (values clamped to `min`).
        let index = |s: &mut Self, name: &str, default: f64, min: f64| -> R<String> {
            let colour = |c: [f64; 3]| arr(&c.map(|x| x.max(min)));
            let Some(q) = p.get(name) else {
                return Ok(colour([default; 3]));
            };
            let o = q.origin.clone();
            let table = match (q.ty.as_str(), q.values.as_slice()) {
                ("rgb", v) => {
                    return Ok(colour([0, 1, 2].map(|i| {
                        if let Some(Value::Num(x)) = v.get(i) {
                            *x
                        } else {
                            default
                        }
                    })))
                }
                ("float", [Value::Num(x)]) => return Ok(colour([*x; 3])),
                ("spectrum", [Value::Str(f)]) => s.spd(f, &o)?,
                ("spectrum", v) if v.len() >= 2 && v.len() % 2 == 0 => {
                    let n: Vec<f64> = v
                        .iter()
                        .filter_map(|x| if let Value::Num(x) = x { Some(*x) } else { None })
                        .collect();
                    (
                        n.iter().step_by(2).copied().collect(),
                        n.iter().skip(1).step_by(2).copied().collect(),
                    )
                }
                _ => return err(&o, format!("\"{name}\" must be a spectrum, an RGB colour or a number")),
            };
            if table.0.windows(2).any(|w| w[1] <= w[0]) {
                return err(&o, format!("\"{name}\": the wavelengths must increase"));
            }
            let values: Vec<f64> = table.1.iter().map(|x| x.max(min)).collect();
            Ok(format!(
                "{{ wavelengths = {}, values = {} }}",
                arr(&table.0),
                arr(&values)
            ))
        };
        let eta = index(self, &ek, 0.2, 1e-4)?;
        let k = index(self, &kk, 3.9, 0.0)?;
        t.set(&format!("{out}eta"), eta);
        t.set(&format!("{out}k"), k);
        Ok(())
    }

    /// A `.spd` file (wavelength-value pairs), relative to the scene's folder.
    pub(super) fn spd(&mut self, file: &str, o: &Origin) -> R<(Vec<f64>, Vec<f64>)> {
        let path = self.dir.join(file);
        let text = match crate::files::read_regular(&path) {
            Ok(b) if b.len() < 1 << 24 => String::from_utf8_lossy(&b).into_owned(),
            Ok(_) => return err(o, format!("{file}: a spectrum file larger than 16 MiB")),
            Err(e) => {
                return err(
                    o,
                    format!(
                    "cannot read the spectrum {file}: {e} (pbrt's named spectra such as \"metal-Au-eta\" need no file)"
                ),
                )
            }
        };
        let mut n = Vec::new();
        for line in text.lines() {
            let line = line.split('#').next().unwrap_or("");
            for w in line
                .split(|c: char| c.is_whitespace() || c == ',')
                .filter(|w| !w.is_empty())
            {
                match w.parse::<f64>() {
                    Ok(x) if x.is_finite() => n.push(x),
                    _ => {
                        return err(
                            o,
                            format!("{file}: expected numbers (wavelength value pairs), found \"{w}\""),
                        )
                    }
                }
            }
        }
        if n.len() < 2 || n.len() % 2 != 0 {
            return err(
                o,
                format!("{file}: expected wavelength-value pairs, found {} numbers", n.len()),
            );
        }
        let wl: Vec<f64> = n.iter().step_by(2).copied().collect();
        if wl.windows(2).any(|w| w[1] <= w[0]) {
            return err(o, format!("{file}: the wavelengths must increase"));
        }
        Ok((wl, n.iter().skip(1).step_by(2).copied().collect()))
    }

    /// A coating's index as a number (a named glass or spectrum reduced, with a note).
    pub(super) fn plain_eta(&mut self, p: &Ps, name: &str) -> R<f64> {
        let Some(q) = p.get(name) else { return Ok(1.5) };
        Ok(match q.values.as_slice() {
            [Value::Num(x)] if *x > 0.0 => *x,
            [Value::Str(s)] => {
                let n = match s.as_str() {
                    "glass-BK7" => 1.5168,
                    "glass-BAF10" => 1.6700,
                    "glass-SF11" | "glass-F11" => 1.7847,
                    _ => 1.5,
                };
                self.notes.note(
                    q.origin.clone(),
                    format!("a coating's index must be a number in lancer: \"{s}\" is rendered with η = {n}"),
                );
                n
            }
            _ => return err(&q.origin, format!("\"{name}\" needs a positive number")),
        })
    }

    /// The layer between coating and base: `thickness`, `albedo`, `g`, `maxdepth`, `nsamples`.
    pub(super) fn slab(&mut self, p: &Ps, t: &mut Table) -> R<()> {
        t.set("thickness", num(p.float("thickness", 0.01)?));
        t.set("albedo", self.reflectance(p, "albedo", 0.0)?);
        t.set("g", num(p.float("g", 0.0)?));
        t.set("max_depth", int(p.int("maxdepth", 10)?.clamp(1, 1000)));
        t.set("samples", int(p.int("nsamples", 1)?.clamp(1, 256)));
        Ok(())
    }

    /// Writes a material; `None` for pbrt's "interface" (no surface).
    pub(super) fn material(&mut self, name: &str, kind: &str, ps: &[Param], at: &Origin) -> R<Option<String>> {
        let p = Ps::new(ps, format!("the \"{kind}\" material"));
        let mut t = Table::new(at.clone());
        for k in ["displacement", "normalmap"] {
            if let Some(q) = p.get(k) {
                self.notes.note(
                    q.origin.clone(),
                    format!("\"{k}\" is not supported: the surface is rendered unperturbed"),
                );
            }
        }
        match kind {
            "diffuse" | "matte" => {
                t.set("type", string("diffuse"));
                t.set(
                    "reflectance",
                    self.reflectance(
                        &p,
                        if p.list.iter().any(|q| q.name == "Kd") {
                            "Kd"
                        } else {
                            "reflectance"
                        },
                        0.5,
                    )?,
                );
                p.get("sigma");
            }
            "conductor" | "metal" => {
                if let Some((tex, remap)) = self.textured_alpha(&p)? {
                    self.conductor(&p, "", &mut t, at)?;
                    t.set("alpha", tex);
                    t.set("remap_roughness", remap.to_string());
                } else {
                    let alpha = self.alpha(&p, at)?;
                    self.conductor(&p, "", &mut t, at)?;
                    if alpha > 0.0 {
                        t.set("alpha", num(alpha));
                    }
                }
            }
            "dielectric" | "glass" => {
                if let Some((tex, remap)) = self.textured_alpha(&p)? {
                    t.set("type", string("rough_dielectric"));
                    t.set("ior", self.eta(&p, 1.5)?);
                    t.set("alpha", tex);
                    t.set("remap_roughness", remap.to_string());
                } else {
                    let alpha = self.alpha(&p, at)?;
                    let eta = self.eta(&p, 1.5)?;
                    t.set(
                        "type",
                        string(if alpha > 0.0 { "rough_dielectric" } else { "dielectric" }),
                    );
                    t.set("ior", eta);
                    if alpha > 0.0 {
                        t.set("alpha", num(alpha));
                    }
                }
            }
            "thindielectric" => {
                let eta = match p.float("eta", 1.5) {
                    Ok(x) if x > 0.0 => x,
                    _ => {
                        self.notes
                            .note(at.clone(), "a thin dielectric's eta must be a number here: 1.5 is used");
                        1.5
                    }
                };
                t.set("type", string("thin_dielectric"));
                t.set("ior", num(eta));
            }
            "coateddiffuse" => {
                // pbrt-v4's stochastic layered BSDF: lancer's coated_diffuse is the same model.
                let alpha = self.alpha(&p, at)?;
                t.set("type", string("coated_diffuse"));
                t.set("reflectance", self.reflectance(&p, "reflectance", 0.5)?);
                t.set("alpha", num(alpha));
                t.set("ior", num(self.plain_eta(&p, "eta")?));
                self.slab(&p, &mut t)?;
            }
            "plastic" | "substrate" => {
                let alpha = self.alpha(&p, at)?;
                t.set("type", string("plastic"));
                t.set("diffuse", self.reflectance(&p, "Kd", 0.5)?);
                t.set("ior", num(p.float("eta", 1.5).unwrap_or(1.5).max(1.0001)));
                if alpha > 0.0 {
                    t.set("alpha", num(alpha));
                }
                p.get("Ks");
                self.notes.note(
                    at.clone(),
                    format!("pbrt-v3's \"{kind}\" is rendered with lancer's plastic"),
                );
            }
            "coatedconductor" => {
                let remap = p.bool("remaproughness", true)?;
                let rough = |s: &mut Self, name: &str| -> R<f64> {
                    let r = match p.get(name) {
                        Some(q) if q.ty == "texture" => {
                            s.notes.note(
                                q.origin.clone(),
                                format!("a textured \"{name}\" is not supported: 0 is used"),
                            );
                            0.0
                        }
                        Some(q) => match q.values.as_slice() {
                            [Value::Num(x)] => x.max(0.0),
                            _ => return err(&q.origin, format!("\"{name}\" needs one number")),
                        },
                        None => 0.0,
                    };
                    Ok(if remap { r.sqrt() } else { r })
                };
                let interface = rough(self, "interface.roughness")?;
                let base = rough(self, "conductor.roughness")?;
                for k in [
                    "interface.uroughness",
                    "interface.vroughness",
                    "conductor.uroughness",
                    "conductor.vroughness",
                ] {
                    if let Some(q) = p.get(k) {
                        self.notes.note(
                            q.origin.clone(),
                            format!("\"{k}\": anisotropic roughness is not supported and was ignored"),
                        );
                    }
                }
                t.set("type", string("coated_conductor"));
                t.set("alpha", num(interface));
                t.set("ior", num(self.plain_eta(&p, "interface.eta")?));
                self.conductor(&p, "conductor.", &mut t, at)?;
                t.set("conductor_alpha", num(base));
                self.slab(&p, &mut t)?;
            }
            "diffusetransmission" | "translucent" => {
                t.set("type", string("diffuse"));
                t.set("reflectance", self.reflectance(&p, "reflectance", 0.25)?);
                p.get("transmittance");
                self.notes
                    .note(at.clone(), format!("\"{kind}\" is rendered as diffuse reflection only"));
            }
            "mix" => {
                let names = match p.get("materials").map(|q| q.values.as_slice()) {
                    Some([Value::Str(a), Value::Str(b)]) => [a.clone(), b.clone()],
                    _ => return err(at, "a mix material needs \"string materials\" [ \"a\" \"b\" ]"),
                };
                let mut ln = Vec::new();
                for n in &names {
                    match self.named_materials.get(n) {
                        Some(m) if !m.is_empty() => ln.push(string(m)),
                        _ => return err(at, format!("mix: no material named \"{n}\"")),
                    }
                }
                let amount = match p.get("amount") {
                    Some(q) if q.ty == "texture" => self.amount_texture(q, "mix amount")?,
                    Some(q) => match q.values.as_slice() {
                        [Value::Num(x)] => num(x.clamp(0.0, 1.0)),
                        _ => num(0.5),
                    },
                    None => num(0.5),
                };
                t.set("type", string("blend"));
                t.set("materials", format!("[{}]", ln.join(", ")));
                t.set("weight", amount);
            }
            "interface" | "" | "none" => {
                p.finish(self);
                return Ok(None);
            }
            k => {
                for q in ps {
                    q.used.set(true);
                }
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" material is not supported: a diffuse grey (0.5) is used"),
                );
                t.set("type", string("diffuse"));
                t.set("reflectance", num(0.5));
            }
        }
        p.finish(self);
        self.out.materials.push((name.to_string(), t));
        Ok(Some(name.to_string()))
    }
}

/// A tabulated spectrum at wavelength `l` (linear in between, clamped at the ends).
fn sample(wl: &[f64], v: &[f64], l: f64) -> f64 {
    match wl.iter().position(|&w| w >= l) {
        None => *v.last().unwrap_or(&0.0),
        Some(0) => v[0],
        Some(i) => {
            let t = (l - wl[i - 1]) / (wl[i] - wl[i - 1]);
            v[i - 1] + t * (v[i] - v[i - 1])
        }
    }
}
