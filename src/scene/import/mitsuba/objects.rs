//! Mitsuba plugins → lancer scene tables: sensors, films, samplers, integrators, BSDFs,
//! textures, shapes and emitters. Conventions converted: `fov_axis` (including `diagonal` and
//! `focal_length`), `max_depth` (Mitsuba counts the camera segment: its 8 is lancer's 7),
//! named indices of refraction, checkerboard periods.

use super::props::{numbers, triple, value, value_f64, xyz, Props};
use super::{err, Elem, R};
use crate::mesh::TriangleMesh;
use crate::scene::import::toml_out::{arr, int, num, string, Origin, SceneOut, Table};
use crate::scene::import::xform::M4;
use crate::scene::import::{relative_to, Notes};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// Mitsuba's named indices of refraction (its documentation's table, at 20 °C).
const IOR_NAMES: [(&str, f64); 23] = [
    ("vacuum", 1.0),
    ("helium", 1.00004),
    ("hydrogen", 1.00013),
    ("air", 1.00028),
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

/// A colour-valued property as lancer TOML text.
enum Colour {
    /// A plain colour.
    Rgb([f64; 3]),
    /// A texture table (reflectances only).
    Texture(String),
    /// An emission spectrum table.
    Spectrum(String),
}

/// Walks a Mitsuba scene and fills a [`SceneOut`].
pub(crate) struct Converter<'n> {
    dir: PathBuf,
    base: Option<PathBuf>,
    notes: &'n mut Notes,
    major: u32,
    out: SceneOut,
    meshes: Vec<(String, TriangleMesh)>,
    /// Every element with an `id`.
    ids: HashMap<String, Elem>,
    /// BSDF ids already written as materials, and the lancer name.
    materials: HashMap<String, String>,
    names: HashSet<String>,
    /// Film resolution (needed to convert `fov_axis = "diagonal"`).
    resolution: (u32, u32),
}

impl<'n> Converter<'n> {
    /// A converter for a scene in folder `dir`, writing file names relative to `base`.
    pub fn new(dir: &Path, base: Option<&Path>, notes: &'n mut Notes, major: u32) -> Self {
        Self {
            dir: dir.to_path_buf(),
            base: base.map(Path::to_path_buf),
            notes,
            major,
            out: SceneOut::default(),
            meshes: Vec::new(),
            ids: HashMap::new(),
            materials: HashMap::new(),
            names: HashSet::new(),
            resolution: (768, 576),
        }
    }

    /// The tables and inline meshes.
    pub fn finish(self) -> (SceneOut, Vec<(String, TriangleMesh)>) {
        (self.out, self.meshes)
    }

