//! pbrt-v4 plugins → lancer tables: camera, film, sampler, integrator, pixel filter,
//! materials, textures, lights and shapes.

use super::lexer::{Param, Value};
use super::{err, GraphicsState, Parser, R};
use crate::mesh::TriangleMesh;
use crate::scene::import::relative_to;
use crate::scene::import::toml_out::{arr, int, matrix_step, num, string, Origin, Table};
use crate::scene::import::xform::M4;

/// Reading a directive's parameters by name; what is never read is noted as ignored.
struct Ps<'a> {
    list: &'a [Param],
    what: String,
}

impl<'a> Ps<'a> {
    fn new(list: &'a [Param], what: impl Into<String>) -> Self {
        Self {
            list,
            what: what.into(),
        }
    }

    fn get(&self, name: &str) -> Option<&'a Param> {
        self.list.iter().find(|p| p.name == name).inspect(|p| p.used.set(true))
    }

    fn nums(&self, name: &str) -> Option<(Vec<f64>, &'a Param)> {
        let p = self.get(name)?;
        let v: Vec<f64> = p
            .values
            .iter()
            .filter_map(|v| match v {
                Value::Num(x) => Some(*x),
                _ => None,
            })
            .collect();
        (v.len() == p.values.len()).then_some((v, p))
    }

    fn float(&self, name: &str, default: f64) -> R<f64> {
        match self.get(name) {
            None => Ok(default),
            Some(p) => match p.values.as_slice() {
                [Value::Num(x)] => Ok(*x),
                _ => err(&p.origin, format!("\"{name}\" needs one number")),
            },
        }
    }

    fn int(&self, name: &str, default: i64) -> R<i64> {
        self.float(name, default as f64).map(|x| x as i64)
    }

    fn bool(&self, name: &str, default: bool) -> R<bool> {
        match self.get(name) {
            None => Ok(default),
            Some(p) => match p.values.as_slice() {
                [Value::Bool(b)] => Ok(*b),
                _ => err(&p.origin, format!("\"{name}\" needs true or false")),
            },
        }
    }

    fn string(&self, name: &str) -> R<Option<(String, &'a Param)>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.values.as_slice() {
                [Value::Str(s)] => Ok(Some((s.clone(), p))),
                _ => err(&p.origin, format!("\"{name}\" needs one string")),
            },
        }
    }

    fn finish(&self, parser: &mut Parser) {
        for p in self.list {
            if !p.used.get() {
                parser.notes.note(
                    p.origin.clone(),
                    format!(
                        "\"{} {}\" of {} is not used by lancer and was ignored",
                        p.ty, p.name, self.what
                    ),
                );
            }
        }
    }
}

/// A colour-like parameter's value.
enum Col {
    /// Linear RGB.
    Rgb([f64; 3]),
    /// A TOML texture table, or a colour, from a named texture.
    Texture(String),
    /// A TOML emission spectrum table.
    Spectrum(String),
}

