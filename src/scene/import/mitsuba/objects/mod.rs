//! Mitsuba plugins → lancer scene tables: sensors, films, samplers, integrators, BSDFs,
//! textures, shapes and emitters. Conventions converted: `fov_axis` (including `diagonal` and
//! `focal_length`), `max_depth` (Mitsuba counts the camera segment: its 8 is lancer's 7),
//! named indices of refraction, checkerboard periods.

mod bsdf;
mod colour;
mod sensor;
mod shape;

use super::props::{numbers, triple, value, xyz, Props};
use super::{err, Elem, R};
use crate::mesh::TriangleMesh;
use crate::scene::import::toml_out::{arr, num, string, Origin, SceneOut, Table};
use crate::scene::import::xform::M4;
use crate::scene::import::Notes;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// A colour-valued property as lancer TOML text.
pub(super) enum Colour {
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
    /// The opacity (TOML) of each material that came from a `mask` BSDF, for the shapes
    /// that use it.
    opacities: HashMap<String, String>,
    names: HashSet<String>,
    /// Folders from `<path>`, relative to the scene's folder: where files not found beside the
    /// scene are looked for.
    search: Vec<PathBuf>,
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
            opacities: HashMap::new(),
            names: HashSet::new(),
            search: Vec::new(),
            resolution: (768, 576),
        }
    }

    /// A file name as Mitsuba's resolver finds it: beside the scene, else in the first
    /// `<path>` folder that holds it (as that folder joined with the name), else unchanged.
    pub(super) fn find(&self, file: &str) -> String {
        if Path::new(file).is_absolute() || self.dir.join(file).exists() {
            return file.to_string();
        }
        for d in &self.search {
            if self.dir.join(d).join(file).exists() {
                return d.join(file).to_string_lossy().into_owned();
            }
        }
        file.to_string()
    }

    /// The tables and inline meshes.
    pub fn finish(self) -> (SceneOut, Vec<(String, TriangleMesh)>) {
        (self.out, self.meshes)
    }

    pub(super) fn props<'a>(&self, e: &'a Elem) -> R<Props<'a>> {
        Props::new(e, self.major)
    }

    pub(super) fn note(&mut self, o: &impl Loc, m: impl Into<String>) {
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
                "path" => match c.attr("value") {
                    // Mitsuba's file resolver: later file names are also looked for there.
                    Some(v) => self.search.push(PathBuf::from(v)),
                    None => return err(&c.origin, "a <path> needs a `value`"),
                },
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

    pub(super) fn collect_ids(&mut self, e: &Elem) -> R<()> {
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
    pub(super) fn deref(&self, r: &Elem) -> R<Elem> {
        let Some(id) = r.attr("id") else {
            return err(&r.origin, "<ref> needs an `id`");
        };
        match self.ids.get(id) {
            Some(e) => Ok(e.clone()),
            None => err(&r.origin, format!("<ref id=\"{id}\"> names no element")),
        }
    }

    pub(super) fn unique(&mut self, wanted: &str) -> String {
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
    pub(super) fn transform(&self, t: &Elem) -> R<(String, M4)> {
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
}

/// Things with a place in the source.
pub(super) trait Loc {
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
