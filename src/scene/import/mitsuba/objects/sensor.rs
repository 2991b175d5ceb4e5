//! Mitsuba sensors, films, samplers and integrators → lancer tables.

use super::super::props::Props;
use super::super::{err, Elem, R};
use super::Converter;
use crate::scene::import::toml_out::{int, num, string, Table};

impl Converter<'_> {
    pub(super) fn sensor(&mut self, e: &Elem) -> R<()> {
        let p = self.props(e)?;
        let mut film_t = Table::new(e.origin.clone());
        let (mut w, mut h) = (768i64, 576i64);
        // Mitsuba's sensor without a <sampler>: independent, 4 samples per pixel.
        let mut spp = 4i64;
        let mut sampler = "independent";
        for n in &p.nested {
            match n.tag.as_str() {
                "film" => {
                    let f = self.props(n)?;
                    if !matches!(f.kind(), "hdrfilm" | "specfilm" | "ldrfilm") {
                        self.note(&n.origin, format!("film type \"{}\" is read as an hdrfilm", f.kind()));
                    }
                    w = f.int("width", 768)?;
                    h = f.int("height", 576)?;
                    film_t = Table::new(n.origin.clone());
                    let mut filter = "gaussian";
                    let fp: Vec<&Elem> = f.nested.to_vec();
                    for r in fp.iter().filter(|x| x.tag == "rfilter") {
                        let rp = self.props(r)?;
                        filter = match rp.kind() {
                            "box" => "box",
                            "tent" => {
                                let radius = rp.float("radius", 1.0)?;
                                if radius != 1.0 {
                                    self.note(
                                        &r.origin,
                                        format!("a tent of radius {radius} is rendered with lancer's tent of radius 1"),
                                    );
                                }
                                "tent"
                            }
                            "gaussian" => {
                                let sd = rp.float("stddev", 0.5)?;
                                if sd != 0.5 {
                                    self.note(
                                        &r.origin,
                                        format!("a Gaussian of stddev {sd} is rendered with lancer's (stddev 0.5)"),
                                    );
                                }
                                "gaussian"
                            }
                            k => {
                                self.note(
                                    &r.origin,
                                    format!("the \"{k}\" pixel filter is approximated by a Gaussian"),
                                );
                                "gaussian"
                            }
                        };
                        rp.finish(self.notes);
                    }
                    film_t.set("filter", string(filter));
                    for k in ["crop_offset_x", "crop_offset_y", "crop_width", "crop_height"] {
                        if f.has(k) {
                            let c = f.get(k).map(|c| c.origin.clone()).unwrap_or(n.origin.clone());
                            self.note(&c, format!("`{k}` is not supported: the whole image is rendered"));
                        }
                    }
                    for k in [
                        "file_format",
                        "pixel_format",
                        "component_format",
                        "banner",
                        "high_quality_edges",
                        "rfilter",
                        "sample_border",
                    ] {
                        f.get(k); // chosen by the output file's extension, or no effect
                    }
                    f.finish(self.notes);
                }
                "sampler" => {
                    let s = self.props(n)?;
                    spp = s.int("sample_count", 4)?;
                    sampler = match s.kind() {
                        "independent" => "independent",
                        "stratified" => "stratified",
                        "multijitter" | "orthogonal" | "ldsampler" | "low_discrepancy" => "sobol",
                        k => {
                            self.note(
                                &n.origin,
                                format!("the \"{k}\" sampler is replaced by lancer's Sobol sampler"),
                            );
                            "sobol"
                        }
                    };
                    for k in ["seed", "jitter", "scramble"] {
                        s.get(k);
                    }
                    s.finish(self.notes);
                }
                t => self.note(&n.origin, format!("<{t}> inside the sensor was skipped")),
            }
        }
        if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
            return err(
                &film_t.origin,
                format!("a film of {w} × {h} pixels: lancer takes 1 to 16384 per side"),
            );
        }
        if !(1..=1 << 20).contains(&spp) {
            return err(
                &e.origin,
                format!("sample_count = {spp}: lancer takes 1 to 2^20 samples per pixel"),
            );
        }
        self.resolution = (w as u32, h as u32);
        film_t.set("width", int(w));
        film_t.set("height", int(h));
        film_t.set("spp", int(spp));
        self.out.film = Some(film_t);
        let mut s = Table::new(e.origin.clone());
        s.set("type", string(sampler));
        self.out.sampler = Some(s);

        let mut cam = Table::new(e.origin.clone());
        let kind = match p.kind() {
            "perspective" => "perspective",
            "thinlens" => "thin_lens",
            k => {
                self.note(
                    &e.origin,
                    format!("the \"{k}\" sensor is rendered as a perspective camera"),
                );
                "perspective"
            }
        };
        cam.set("type", string(kind));
        let (fov, axis) = self.fov(&p)?;
        cam.set("fov", num(fov));
        cam.set("fov_axis", string(axis));
        let to_world = match p.get("to_world") {
            Some(t) => self.transform(t)?.0,
            None => "[{ translate = [0.0, 0.0, 0.0] }]".into(),
        };
        cam.set("to_world", to_world);
        if kind == "thin_lens" {
            cam.set("aperture_radius", num(p.float("aperture_radius", 0.0)?));
            cam.set("focus_distance", num(p.float("focus_distance", 1.0)?));
        }
        // focus_distance means nothing to a pinhole (exporters write it anyway).
        for k in [
            "near_clip",
            "far_clip",
            "shutter_open",
            "shutter_close",
            "focus_distance",
        ] {
            p.get(k);
        }
        for k in ["principal_point_offset_x", "principal_point_offset_y"] {
            if p.float(k, 0.0)? != 0.0 {
                self.note(e, format!("`{k}` is not supported: the image is centred"));
            }
        }
        p.finish(self.notes);
        self.out.camera = Some(cam);
        Ok(())
    }

    /// The field of view and lancer's axis for it, from `fov`/`fov_axis` or `focal_length`.
    pub(super) fn fov(&self, p: &Props) -> R<(f64, &'static str)> {
        let (w, h) = (self.resolution.0 as f64, self.resolution.1 as f64);
        let (fov, axis) = if let Some(f) = p.float_opt("fov")? {
            let axis = match p.string("fov_axis")? {
                Some((a, e)) => match a.as_str() {
                    "x" | "X" => "x",
                    "y" | "Y" => "y",
                    "smaller" => "smaller",
                    "larger" => "larger",
                    "diagonal" => "diagonal",
                    _ => {
                        return err(
                            &e.origin,
                            format!("fov_axis \"{a}\": expected x, y, diagonal, smaller or larger"),
                        )
                    }
                },
                None => "x",
            };
            (f, axis)
        } else {
            // A 35 mm film's diagonal: Mitsuba's `focal_length` (default 50mm).
            let (fl, o) = match p.string("focal_length")? {
                Some((s, e)) => (s.trim().trim_end_matches("mm").trim().to_string(), e.origin.clone()),
                None => ("50".into(), p.origin().clone()),
            };
            let f = super::super::props::parse_f64(&fl, &o)?;
            if f <= 0.0 {
                return err(&o, "focal_length must be positive");
            }
            (
                (2.0 * ((36.0f64 * 36.0 + 24.0 * 24.0).sqrt() / (2.0 * f)).atan()).to_degrees(),
                "diagonal",
            )
        };
        if !(fov > 0.0 && fov < 180.0) {
            return err(p.origin(), format!("fov = {fov}: expected 0 < fov < 180 degrees"));
        }
        if axis == "diagonal" {
            let t = (fov.to_radians() / 2.0).tan() * w / (w * w + h * h).sqrt();
            return Ok(((2.0 * t.atan()).to_degrees(), "x"));
        }
        Ok((fov, axis))
    }

    // ---------------------------------------------------------------- integrator

    pub(super) fn integrator(&mut self, e: &Elem) -> R<()> {
        let p = self.props(e)?;
        let mut t = Table::new(e.origin.clone());
        // Mitsuba counts the camera segment in max_depth; lancer counts scattering events.
        let depth = |p: &Props, t: &mut Table, key: &str, unlimited: Option<i64>| -> R<()> {
            let d = p.int("max_depth", -1)?;
            let v = if d < 0 { unlimited } else { Some((d - 1).max(0)) };
            if let Some(v) = v {
                t.set(key, int(v.min(100_000)));
            }
            Ok(())
        };
        let kind = p.kind().to_string();
        match kind.as_str() {
            "path" | "volpath" | "volpathmis" | "prbvolpath" | "prb" | "prb_basic" => {
                if kind != "path" {
                    self.note(
                        e,
                        format!("\"{kind}\" is rendered by lancer's path tracer (no participating media)"),
                    );
                }
                t.set("type", string("path"));
                depth(&p, &mut t, "max_depth", None)?;
                let rr = p.int("rr_depth", 5)?;
                t.set("rr_depth", int((rr - 1).clamp(0, 100_000)));
            }
            "direct" | "direct_projective" => {
                if kind != "direct" {
                    // Its projective sampling only matters for derivatives.
                    self.note(e, format!("\"{kind}\" is rendered by lancer's direct integrator"));
                    for q in [
                        "sppc",
                        "sppp",
                        "sppi",
                        "guiding",
                        "guiding_rays",
                        "guiding_proj",
                        "max_depth",
                    ] {
                        p.get(q);
                    }
                }
                t.set("type", string("direct"));
                let shading = p.int("shading_samples", 1)?;
                t.set(
                    "emitter_samples",
                    int(p.int("emitter_samples", shading)?.clamp(0, 4096)),
                );
                t.set("bsdf_samples", int(p.int("bsdf_samples", shading)?.clamp(0, 4096)));
            }
            "bdpt" | "ptracer" => {
                if kind == "ptracer" {
                    // BDPT's t = 1 strategies are the particle tracer's; both converge to the
                    // same image.
                    self.note(e, "light tracing alone is rendered by lancer's BDPT");
                }
                t.set("type", string("bdpt"));
                depth(&p, &mut t, "max_depth", Some(1000))?;
                p.get("rr_depth");
            }
            "photonmapper" => {
                t.set("type", string("photon"));
                depth(&p, &mut t, "max_depth", Some(1000))?;
                let photons = p.int("global_photons", 250_000)?;
                t.set("photons", int(photons.clamp(1, 10_000_000)));
                t.set(
                    "caustic_photons",
                    int(p.int("caustic_photons", photons)?.clamp(1, 10_000_000)),
                );
            }
            "sppm" => {
                t.set("type", string("sppm"));
                depth(&p, &mut t, "max_depth", Some(1000))?;
                t.set("photons", int(p.int("photon_count", 250_000)?.clamp(1, 10_000_000)));
                t.set("alpha", num(p.float("alpha", 0.7)?));
            }
            "aov" | "moment" | "stokes" => {
                self.note(
                    e,
                    format!("the \"{kind}\" integrator is not supported; lancer's path tracer renders the image"),
                );
                t.set("type", string("path"));
            }
            k => {
                self.note(
                    e,
                    format!("the \"{k}\" integrator is not supported; lancer's path tracer renders the image"),
                );
                t.set("type", string("path"));
                depth(&p, &mut t, "max_depth", None)?;
                for q in ["rr_depth", "emitter_samples", "bsdf_samples", "shading_samples"] {
                    p.get(q);
                }
            }
        }
        if p.bool("hide_emitters", false)? {
            self.note(e, "hide_emitters is not supported: emitters seen directly are rendered");
        }
        p.get("samples_per_pass");
        p.get("timeout");
        p.finish(self.notes);
        self.out.integrator = Some(t);
        Ok(())
    }
}
