//! pbrt's Camera, Film, Sampler, PixelFilter and Integrator → lancer tables.

use super::lexer::{Param, Value};
use super::params::Ps;
use super::{err, Parser, R};
use crate::scene::import::toml_out::{int, matrix_step, num, string, Origin, Table};
use crate::scene::import::xform::M4;

impl Parser<'_> {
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
        if let Some((v, sw)) = p.nums("screenwindow") {
            // pbrt's default window spans [−a, a] × [−1, 1] (a = width/height ≥ 1; else
            // [−1, 1] × [−1/a, 1/a]), the fov across its shorter side. A centred window s times
            // as large is the same image at tan(fov′/2) = s·tan(fov/2).
            let (w, h) = self.film_size();
            let aspect = w / h;
            let (dx, dy) = if aspect > 1.0 {
                (aspect, 1.0)
            } else {
                (1.0, 1.0 / aspect)
            };
            let zoom = match v.as_slice() {
                [x0, x1, y0, y1] if x0 + x1 == 0.0 && y0 + y1 == 0.0 && *x1 > 0.0 => {
                    let (sx, sy) = (x1 / dx, y1 / dy);
                    ((sx - sy).abs() <= 1e-9 * sx).then_some(sx)
                }
                _ => None,
            };
            match zoom {
                Some(1.0) => {}
                Some(s) if (2.0 * (s * (fov.to_radians() / 2.0).tan()).atan()).to_degrees() < 179.0 => {
                    let wide = (2.0 * (s * (fov.to_radians() / 2.0).tan()).atan()).to_degrees();
                    t.set("fov", num(wide));
                }
                _ => self.notes.note(
                    sw.origin.clone(),
                    "an off-centre or stretched screenwindow is not supported: the default window is used",
                ),
            }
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

    /// The film's width and height as far as the scene has said (pbrt's default 1280 × 720).
    fn film_size(&self) -> (f64, f64) {
        let get = |k: &str, d: f64| {
            self.out
                .film
                .as_ref()
                .and_then(|f| f.entries.iter().find(|(n, _)| n == k))
                .and_then(|(_, v)| v.parse::<f64>().ok())
                .unwrap_or(d)
        };
        (get("width", 1280.0), get("height", 720.0))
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

    pub(super) fn film_table(&mut self, at: &Origin) -> Table {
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
}