impl Parser<'_> {
    // ------------------------------------------------------------ camera, film, sampler, integrator

    pub(super) fn write_camera(&mut self, kind: &str, ps: &[Param], world_from_camera: &M4, at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("Camera \"{kind}\""));
        let mut t = Table::new(at.clone());
        let lens = p.float("lensradius", 0.0)?;
        let focus = p.float("focaldistance", 1e6)?;
        match kind {
            "perspective" => {}
            k => self.notes.note(
                at.clone(),
                format!("the \"{k}\" camera is rendered as a perspective camera"),
            ),
        }
        if lens > 0.0 {
            t.set("type", string("thin_lens"));
        } else {
            t.set("type", string("perspective"));
        }
        let fov = p.float("fov", 90.0)?;
        if !(fov > 0.0 && fov < 180.0) {
            return err(at, format!("fov {fov}: expected 0 < fov < 180 degrees"));
        }
        t.set("fov", num(fov));
        t.set("fov_axis", string("smaller"));
        // pbrt's camera space has +x to the image's right; lancer's (Mitsuba's) to the left.
        let m = world_from_camera.mul(&M4::scale([-1.0, 1.0, 1.0]));
        t.set("to_world", matrix_step(&m.0));
        if lens > 0.0 {
            t.set("aperture_radius", num(lens));
            t.set("focus_distance", num(focus));
        }
        if let Some(sw) = p.get("screenwindow") {
            self.notes
                .note(sw.origin.clone(), "screenwindow is not supported: the image is centred");
        }
        for k in [
            "frameaspectratio",
            "shutteropen",
            "shutterclose",
            "lensfile",
            "aperturediameter",
            "focusdistance",
        ] {
            if let Some(x) = p.get(k) {
                self.notes
                    .note(x.origin.clone(), format!("\"{k}\" is not supported and was ignored"));
            }
        }
        p.finish(self);
        self.out.camera = Some(t);
        Ok(())
    }

    pub(super) fn film(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("Film \"{kind}\""));
        if !matches!(kind, "rgb" | "gbuffer" | "spectral" | "image") {
            self.notes
                .note(at.clone(), format!("the \"{kind}\" film is read as an RGB film"));
        }
        let mut t = self.out.film.take().unwrap_or_else(|| Table::new(at.clone()));
        t.origin = at.clone();
        let w = p.int("xresolution", 1280)?;
        let h = p.int("yresolution", 720)?;
        if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
            return err(
                at,
                format!("a film of {w} × {h} pixels: lancer takes 1 to 16384 per side"),
            );
        }
        t.set("width", int(w));
        t.set("height", int(h));
        if !t.has("filter") {
            t.set("filter", string("gaussian"));
        }
        if !t.has("spp") {
            t.set("spp", int(16));
        }
        p.get("filename");
        for k in [
            "cropwindow",
            "pixelbounds",
            "iso",
            "exposuretime",
            "whitebalance",
            "sensor",
            "diagonal",
            "maxcomponentvalue",
        ] {
            if let Some(x) = p.get(k) {
                self.notes
                    .note(x.origin.clone(), format!("\"{k}\" is not supported and was ignored"));
            }
        }
        for k in ["savefp16", "writefp16"] {
            p.get(k);
        }
        p.finish(self);
        self.out.film = Some(t);
        Ok(())
    }

    fn film_table(&mut self, at: &Origin) -> Table {
        self.out.film.take().unwrap_or_else(|| {
            let mut t = Table::new(at.clone());
            t.set("width", int(1280));
            t.set("height", int(720));
            t.set("filter", string("gaussian"));
            t.set("spp", int(16));
            t
        })
    }

    pub(super) fn sampler(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("Sampler \"{kind}\""));
        let (ty, spp) = match kind {
            "independent" => ("independent", p.int("pixelsamples", 16)?),
            "stratified" => {
                let (x, y) = (p.int("xsamples", 4)?, p.int("ysamples", 4)?);
                p.get("jitter");
                ("stratified", x * y)
            }
            "zsobol" | "sobol" | "paddedsobol" | "halton" | "pmj02bn" | "lowdiscrepancy" | "02sequence"
            | "maxmindist" => ("sobol", p.int("pixelsamples", 16)?),
            k => {
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" sampler is replaced by lancer's Sobol sampler"),
                );
                ("sobol", p.int("pixelsamples", 16)?)
            }
        };
        p.get("randomization");
        p.get("seed");
        if !(1..=1 << 20).contains(&spp) {
            return err(at, format!("{spp} samples per pixel: lancer takes 1 to 2^20"));
        }
        let mut f = self.film_table(at);
        f.set("spp", int(spp));
        self.out.film = Some(f);
        let mut t = Table::new(at.clone());
        t.set("type", string(ty));
        self.out.sampler = Some(t);
        p.finish(self);
        Ok(())
    }

    pub(super) fn filter(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("PixelFilter \"{kind}\""));
        let f = match kind {
            "box" => {
                let r = p.nums("radius").map(|(v, _)| v);
                if r.as_ref().is_some_and(|r| r.iter().any(|&x| x != 0.5)) {
                    self.notes.note(
                        at.clone(),
                        "a box filter of radius other than 0.5 is rendered with lancer's pixel box",
                    );
                }
                "box"
            }
            "gaussian" => {
                let sigma = p.float("sigma", 0.5)?;
                let r = p.nums("radius").map(|(v, _)| v);
                if sigma != 0.5 || r.as_ref().is_some_and(|r| r.iter().any(|&x| x != 1.5)) {
                    self.notes.note(
                        at.clone(),
                        "lancer's Gaussian has σ = 0.5 and radius 1.5 (pbrt's default); other values are approximated",
                    );
                }
                "gaussian"
            }
            "triangle" => {
                self.notes.note(
                    at.clone(),
                    "the triangle filter is rendered with lancer's tent of radius 1 (pbrt-v4's default radius is 2)",
                );
                p.get("radius");
                "tent"
            }
            k => {
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" filter is approximated by lancer's Gaussian"),
                );
                for q in ps {
                    q.used.set(true);
                }
                "gaussian"
            }
        };
        let mut t = self.film_table(at);
        t.set("filter", string(f));
        self.out.film = Some(t);
        p.finish(self);
        Ok(())
    }

    pub(super) fn integrator(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("Integrator \"{kind}\""));
        let mut t = Table::new(at.clone());
        let depth = p.int("maxdepth", 5)?.clamp(0, 1000);
        match kind {
            "path" | "volpath" | "simplepath" | "randomwalk" | "simplevolpath" => {
                if kind != "path" {
                    self.notes.note(
                        at.clone(),
                        format!("\"{kind}\" is rendered by lancer's path tracer (no participating media)"),
                    );
                }
                t.set("type", string("path"));
                t.set("max_depth", int(depth));
                for k in ["regularize", "lightsampler"] {
                    if let Some(x) = p.get(k) {
                        self.notes
                            .note(x.origin.clone(), format!("\"{k}\" is not supported and was ignored"));
                    }
                }
            }
            "bdpt" | "lightpath" => {
                if kind != "bdpt" {
                    self.notes
                        .note(at.clone(), "light tracing alone is rendered by lancer's BDPT");
                }
                t.set("type", string("bdpt"));
                t.set("max_depth", int(depth.max(1)));
                for k in ["visualizestrategies", "visualizeweights", "regularize"] {
                    p.get(k);
                }
            }
            "mlt" => {
                t.set("type", string("mlt"));
                t.set("max_depth", int(depth.max(1)));
                t.set(
                    "bootstrap_samples",
                    int(p.int("bootstrapsamples", 100_000)?.clamp(1, 100_000_000)),
                );
                t.set("chains", int(p.int("chains", 1000)?.clamp(1, 1_000_000)));
                t.set("large_step_probability", num(p.float("largestepprobability", 0.3)?));
                t.set("sigma", num(p.float("sigma", 0.01)?));
                let mpp = p.int("mutationsperpixel", 100)?.clamp(1, 1 << 20);
                let mut f = self.film_table(at);
                f.set("spp", int(mpp));
                self.out.film = Some(f);
                p.get("regularize");
            }
            "sppm" => {
                t.set("type", string("sppm"));
                t.set("max_depth", int(depth.max(1)));
                let photons = p.int("photonsperiteration", -1)?;
                if photons > 0 {
                    t.set("photons", int(photons.min(10_000_000)));
                }
                t.set("initial_radius", num(p.float("radius", 1.0)?));
                let iterations = p.int("iterations", p.int("numiterations", 64)?)?.clamp(1, 1 << 20);
                let mut f = self.film_table(at);
                f.set("spp", int(iterations));
                self.out.film = Some(f);
                p.get("seed");
            }
            "ambientocclusion" => {
                t.set("type", string("ao"));
                if let Some(d) = p.get("maxdistance") {
                    if let [Value::Num(x)] = d.values.as_slice() {
                        t.set("max_distance", num(*x));
                    }
                }
                if let Some(c) = p.get("cossample") {
                    self.notes
                        .note(c.origin.clone(), "lancer's ambient occlusion is cosine-sampled");
                }
            }
            "whitted" => {
                t.set("type", string("whitted"));
                t.set("max_depth", int(depth));
            }
            k => {
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" integrator is not supported; lancer's path tracer renders the image"),
                );
                t.set("type", string("path"));
                for q in ps {
                    q.used.set(true);
                }
            }
        }
        p.finish(self);
        self.out.integrator = Some(t);
        Ok(())
    }

    // ------------------------------------------------------------ colours, textures

    /// A spectrum parameter: `rgb`, `blackbody`, `spectrum` (named or pairs), `float`, or a
    /// `texture` name.
    fn colour(&mut self, p: &Ps, name: &str, emission: bool) -> R<Option<Col>> {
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
                        let mean = vals.iter().sum::<f64>() / vals.len() as f64;
                        self.notes
                            .note(o, format!("a tabulated reflectance is rendered as its mean, {mean:.4}"));
                        Col::Rgb([mean; 3])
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
                    None => return err(&o, format!("no texture named \"{t}\" (Texture must come first)")),
                }
            }
            t => return err(&o, format!("\"{name}\" cannot be a {t}")),
        }))
    }

    fn named_spectrum(&mut self, s: &str, emission: bool, o: &Origin) -> R<Col> {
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

    fn reflectance(&mut self, p: &Ps, name: &str, default: f64) -> R<String> {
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

    fn emission(&mut self, p: &Ps, name: &str, scale: f64) -> R<String> {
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

    pub(super) fn texture(&mut self, name: &str, ty: &str, class: &str, ps: &[Param], at: &Origin) -> R<String> {
        let p = Ps::new(ps, format!("Texture \"{name}\""));
        if ty == "float" {
            for q in ps {
                q.used.set(true);
            }
            self.notes.note(
                at.clone(),
                format!("float textures (\"{name}\") are not supported: 0.5 is used where it is referenced"),
            );
            return Ok(num(0.5));
        }
        let v = match class {
            "imagemap" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(at, "an imagemap needs a \"string filename\"");
                };
                for k in ["uscale", "vscale", "udelta", "vdelta"] {
                    let d = if k.ends_with("scale") { 1.0 } else { 0.0 };
                    if p.float(k, d)? != d {
                        self.notes.note(
                            at.clone(),
                            format!("\"{k}\" on an imagemap is not supported and was ignored"),
                        );
                    }
                }
                for k in ["filter", "wrap", "maxanisotropy", "encoding", "mapping"] {
                    p.get(k);
                }
                if p.bool("invert", false)? {
                    self.notes
                        .note(at.clone(), "\"invert\" on an imagemap is not supported and was ignored");
                }
                if p.float("scale", 1.0)? != 1.0 {
                    self.notes
                        .note(at.clone(), "\"scale\" on an imagemap is not supported and was ignored");
                }
                let file = relative_to(&self.dir, &file, self.base.as_deref());
                format!("{{ type = \"bitmap\", file = {} }}", string(&file))
            }
            "checkerboard" => {
                let c1 = self.plain(&p, "tex1", 1.0)?;
                let c2 = self.plain(&p, "tex2", 0.0)?;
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
                p.get("mapping");
                format!(
                    "{{ type = \"checkerboard\", color0 = {}, color1 = {}, scale = {} }}",
                    arr(&c1.map(|x| x.clamp(0.0, 1.0))),
                    arr(&c2.map(|x| x.clamp(0.0, 1.0))),
                    num(us.abs())
                )
            }
            "constant" => arr(&self.plain(&p, "value", 1.0)?.map(|x| x.clamp(0.0, 1.0))),
            "scale" => {
                let s = self.plain(&p, "scale", 1.0)?;
                match self.colour(&p, "tex", false)? {
                    Some(Col::Rgb(c)) => arr(&[c[0] * s[0], c[1] * s[1], c[2] * s[2]].map(|x| x.clamp(0.0, 1.0))),
                    Some(Col::Texture(t)) => {
                        if s != [1.0; 3] {
                            self.notes.note(at.clone(), "a scaled texture is rendered unscaled");
                        }
                        t
                    }
                    _ => arr(&s.map(|x| x.clamp(0.0, 1.0))),
                }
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

    fn plain(&mut self, p: &Ps, name: &str, default: f64) -> R<[f64; 3]> {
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

    // ------------------------------------------------------------ materials

    /// GGX α from "roughness" (or u/v), remapped as pbrt-v4 does (α = √r) unless
    /// "remaproughness" is false.
    fn alpha(&mut self, p: &Ps, at: &Origin) -> R<f64> {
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

    fn eta(&mut self, p: &Ps, default: f64) -> R<String> {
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
    /// presets), RGB values, or `.spd` files (sampled at 630, 532 and 465 nm, with a note);
    /// `PREFIXreflectance` is approximated by silver. pbrt-v4's default is copper.
    fn conductor(&mut self, p: &Ps, prefix: &str, t: &mut Table, at: &Origin) -> R<()> {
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
            self.notes
                .note(at.clone(), "a conductor given by its reflectance is rendered as silver");
            p.get(&rk);
            t.set(&format!("{out}preset"), string("Ag"));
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
        let rgb = |s: &mut Self, name: &str, default: f64| -> R<[f64; 3]> {
            let Some(q) = p.get(name) else { return Ok([default; 3]) };
            let o = q.origin.clone();
            let table = match (q.ty.as_str(), q.values.as_slice()) {
                ("rgb", v) => return Ok([0, 1, 2].map(|i| if let Value::Num(x) = v[i] { x } else { default })),
                ("float", [Value::Num(x)]) => return Ok([*x; 3]),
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
            s.notes.note(
                o,
                format!("the spectrum \"{name}\" is reduced to RGB (its values at 630, 532 and 465 nm)"),
            );
            Ok([630.0, 532.0, 465.0].map(|l| sample(&table.0, &table.1, l)))
        };
        let eta = rgb(self, &ek, 0.2)?;
        let k = rgb(self, &kk, 3.9)?;
        t.set(&format!("{out}eta"), arr(&eta.map(|x| x.max(1e-4))));
        t.set(&format!("{out}k"), arr(&k.map(|x| x.max(0.0))));
        Ok(())
    }

    /// A `.spd` file (wavelength-value pairs), relative to the scene's folder.
    fn spd(&mut self, file: &str, o: &Origin) -> R<(Vec<f64>, Vec<f64>)> {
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
    fn plain_eta(&mut self, p: &Ps, name: &str) -> R<f64> {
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
    fn slab(&mut self, p: &Ps, t: &mut Table) -> R<()> {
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
                let alpha = self.alpha(&p, at)?;
                self.conductor(&p, "", &mut t, at)?;
                if alpha > 0.0 {
                    t.set("alpha", num(alpha));
                }
            }
            "dielectric" | "glass" => {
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
                    Some(q) if q.ty == "texture" => {
                        self.notes
                            .note(q.origin.clone(), "a textured mix amount is not supported: 0.5 is used");
                        0.5
                    }
                    Some(q) => match q.values.as_slice() {
                        [Value::Num(x)] => x.clamp(0.0, 1.0),
                        _ => 0.5,
                    },
                    None => 0.5,
                };
                t.set("type", string("blend"));
                t.set("materials", format!("[{}]", ln.join(", ")));
                t.set("weight", num(amount));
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

    // ------------------------------------------------------------ lights

    pub(super) fn light(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("LightSource \"{kind}\""));
        let mut t = Table::new(at.clone());
        let scale = p.float("scale", 1.0)?;
        let m = self.gs.ctm;
        let pt = |p: &Ps, k: &str, d: [f64; 3]| -> [f64; 3] {
            p.nums(k)
                .filter(|(v, _)| v.len() == 3)
                .map_or(d, |(v, _)| [v[0], v[1], v[2]])
        };
        match kind {
            "point" => {
                if let Some(q) = p.get("power") {
                    self.notes.note(
                        q.origin.clone(),
                        "\"power\" is not supported: the intensity I × scale is used",
                    );
                }
                t.set("type", string("point"));
                t.set("position", arr(&m.point(pt(&p, "from", [0.0; 3]))));
                t.set("intensity", self.emission(&p, "I", scale)?);
            }
            "spot" => {
                if let Some(q) = p.get("power") {
                    self.notes.note(
                        q.origin.clone(),
                        "\"power\" is not supported: the intensity I × scale is used",
                    );
                }
                let from = pt(&p, "from", [0.0; 3]);
                let to = pt(&p, "to", [0.0, 0.0, 1.0]);
                let cone = p.float("coneangle", 30.0)?;
                let delta = p.float("conedelta", 5.0)?;
                t.set("type", string("spot"));
                t.set("position", arr(&m.point(from)));
                t.set("direction", arr(&m.vector(crate::scene::import::xform::sub(to, from))));
                t.set("intensity", self.emission(&p, "I", scale)?);
                t.set("cutoff_angle", num(cone.clamp(1e-3, 179.0)));
                t.set("falloff_start", num((cone - delta).clamp(0.0, cone.clamp(1e-3, 179.0))));
            }
            "distant" => {
                if let Some(q) = p.get("illuminance") {
                    self.notes
                        .note(q.origin.clone(), "\"illuminance\" is not supported: L × scale is used");
                }
                let from = pt(&p, "from", [0.0; 3]);
                let to = pt(&p, "to", [0.0, 0.0, 1.0]);
                t.set("type", string("directional"));
                t.set("direction", arr(&m.vector(crate::scene::import::xform::sub(to, from))));
                t.set("irradiance", self.emission(&p, "L", scale)?);
            }
            "infinite" => {
                if let Some(q) = p.get("illuminance") {
                    self.notes
                        .note(q.origin.clone(), "\"illuminance\" is not supported: L × scale is used");
                }
                if let Some((file, q)) = p.string("filename")? {
                    let o = q.origin.clone();
                    let full = self.dir.join(&file);
                    let square = crate::image::Image::load(&full)
                        .map(|i| i.width == i.height)
                        .unwrap_or(false);
                    if square {
                        self.notes.note(
                            o,
                            "pbrt-v4's equal-area (square) environment maps are not supported: the light was skipped",
                        );
                        p.finish(self);
                        return Ok(());
                    }
                    // A latitude-longitude map with +z up (pbrt-v3): lancer's maps have +y up.
                    self.notes.note(o, "a latitude-longitude environment map: its orientation is converted from +z up, check the result");
                    t.set("type", string("envmap"));
                    t.set("file", string(&relative_to(&self.dir, &file, self.base.as_deref())));
                    t.set("scale", num(scale));
                    let z_up = M4::rotate([1.0, 0.0, 0.0], -90.0).expect("axis");
                    t.set("to_world", matrix_step(&m.mul(&z_up).0));
                    p.get("L");
                } else {
                    t.set("type", string("constant"));
                    t.set("radiance", self.emission(&p, "L", scale)?);
                }
                p.get("portal");
            }
            k => {
                for q in ps {
                    q.used.set(true);
                }
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" light is not supported and was skipped"),
                );
                return Ok(());
            }
        }
        p.finish(self);
        self.out.lights.push(t);
        Ok(())
    }

    pub(super) fn area_light(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<Option<(String, bool, Origin)>> {
        let p = Ps::new(ps, format!("AreaLightSource \"{kind}\""));
        if kind != "diffuse" {
            for q in ps {
                q.used.set(true);
            }
            self.notes.note(
                at.clone(),
                format!("the \"{kind}\" area light is not supported and was skipped"),
            );
            return Ok(None);
        }
        let scale = p.float("scale", 1.0)?;
        let two = p.bool("twosided", false)?;
        for k in ["power", "filename"] {
            if let Some(q) = p.get(k) {
                self.notes.note(
                    q.origin.clone(),
                    format!("\"{k}\" on an area light is not supported and was ignored"),
                );
            }
        }
        let e = self.emission(&p, "L", scale)?;
        p.finish(self);
        Ok(Some((e, two, at.clone())))
    }

    // ------------------------------------------------------------ shapes

    /// A shape under graphics state `gs`; `instanced` is the shape's definition inside an
    /// object (its inline mesh is then written once and shared).
    pub(super) fn shape(
        &mut self,
        kind: &str,
        ps: &[Param],
        gs: &GraphicsState,
        at: &Origin,
        instanced: Option<&Origin>,
    ) -> R<()> {
        let p = Ps::new(ps, format!("Shape \"{kind}\""));
        let mut t = Table::new(at.clone());
        let m = gs.ctm;
        if !m.is_finite() || m.inverse().is_none() {
            return err(at, "the shape's transform is singular or not finite");
        }
        let flip = gs.reverse ^ (m.det3() < 0.0);
        let mut to_world = matrix_step(&m.0);
        match kind {
            "sphere" => {
                t.set("type", string("sphere"));
                t.set("radius", num(p.float("radius", 1.0)?));
                let r = p.float("radius", 1.0)?;
                if p.float("zmin", -r)? > -r || p.float("zmax", r)? < r || p.float("phimax", 360.0)? < 360.0 {
                    self.notes
                        .note(at.clone(), "partial spheres (zmin, zmax, phimax) are rendered whole");
                }
            }
            "disk" => {
                t.set("type", string("disk"));
                let h = p.float("height", 0.0)?;
                t.set("radius", num(p.float("radius", 1.0)?));
                let inner = p.float("innerradius", 0.0)?;
                if inner > 0.0 {
                    t.set("inner_radius", num(inner));
                }
                let phi = p.float("phimax", 360.0)?;
                if phi < 360.0 {
                    t.set("phi_max", num(phi));
                }
                // ReverseOrientation turns the disk's normal (and so its emission) to −z: a
                // mirror in z leaves the disk where it is and does exactly that.
                let flip_z = if gs.reverse {
                    M4::scale([1.0, 1.0, -1.0])
                } else {
                    M4::ID
                };
                if h != 0.0 || gs.reverse {
                    to_world = matrix_step(&m.mul(&M4::translate([0.0, 0.0, h])).mul(&flip_z).0);
                }
            }
            "cylinder" => {
                t.set("type", string("cylinder"));
                t.set("radius", num(p.float("radius", 1.0)?));
                // pbrt orders zmin and zmax itself.
                let (z0, z1) = (p.float("zmin", -1.0)?, p.float("zmax", 1.0)?);
                t.set("p0", arr(&[0.0, 0.0, z0.min(z1)]));
                t.set("p1", arr(&[0.0, 0.0, z0.max(z1)]));
                let phi = p.float("phimax", 360.0)?;
                if phi < 360.0 {
                    t.set("phi_max", num(phi));
                }
            }
            "trianglemesh" | "bilinearmesh" | "loopsubdiv" => {
                // The same definition (an object's shape, or a file included twice) shares
                // one mesh.
                let def = instanced.unwrap_or(at);
                let key = Some((self.sources[def.source].path.clone(), def.span.start, flip));
                let name = match key.as_ref().and_then(|k| self.instanced_meshes.get(k).cloned()) {
                    Some((n, smooth)) => {
                        for q in ps {
                            q.used.set(true);
                        }
                        if smooth {
                            t.set("smooth", "true".to_string());
                        }
                        n
                    }
                    None => {
                        let mesh = self.inline_mesh(kind, &p, at, flip)?;
                        let smooth = !mesh.normals.is_empty() || kind == "loopsubdiv";
                        let n = self.unique(&format!("mesh_{}.ply", self.meshes.len() + 1));
                        self.meshes.push((n.clone(), mesh));
                        if let Some(k) = key {
                            self.instanced_meshes.insert(k, (n.clone(), smooth));
                        }
                        if smooth {
                            t.set("smooth", "true".to_string());
                        }
                        n
                    }
                };
                t.set("type", string("mesh"));
                t.set("file", string(&name));
                if kind == "loopsubdiv" {
                    let levels = p.int("levels", 3)?;
                    if !(0..=10).contains(&levels) {
                        return err(
                            at,
                            format!("\"integer levels\" {levels}: lancer subdivides 0 to 10 levels"),
                        );
                    }
                    t.set("subdivision", int(levels));
                }
            }
            "plymesh" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(at, "a plymesh needs a \"string filename\"");
                };
                t.set("type", string("mesh"));
                let full = self.dir.join(&file);
                t.set("file", string(&relative_to(&self.dir, &file, self.base.as_deref())));
                if ply_has_normals(&full) {
                    t.set("smooth", "true".to_string());
                }
                if let Some(q) = p.get("displacement") {
                    self.notes
                        .note(q.origin.clone(), "displacement is not supported and was ignored");
                }
                p.get("edgelength");
                if flip && gs.area_light.is_some() {
                    self.notes.note(
                        at.clone(),
                        "this emitting plymesh is mirrored or reversed: lancer makes it emit from both sides",
                    );
                }
            }
            k => {
                for q in ps {
                    q.used.set(true);
                }
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" shape is not supported and was skipped"),
                );
                return Ok(());
            }
        }
        if let Some(q) = p.get("alpha") {
            self.notes.note(
                q.origin.clone(),
                "alpha (opacity) masks are not supported yet: the shape is opaque",
            );
        }
        if let Some(mname) = &gs.material {
            t.set("material", string(mname));
        }
        if let Some((e, two, _)) = &gs.area_light {
            t.set("emission", e.clone());
            let mirrored_file = kind == "plymesh" && flip;
            let analytic_flip = matches!(kind, "sphere" | "cylinder") && gs.reverse;
            if *two || mirrored_file || analytic_flip {
                t.set("two_sided", "true".to_string());
                if analytic_flip && !*two {
                    self.notes.note(
                        at.clone(),
                        "ReverseOrientation on an emitting analytic shape: lancer makes it emit from both sides",
                    );
                }
            }
        }
        t.set("to_world", to_world);
        p.finish(self);
        self.out.shapes.push(t);
        Ok(())
    }

    /// The mesh of a `trianglemesh` (or a `bilinearmesh`, cut into two triangles per patch;
    /// or a `loopsubdiv`'s control mesh), with its winding reversed when `flip`.
    fn inline_mesh(&mut self, kind: &str, p: &Ps, at: &Origin, flip: bool) -> R<TriangleMesh> {
        let Some((pos, pq)) = p.nums("P") else {
            return err(at, format!("a {kind} needs \"point3 P\""));
        };
        if pos.len() % 3 != 0 || pos.is_empty() {
            return err(&pq.origin, "\"point3 P\" needs triples of numbers");
        }
        let nv = pos.len() / 3;
        if nv as u64 > crate::mesh::MAX_VERTICES {
            return err(&pq.origin, "too many vertices");
        }
        let per = if kind == "bilinearmesh" { 4 } else { 3 };
        let idx: Vec<f64> = match p.nums("indices") {
            Some((v, _)) => v,
            None if nv == per => (0..per).map(|i| i as f64).collect(),
            None => return err(at, format!("a {kind} with {nv} vertices needs \"integer indices\"")),
        };
        if !idx.len().is_multiple_of(per) {
            return err(
                at,
                format!(
                    "\"integer indices\" of a {kind} must come in groups of {per}, found {}",
                    idx.len()
                ),
            );
        }
        let mut mesh = TriangleMesh {
            positions: pos.chunks(3).map(|c| [c[0] as f32, c[1] as f32, c[2] as f32]).collect(),
            ..Default::default()
        };
        for &i in &idx {
            if i < 0.0 || i as usize >= nv {
                return err(
                    at,
                    format!("vertex index {i} out of range (the {kind} has {nv} vertices)"),
                );
            }
        }
        let ix: Vec<u32> = idx.iter().map(|&i| i as u32).collect();
        if per == 4 {
            // pbrt's bilinear patch (p00, p10, p01, p11) as two triangles.
            for q in ix.chunks(4) {
                mesh.indices.push([q[0], q[1], q[3]]);
                mesh.indices.push([q[0], q[3], q[2]]);
            }
            self.notes.note(
                at.clone(),
                "bilinear patches are rendered as two triangles each (exact for flat patches)",
            );
        } else {
            mesh.indices = ix.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        }
        if kind == "loopsubdiv" {
            // Subdivided while loading, by the mesh's `subdivision` key (set by the caller).
        } else {
            if let Some((n, q)) = p.nums("N") {
                if n.len() != pos.len() {
                    return err(
                        &q.origin,
                        format!(
                            "\"normal N\" has {} values, expected {} (one normal per vertex)",
                            n.len(),
                            pos.len()
                        ),
                    );
                }
                mesh.normals = n
                    .chunks(3)
                    .map(|c| {
                        let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                        if l > 0.0 {
                            [(c[0] / l) as f32, (c[1] / l) as f32, (c[2] / l) as f32]
                        } else {
                            [0.0, 0.0, 1.0]
                        }
                    })
                    .collect();
            }
            let uv = p.nums("uv").or_else(|| p.nums("st"));
            if let Some((uv, q)) = uv {
                if uv.len() != nv * 2 {
                    return err(
                        &q.origin,
                        format!("\"point2 uv\" has {} values, expected {}", uv.len(), nv * 2),
                    );
                }
                mesh.uvs = uv.chunks(2).map(|c| [c[0] as f32, c[1] as f32]).collect();
            }
        }
        for k in ["S", "faceIndices", "emissionfilename"] {
            p.get(k);
        }
        if flip && mesh.normals.is_empty() {
            for tri in &mut mesh.indices {
                tri.swap(1, 2);
            }
        } else if !mesh.normals.is_empty() {
            // pbrt orients a triangle's geometric normal by its shading normals.
            for tri in &mut mesh.indices {
                let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
                let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let n = [
                    e1[1] * e2[2] - e1[2] * e2[1],
                    e1[2] * e2[0] - e1[0] * e2[2],
                    e1[0] * e2[1] - e1[1] * e2[0],
                ];
                let ns = tri.map(|i| mesh.normals[i as usize]);
                let s: f32 = ns.iter().map(|m| m[0] * n[0] + m[1] * n[1] + m[2] * n[2]).sum();
                if s < 0.0 {
                    tri.swap(1, 2);
                }
            }
        }
        mesh.validate_as(&format!("the {kind} at {}", at.span.start))
            .map_err(|e| super::Err {
                origin: at.clone(),
                message: e.to_string(),
            })?;
        if mesh.indices.is_empty() {
            return err(at, format!("the {kind} has no non-degenerate triangles"));
        }
        Ok(mesh)
    }
}

/// Whether a PLY file's header declares vertex normals (pbrt shades with them when present).
fn ply_has_normals(path: &std::path::Path) -> bool {
    use std::io::Read;
    let Ok(f) = crate::files::open_regular(path) else {
        return false;
    };
    let mut head = Vec::new();
    let _ = f.take(1 << 16).read_to_end(&mut head);
    let text = String::from_utf8_lossy(&head);
    let header = text.split("end_header").next().unwrap_or("");
    header.lines().any(|l| {
        let w: Vec<&str> = l.split_whitespace().collect();
        w.first() == Some(&"property") && w.last() == Some(&"nx")
    })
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