    fn props<'a>(&self, e: &'a Elem) -> R<Props<'a>> {
        Props::new(e, self.major)
    }

    fn note(&mut self, o: &impl Loc, m: impl Into<String>) {
        self.notes.note(o.loc().clone(), m);
    }

    /// The whole `<scene>`.
    pub fn scene(&mut self, root: &Elem) -> R<()> {
        self.collect_ids(root)?;
        // The sensor first: its film sets the resolution that fov conversions need.
        let mut sensors = root.children.iter().filter(|c| c.tag == "sensor");
        match sensors.next() {
            Some(s) => self.sensor(s)?,
            None => return err(&root.origin, "the scene has no <sensor> (lancer needs a camera)"),
        }
        for extra in sensors {
            self.note(&extra.origin, "only the first <sensor> is used; this one was skipped");
        }
        let mut integrator = None;
        for c in &root.children {
            match c.tag.as_str() {
                "sensor" => {}
                "integrator" => {
                    if integrator.is_some() {
                        return err(&c.origin, "a second <integrator>");
                    }
                    integrator = Some(c);
                }
                "bsdf" => {
                    self.material(c)?;
                }
                "texture" => {} // used through <ref>
                "shape" => self.shape(c, &M4::ID, None)?,
                "emitter" => self.emitter(c)?,
                "ref" => return err(&c.origin, "a <ref> at the top level of the scene refers to nothing"),
                "medium" | "phase" | "volume" => self.note(
                    &c.origin,
                    format!("<{}> (participating media) is not supported and was skipped", c.tag),
                ),
                t => self.note(&c.origin, format!("<{t}> is not understood here and was skipped")),
            }
        }
        match integrator {
            Some(i) => self.integrator(i)?,
            None => {
                // Mitsuba's default integrator is the path tracer.
                let mut t = Table::new(root.origin.clone());
                t.set("type", string("path"));
                self.out.integrator = Some(t);
            }
        }
        Ok(())
    }

    fn collect_ids(&mut self, e: &Elem) -> R<()> {
        for c in &e.children {
            if c.tag != "ref" {
                if let Some(id) = c.attr("id") {
                    if self.ids.contains_key(id) {
                        return err(&c.origin, format!("the id \"{id}\" is used twice"));
                    }
                    self.ids.insert(id.to_string(), c.clone());
                }
            }
            self.collect_ids(c)?;
        }
        Ok(())
    }

    /// The element a `<ref id>` names.
    fn deref(&self, r: &Elem) -> R<Elem> {
        let Some(id) = r.attr("id") else {
            return err(&r.origin, "<ref> needs an `id`");
        };
        match self.ids.get(id) {
            Some(e) => Ok(e.clone()),
            None => err(&r.origin, format!("<ref id=\"{id}\"> names no element")),
        }
    }

    fn unique(&mut self, wanted: &str) -> String {
        let mut name = wanted.to_string();
        let mut i = 2;
        while self.names.contains(&name) {
            name = format!("{wanted}_{i}");
            i += 1;
        }
        self.names.insert(name.clone());
        name
    }

    // ---------------------------------------------------------------- transforms

    /// The lancer steps of a `<transform>` and the matrix they make.
    fn transform(&self, t: &Elem) -> R<(String, M4)> {
        let mut steps = Vec::new();
        let mut m = M4::ID;
        for c in &t.children {
            let o = &c.origin;
            let (text, step) = match c.tag.as_str() {
                "translate" => {
                    let v = xyz(c, 0.0)?;
                    (format!("{{ translate = {} }}", arr(&v)), M4::translate(v))
                }
                "scale" => {
                    let v = xyz(c, 1.0)?;
                    if v.contains(&0.0) {
                        return err(o, "a scale factor of zero flattens the object");
                    }
                    (format!("{{ scale = {} }}", arr(&v)), M4::scale(v))
                }
                "rotate" => {
                    let axis = match c.attr("value") {
                        Some(_) => xyz(c, 0.0)?,
                        None => xyz(c, 0.0)?,
                    };
                    let angle = match c.attr("angle") {
                        Some(a) => super::props::parse_f64(a.trim(), o)?,
                        None => return err(o, "<rotate> needs an `angle` (degrees)"),
                    };
                    let Some(r) = M4::rotate(axis, angle) else {
                        return err(o, "<rotate> needs a non-zero axis (x, y, z)");
                    };
                    (
                        format!("{{ rotate = {{ axis = {}, angle = {} }} }}", arr(&axis), num(angle)),
                        r,
                    )
                }
                "matrix" => {
                    let v = numbers(value(c)?, o)?;
                    let mm = match v.len() {
                        16 => M4([
                            [v[0], v[1], v[2], v[3]],
                            [v[4], v[5], v[6], v[7]],
                            [v[8], v[9], v[10], v[11]],
                            [v[12], v[13], v[14], v[15]],
                        ]),
                        9 => M4([
                            [v[0], v[1], v[2], 0.],
                            [v[3], v[4], v[5], 0.],
                            [v[6], v[7], v[8], 0.],
                            [0., 0., 0., 1.],
                        ]),
                        n => return err(o, format!("<matrix> needs 16 (or 9) numbers, found {n}")),
                    };
                    if !mm.is_affine() {
                        return err(o, "a projective <matrix> (last row not 0 0 0 1) cannot place an object");
                    }
                    (crate::scene::import::toml_out::matrix_step(&mm.0), mm)
                }
                "lookat" => {
                    let (Some(origin), Some(target)) = (triple(c, "origin")?, triple(c, "target")?) else {
                        return err(o, "<lookat> needs `origin` and `target`");
                    };
                    let up = triple(c, "up")?.unwrap_or([0.0, 1.0, 0.0]);
                    let Some(l) = M4::look_at(origin, target, up) else {
                        return err(
                            o,
                            "<lookat> needs distinct origin and target, and an up not parallel to the view",
                        );
                    };
                    (
                        format!(
                            "{{ look_at = {{ origin = {}, target = {}, up = {} }} }}",
                            arr(&origin),
                            arr(&target),
                            arr(&up)
                        ),
                        l,
                    )
                }
                t => {
                    return err(
                        o,
                        format!(
                            "unexpected <{t}> in a <transform>: expected translate, rotate, scale, matrix or lookat"
                        ),
                    )
                }
            };
            steps.push(text);
            m = step.mul(&m);
        }
        if steps.is_empty() {
            steps.push("{ translate = [0.0, 0.0, 0.0] }".into());
        }
        Ok((format!("[{}]", steps.join(", ")), m))
    }

    // ---------------------------------------------------------------- sensor

    fn sensor(&mut self, e: &Elem) -> R<()> {
        let p = self.props(e)?;
        let mut film_t = Table::new(e.origin.clone());
        let (mut w, mut h) = (768i64, 576i64);
        let mut spp = 4i64;
        let mut sampler = "sobol";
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
        for k in ["near_clip", "far_clip", "shutter_open", "shutter_close"] {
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
    fn fov(&self, p: &Props) -> R<(f64, &'static str)> {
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
            let f = super::props::parse_f64(&fl, &o)?;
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

    fn integrator(&mut self, e: &Elem) -> R<()> {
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
            "direct" => {
                t.set("type", string("direct"));
                let shading = p.int("shading_samples", 1)?;
                t.set(
                    "emitter_samples",
                    int(p.int("emitter_samples", shading)?.clamp(0, 4096)),
                );
                t.set("bsdf_samples", int(p.int("bsdf_samples", shading)?.clamp(0, 4096)));
            }
            "bdpt" => {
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

    // ---------------------------------------------------------------- colours and textures

    /// A colour property (`<rgb>`, `<srgb>`, `<spectrum>`, `<float>`, a named `<texture>` or
    /// `<ref>`), or `None` when absent.
    fn colour(&mut self, p: &Props, name: &str, emission: bool) -> R<Option<Colour>> {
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

    fn spectrum(&mut self, e: &Elem, emission: bool) -> R<Colour> {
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
        if e.attr("filename").is_some() {
            self.note(&o, "spectra from files are not supported: grey 0.5 is used");
            return Ok(Colour::Rgb([0.5; 3]));
        }
        let v = value(e)?;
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
            wl.push(super::props::parse_f64(a.trim(), &o)?);
            vals.push(super::props::parse_f64(b.trim(), &o)?);
        }
        if emission {
            Ok(Colour::Spectrum(format!(
                "{{ wavelengths = {}, values = {} }}",
                arr(&wl),
                arr(&vals)
            )))
        } else {
            let mean = vals.iter().sum::<f64>() / vals.len().max(1) as f64;
            self.note(
                &o,
                format!("a tabulated reflectance spectrum is rendered as its mean, {mean:.4}"),
            );
            Ok(Colour::Rgb([mean; 3]))
        }
    }

    /// A reflectance as TOML (a colour clamped to [0, 1], or a texture table).
    fn reflectance(&mut self, p: &Props, name: &str, default: f64) -> R<String> {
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
    fn emission(&mut self, p: &Props, name: &str, default: f64) -> R<String> {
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

    fn texture(&mut self, e: &Elem) -> R<String> {
        let p = self.props(e)?;
        let out = match p.kind() {
            "bitmap" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(&e.origin, "a bitmap texture needs a `filename`");
                };
                if p.bool("raw", false)? && file.to_ascii_lowercase().ends_with(".png") {
                    self.note(&e.origin, "raw = true: lancer still decodes this PNG as sRGB");
                }
                if p.has("to_uv") {
                    p.get("to_uv");
                    self.note(&e.origin, "to_uv on a bitmap is not supported and was ignored");
                }
                for k in ["filter_type", "wrap_mode", "format"] {
                    p.get(k);
                }
                let file = relative_to(&self.dir, &file, self.base.as_deref());
                format!("{{ type = \"bitmap\", file = {} }}", string(&file))
            }
            "checkerboard" => {
                let c0 = self.plain_colour(&p, "color0", 0.4)?;
                let c1 = self.plain_colour(&p, "color1", 0.2)?;
                let mut scale = 1.0;
                if let Some(t) = p.get("to_uv") {
                    let (_, m) = self.transform(t)?;
                    let (sx, sy) = (m.0[0][0], m.0[1][1]);
                    if sx != sy || m.0[0][1] != 0.0 || m.0[1][0] != 0.0 || m.0[0][3] != 0.0 || m.0[1][3] != 0.0 {
                        self.note(
                            &t.origin,
                            "only a uniform scale in to_uv is supported for checkerboards",
                        );
                    }
                    scale = sx.abs();
                }
                // Mitsuba's checkerboard has period 1 in uv: two squares per unit.
                format!(
                    "{{ type = \"checkerboard\", color0 = {}, color1 = {}, scale = {} }}",
                    arr(&c0),
                    arr(&c1),
                    num(2.0 * scale)
                )
            }
            k => {
                self.note(
                    &e.origin,
                    format!("the \"{k}\" texture is not supported: grey 0.5 is used"),
                );
                return Ok(num(0.5));
            }
        };
        p.finish(self.notes);
        Ok(out)
    }

    fn plain_colour(&mut self, p: &Props, name: &str, default: f64) -> R<[f64; 3]> {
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

    // ---------------------------------------------------------------- BSDFs

    /// Writes a BSDF as a material and returns its lancer name (once per id).
    fn material(&mut self, e: &Elem) -> R<String> {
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
    fn inner_bsdf<'a>(&self, p: &Props<'a>) -> R<Option<Elem>> {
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

    fn ior(&mut self, p: &Props, name: &str, default: f64) -> R<f64> {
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

    /// GGX roughness from `alpha` (or `alpha_u`/`alpha_v`), noting what is approximated.
    fn alpha(&mut self, p: &Props, default: f64) -> R<f64> {
        let dist = p.string("distribution")?;
        if let Some((d, e)) = &dist {
            if d != "ggx" {
                self.note(
                    &e.origin,
                    format!("the \"{d}\" microfacet distribution is approximated by GGX of the same α"),
                );
            }
        } else if p.kind().starts_with("rough") && p.kind() != "roughplastic" {
            self.note(
                p.origin(),
                "Mitsuba's default Beckmann distribution is approximated by GGX of the same α",
            );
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
            return Ok((u * v).sqrt());
        }
        match p.get("alpha") {
            Some(e) if e.tag == "texture" || e.tag == "ref" => {
                self.note(
                    &e.origin,
                    format!("a textured roughness is not supported: α = {default} is used"),
                );
                Ok(default)
            }
            Some(e) => value_f64(e),
            None => Ok(default),
        }
    }

    fn bsdf(&mut self, e: &Elem, name: &str) -> R<Table> {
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
                    self.alpha(&p, 0.1)?
                } else {
                    0.0
                };
                let metal = p.string("material")?;
                let has_eta = p.has("eta") || p.has("k");
                match (&metal, has_eta) {
                    (_, true) => {
                        t.set("type", string("conductor"));
                        let eta = self.plain(&p, "eta", 0.0)?;
                        let k = self.plain(&p, "k", 1.0)?;
                        t.set("eta", arr(&eta.map(|x| x.max(1e-4))));
                        t.set("k", arr(&k));
                    }
                    (Some((m, _)), false) if ["Au", "Ag", "Cu", "Al"].contains(&m.as_str()) => {
                        t.set("type", string("conductor"));
                        t.set("preset", string(m));
                    }
                    (None, false) | (Some(_), false)
                        if metal.as_ref().is_none_or(|(m, _)| m == "none") && alpha == 0.0 =>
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
                if t.entries.iter().any(|(k, v)| k == "type" && v == "\"conductor\"") && alpha > 0.0 {
                    t.set("alpha", num(alpha));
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
                let ext_ior = self.ior(&p, "ext_ior", 1.00028)?;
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
                        let alpha = self.alpha(&p, 0.1)?;
                        t.set("type", string("rough_dielectric"));
                        t.set("ior", num(int_ior));
                        t.set("ext_ior", num(ext_ior));
                        t.set("alpha", num(alpha));
                    }
                    _ => {
                        t.set("type", string("thin_dielectric"));
                        t.set("ior", num(int_ior / ext_ior));
                    }
                }
            }
            "plastic" | "roughplastic" => {
                let int_ior = self.ior(&p, "int_ior", 1.49)?;
                let ext_ior = self.ior(&p, "ext_ior", 1.00028)?;
                t.set("type", string("plastic"));
                t.set("diffuse", self.reflectance(&p, "diffuse_reflectance", 0.5)?);
                t.set("ior", num(int_ior / ext_ior));
                if kind == "roughplastic" {
                    t.set("alpha", num(self.alpha(&p, 0.1)?));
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
                        let o = p.get("opacity").map(|x| x.origin.clone()).unwrap_or(e.origin.clone());
                        self.note(
                            &o,
                            "opacity masks are not supported yet: the surface is rendered opaque",
                        );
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
                let weight = match p.get("weight") {
                    Some(w) if w.tag == "float" => value_f64(w)?.clamp(0.0, 1.0),
                    Some(w) => {
                        self.note(&w.origin, "a textured blend weight is not supported: 0.5 is used");
                        0.5
                    }
                    None => 0.5,
                };
                t.set("type", string("blend"));
                t.set("materials", format!("[{}]", names.join(", ")));
                t.set("weight", num(weight));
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

    /// A plain colour (no texture) for eta and k.
    fn plain(&mut self, p: &Props, name: &str, default: f64) -> R<[f64; 3]> {
        Ok(match self.colour(p, name, true)? {
            Some(Colour::Rgb(c)) => c,
            None => [default; 3],
            Some(_) => {
                self.note(p.origin(), format!("`{name}` must be a colour here: {default} is used"));
                [default; 3]
            }
        })
    }

    // ---------------------------------------------------------------- shapes

    /// A `<shape>` under `parent` (a shapegroup instance's transform).
    fn shape(&mut self, e: &Elem, parent: &M4, _group: Option<&str>) -> R<()> {
        let p = self.props(e)?;
        let kind = p.kind().to_string();
        let mut t = Table::new(e.origin.clone());
        match kind.as_str() {
            "obj" | "ply" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(&e.origin, format!("a {kind} shape needs a `filename`"));
                };
                t.set("type", string("mesh"));
                t.set("file", string(&relative_to(&self.dir, &file, self.base.as_deref())));
                t.set("smooth", (!p.bool("face_normals", false)?).to_string());
            }
            "serialized" => {
                let Some((file, fe)) = p.string("filename")? else {
                    return err(&e.origin, "a serialized shape needs a `filename`");
                };
                let index = p.int("shape_index", 0)?;
                let path = self.dir.join(&file);
                let mesh = match crate::mesh::serialized::load(&path, index) {
                    Ok(m) => m,
                    Err(m) => return err(&fe.origin, m.to_string()),
                };
                let stem = Path::new(&file).file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
                let vname = format!(
                    "{}_{index}.ply",
                    stem.replace(|c: char| !c.is_ascii_alphanumeric() && c != '-' && c != '_', "_")
                );
                let vname = self.unique(&vname);
                let smooth = !p.bool("face_normals", false)? && !mesh.normals.is_empty();
                self.meshes.push((vname.clone(), mesh));
                t.set("type", string("mesh"));
                t.set("file", string(&vname));
                t.set("smooth", smooth.to_string());
            }
            "sphere" => {
                t.set("type", string("sphere"));
                if let Some(c) = p.point("center")? {
                    t.set("center", arr(&c));
                }
                t.set("radius", num(p.float("radius", 1.0)?));
            }
            "rectangle" => t.set("type", string("rectangle")),
            "cube" => t.set("type", string("cube")),
            "disk" => t.set("type", string("disk")),
            "cylinder" => {
                t.set("type", string("cylinder"));
                if let Some(a) = p.point("p0")? {
                    t.set("p0", arr(&a));
                }
                if let Some(b) = p.point("p1")? {
                    t.set("p1", arr(&b));
                }
                t.set("radius", num(p.float("radius", 1.0)?));
            }
            "shapegroup" => {
                // Only drawn through instances.
                return Ok(());
            }
            "instance" => {
                let group = p
                    .nested
                    .iter()
                    .find(|n| n.tag == "ref")
                    .map(|r| self.deref(r))
                    .transpose()?;
                let Some(group) = group.filter(|g| g.tag == "shape" && g.attr("type") == Some("shapegroup")) else {
                    return err(&e.origin, "an instance needs a <ref> to a shapegroup");
                };
                let m = match p.get("to_world") {
                    Some(tw) => self.transform(tw)?.1,
                    None => M4::ID,
                };
                p.finish(self.notes);
                let m = parent.mul(&m);
                for c in group.children.iter().filter(|c| c.tag == "shape") {
                    self.shape(c, &m, Some("instance"))?;
                }
                return Ok(());
            }
            k => {
                self.note(e, format!("the \"{k}\" shape is not supported and was skipped"));
                return Ok(());
            }
        }
        // Material, emitter and the rest.
        for n in p.nested.clone() {
            let n = if n.tag == "ref" { self.deref(n)? } else { n.clone() };
            match n.tag.as_str() {
                "bsdf" => {
                    let m = self.material(&n)?;
                    t.set("material", string(&m));
                }
                "emitter" => {
                    let ep = self.props(&n)?;
                    if ep.kind() != "area" {
                        self.note(
                            &n.origin,
                            format!(
                                "a \"{}\" emitter on a shape is not supported and was skipped",
                                ep.kind()
                            ),
                        );
                        continue;
                    }
                    t.set("emission", self.emission(&ep, "radiance", 1.0)?);
                    ep.finish(self.notes);
                }
                "medium" => self.note(&n.origin, "media are not supported and were skipped"),
                tag => self.note(&n.origin, format!("<{tag}> inside a shape was skipped")),
            }
        }
        if p.bool("flip_normals", false)? {
            if t.has("emission") {
                t.set("two_sided", "true".to_string());
                self.note(e, "flip_normals on an emitter: lancer makes it emit from both sides");
            } else {
                self.note(
                    e,
                    "flip_normals has no effect on lancer's two-sided surfaces and was ignored",
                );
            }
        }
        let tw = p.get("to_world");
        let (steps, _) = match tw {
            Some(tw) => self.transform(tw)?,
            None => ("[]".into(), M4::ID),
        };
        if *parent != M4::ID {
            let mut s = steps.trim_start_matches('[').trim_end_matches(']').to_string();
            if !s.is_empty() {
                s.push_str(", ");
            }
            s.push_str(&crate::scene::import::toml_out::matrix_step(&parent.0));
            t.set("to_world", format!("[{s}]"));
        } else if tw.is_some() {
            t.set("to_world", steps);
        }
        p.finish(self.notes);
        self.out.shapes.push(t);
        Ok(())
    }

    // ---------------------------------------------------------------- emitters

    fn emitter(&mut self, e: &Elem) -> R<()> {
        let p = self.props(e)?;
        let mut t = Table::new(e.origin.clone());
        let frame = match p.get("to_world") {
            Some(tw) => Some(self.transform(tw)?),
            None => None,
        };
        let m = frame.as_ref().map_or(M4::ID, |f| f.1);
        match p.kind() {
            "point" => {
                t.set("type", string("point"));
                let pos = match p.point("position")? {
                    Some(x) => x,
                    None => m.point([0.0; 3]),
                };
                t.set("position", arr(&pos));
                t.set("intensity", self.emission(&p, "intensity", 1.0)?);
            }
            "spot" => {
                t.set("type", string("spot"));
                t.set("position", arr(&m.point([0.0; 3])));
                t.set("direction", arr(&m.vector([0.0, 0.0, 1.0])));
                t.set("intensity", self.emission(&p, "intensity", 1.0)?);
                let cutoff = p.float("cutoff_angle", 20.0)?;
                let beam = p.float("beam_width", cutoff * 0.75)?.min(cutoff);
                t.set("cutoff_angle", num(cutoff));
                t.set("falloff_start", num(beam));
                self.note(
                    e,
                    "Mitsuba's spot falls off linearly in angle; lancer's follows a smoothstep in cos θ",
                );
            }
            "directional" => {
                t.set("type", string("directional"));
                let d = match p.point("direction")? {
                    Some(d) => d,
                    None => m.vector([0.0, 0.0, 1.0]),
                };
                t.set("direction", arr(&d));
                t.set("irradiance", self.emission(&p, "irradiance", 1.0)?);
            }
            "constant" => {
                t.set("type", string("constant"));
                t.set("radiance", self.emission(&p, "radiance", 1.0)?);
            }
            "envmap" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(&e.origin, "an envmap needs a `filename`");
                };
                t.set("type", string("envmap"));
                t.set("file", string(&relative_to(&self.dir, &file, self.base.as_deref())));
                t.set("scale", num(p.float("scale", 1.0)?));
                if let Some((steps, _)) = frame {
                    t.set("to_world", steps);
                }
            }
            k => {
                self.note(e, format!("the \"{k}\" emitter is not supported and was skipped"));
                return Ok(());
            }
        }
        p.get("sampling_weight");
        p.finish(self.notes);
        self.out.lights.push(t);
        Ok(())
    }
}

/// Things with a place in the source.
trait Loc {
    fn loc(&self) -> &Origin;
}
impl Loc for Origin {
    fn loc(&self) -> &Origin {
        self
    }
}
impl Loc for Elem {
    fn loc(&self) -> &Origin {
        &self.origin
    }
}

/// An `<rgb>` value: one number or three.
fn rgb3(e: &Elem) -> R<[f64; 3]> {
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
fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
