//! pbrt-v4 scene files (and pbrt-v3 ones where they read the same): the directives are run
//! against a graphics state (transform, material, area light, orientation), as pbrt's own
//! parser does; `camera.rs`, `material.rs`, `light.rs` and `shape.rs` map them to lancer tables.
//!
//! Conventions converted: pbrt's camera space is left-handed (+x is the image's right; lancer
//! follows Mitsuba, +x to the left), so the camera gets a mirror in x; `fov` is along the
//! shorter image axis; `maxdepth` counts scattering events as lancer does; roughness is
//! remapped α = √roughness unless `remaproughness` is false; RGB light values are luminance-
//! normalised illuminants in pbrt-v4, which is what lancer's RGB emission is.
//!
//! Reference: "The pbrt-v4 scene description format", <https://pbrt.org/fileformat-v4>.

mod alpha;
mod camera;
mod lexer;
mod light;
mod material;
mod params;
mod shape;
mod texture;

use super::toml_out::{Origin, SceneOut};
use super::xform::M4;
use super::{ImportOptions, Imported, Notes, Source};
use crate::mesh::TriangleMesh;
use crate::scene::SceneError;
use lexer::{Kind, Lexer, Param, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// pbrt's directives (to recognise a pbrt file by its first word).
pub const DIRECTIVES: [&str; 44] = [
    "AttributeBegin",
    "AttributeEnd",
    "Attribute",
    "ActiveTransform",
    "AreaLightSource",
    "Camera",
    "ColorSpace",
    "ConcatTransform",
    "CoordinateSystem",
    "CoordSysTransform",
    "Film",
    "Import",
    "Include",
    "Integrator",
    "LightSource",
    "LookAt",
    "MakeNamedMaterial",
    "MakeNamedMedium",
    "Material",
    "MediumInterface",
    "NamedMaterial",
    "ObjectBegin",
    "ObjectEnd",
    "ObjectInstance",
    "Option",
    "PixelFilter",
    "ReverseOrientation",
    "Rotate",
    "Sampler",
    "Scale",
    "Shape",
    "Texture",
    "Transform",
    "TransformBegin",
    "TransformEnd",
    "TransformTimes",
    "Translate",
    "WorldBegin",
    "WorldEnd",
    "Accelerator",
    "SurfaceIntegrator",
    "VolumeIntegrator",
    "Renderer",
    "Identity",
];

pub(crate) use super::{err, Err, R};

/// The state that `AttributeBegin`/`AttributeEnd` save and restore.
#[derive(Clone, Debug)]
pub(crate) struct GraphicsState {
    /// Object → world (the current transformation matrix).
    pub ctm: M4,
    /// `ReverseOrientation` in effect.
    pub reverse: bool,
    /// The lancer material name for shapes (None: lancer's default diffuse, which is pbrt's).
    pub material: Option<String>,
    /// `AreaLightSource`: emission TOML, two-sided, where.
    pub area_light: Option<(String, bool, Origin)>,
    /// `Attribute "shape"` parameters: defaults for the shapes that follow.
    pub shape_defaults: Vec<Param>,
}

/// A shape kept for `ObjectInstance`.
#[derive(Clone, Debug)]
pub(crate) struct Deferred {
    pub kind: String,
    pub params: Vec<Param>,
    pub state: GraphicsState,
    pub origin: Origin,
}

/// The interpreter.
pub(crate) struct Parser<'n> {
    pub dir: PathBuf,
    pub base: Option<PathBuf>,
    pub notes: &'n mut Notes,
    pub sources: Vec<Source>,
    pub out: SceneOut,
    pub meshes: Vec<(String, TriangleMesh)>,
    pub gs: GraphicsState,
    stack: Vec<(GraphicsState, Origin)>,
    named_coords: HashMap<String, M4>,
    /// Named materials: pbrt name → lancer name.
    pub named_materials: HashMap<String, String>,
    /// Named materials used before their `MakeNamedMaterial` (pbrt-v4 resolves names after
    /// parsing): the lancer name reserved for each, and where it was first used.
    pending_materials: HashMap<String, (String, Origin)>,
    /// Textures: name → TOML value (a colour, a texture table, or a number).
    pub textures: HashMap<String, String>,
    /// Float textures as lancer opacities (for shapes' `alpha`): name → TOML value.
    pub float_textures: HashMap<String, String>,
    objects: HashMap<String, Vec<Deferred>>,
    current_object: Option<(String, Vec<Deferred>)>,
    /// Inline meshes already made, by (file, position of the shape, mirrored): the virtual
    /// file name and whether it is smooth.
    pub instanced_meshes: HashMap<(PathBuf, usize, bool), (String, bool)>,
    pub used_names: std::collections::HashSet<String>,
    pub camera_seen: bool,
    /// Camera parameters, kept until the film's resolution is known.
    pub camera: Option<(String, Vec<Param>, M4, Origin)>,
    pub world: bool,
    pub material_count: usize,
}

/// Imports a pbrt scene whose text has been read.
pub fn import(path: &Path, text: String, opts: &ImportOptions) -> Result<Imported, SceneError> {
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut notes = Notes {
        strict: opts.strict,
        list: Vec::new(),
    };
    let mut p = Parser {
        dir,
        base: opts.base.clone(),
        notes: &mut notes,
        sources: vec![Source {
            path: path.to_path_buf(),
            text,
        }],
        out: SceneOut::default(),
        meshes: Vec::new(),
        gs: GraphicsState {
            ctm: M4::ID,
            reverse: false,
            material: None,
            area_light: None,
            shape_defaults: Vec::new(),
        },
        stack: Vec::new(),
        named_coords: HashMap::new(),
        named_materials: HashMap::new(),
        pending_materials: HashMap::new(),
        textures: HashMap::new(),
        float_textures: HashMap::new(),
        objects: HashMap::new(),
        current_object: None,
        instanced_meshes: HashMap::new(),
        used_names: Default::default(),
        camera_seen: false,
        camera: None,
        world: false,
        material_count: 0,
    };
    let mut chain = vec![std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())];
    let r = p.run(0, &mut chain).and_then(|_| p.finish());
    let sources = std::mem::take(&mut p.sources);
    let out = std::mem::take(&mut p.out);
    let meshes = std::mem::take(&mut p.meshes);
    drop(p);
    if let Err(e) = r {
        let src = &sources[e.origin.source];
        return Err(SceneError::at(&src.path, &src.text, e.origin.span, e.message));
    }
    notes.check_strict(&sources)?;
    let header = format!(
        "Converted by lancer {} from the pbrt scene {}",
        env!("CARGO_PKG_VERSION"),
        path.display()
    );
    let (toml, origins) = out.render(&header);
    Ok(Imported {
        format: super::Format::Pbrt,
        toml,
        sources,
        origins,
        notes: notes.list,
        meshes,
    })
}

/// Reads `n` numbers (bare or in one bracketed list) as a directive's arguments.
fn numbers(lx: &mut Lexer, n: usize, what: &str, at: &Origin) -> R<Vec<f64>> {
    let mut out = Vec::with_capacity(n);
    let lerr = |lx: &Lexer, (span, m): (std::ops::Range<usize>, String)| Err {
        origin: lx.origin(span),
        message: m,
    };
    let bracket = matches!(lx.peek(), Ok(Some(t)) if t.kind == Kind::Open);
    if bracket {
        lx.next_token().map_err(|e| lerr(lx, e))?;
    }
    while out.len() < n {
        match lx.next_token().map_err(|e| lerr(lx, e))? {
            Some(t) if t.kind == Kind::Number => match t.text.parse::<f64>() {
                Ok(x) if x.is_finite() => out.push(x),
                _ => {
                    return err(
                        &lx.origin(t.span),
                        format!("expected a finite number, found \"{}\"", t.text),
                    )
                }
            },
            Some(t) => {
                return err(
                    &lx.origin(t.span),
                    format!("{what} takes {n} numbers; found `{}` after {}", t.text, out.len()),
                )
            }
            None => {
                return err(
                    at,
                    format!("{what} takes {n} numbers; the file ends after {}", out.len()),
                )
            }
        }
    }
    if bracket {
        match lx.next_token().map_err(|e| lerr(lx, e))? {
            Some(t) if t.kind == Kind::Close => {}
            Some(t) => return err(&lx.origin(t.span), format!("{what} takes {n} numbers: expected ]")),
            None => return err(at, format!("{what}: expected ]")),
        }
    }
    Ok(out)
}

fn m4_row_major_from_pbrt(v: &[f64]) -> M4 {
    // pbrt writes matrices column by column (its Transform takes the transpose).
    M4([
        [v[0], v[4], v[8], v[12]],
        [v[1], v[5], v[9], v[13]],
        [v[2], v[6], v[10], v[14]],
        [v[3], v[7], v[11], v[15]],
    ])
}

impl Parser<'_> {
    /// The text of a string argument.
    fn string_arg(&self, lx: &mut Lexer, what: &str, at: &Origin) -> R<(String, Origin)> {
        match lx.next_token() {
            Ok(Some(t)) if t.kind == Kind::Str => Ok((t.text, lx.origin(t.span))),
            Ok(Some(t)) => err(
                &lx.origin(t.span),
                format!("{what} expects a quoted string, found `{}`", t.text),
            ),
            Ok(None) => err(at, format!("{what} expects a quoted string; the file ends")),
            Err((span, m)) => err(&lx.origin(span), m),
        }
    }

    fn params(&self, lx: &mut Lexer) -> R<Vec<Param>> {
        lexer::params(lx).map_err(|(span, m)| Err {
            origin: lx.origin(span),
            message: m,
        })
    }

    /// Runs the directives of source `index`.
    fn run(&mut self, index: usize, chain: &mut Vec<PathBuf>) -> R<()> {
        let text = self.sources[index].text.clone();
        let mut lx = Lexer::new(&text, index);
        loop {
            let t = match lx.next_token() {
                Ok(Some(t)) => t,
                Ok(None) => break,
                Err((span, m)) => return err(&lx.origin(span), m),
            };
            let at = lx.origin(t.span.clone());
            if t.kind != Kind::Word {
                return err(
                    &at,
                    format!("expected a directive (such as Shape or LookAt), found `{}`", t.text),
                );
            }
            self.directive(&t.text, &mut lx, &at, chain)?;
        }
        Ok(())
    }

    fn directive(&mut self, name: &str, lx: &mut Lexer, at: &Origin, chain: &mut Vec<PathBuf>) -> R<()> {
        match name {
            "Identity" => self.gs.ctm = M4::ID,
            "Translate" => {
                let v = numbers(lx, 3, name, at)?;
                self.gs.ctm = self.gs.ctm.mul(&M4::translate([v[0], v[1], v[2]]));
            }
            "Scale" => {
                let v = numbers(lx, 3, name, at)?;
                self.gs.ctm = self.gs.ctm.mul(&M4::scale([v[0], v[1], v[2]]));
            }
            "Rotate" => {
                let v = numbers(lx, 4, name, at)?;
                let Some(mut r) = M4::rotate([v[1], v[2], v[3]], v[0]) else {
                    return err(at, "Rotate needs a non-zero axis");
                };
                // cos 90° is 6e-17 in f64: such residues of sin and cos are zeros, so that
                // quarter turns are exact (a cylinder's frame would otherwise tilt by them).
                r.0.iter_mut()
                    .flatten()
                    .filter(|x| x.abs() < 1e-15)
                    .for_each(|x| *x = 0.0);
                self.gs.ctm = self.gs.ctm.mul(&r);
            }
            "LookAt" => {
                let v = numbers(lx, 9, name, at)?;
                let (eye, look, up) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]);
                let Some(world_from_camera) = M4::look_at(eye, look, up) else {
                    return err(
                        at,
                        "LookAt needs distinct eye and look points and an up not parallel to the view",
                    );
                };
                let camera_from_world = world_from_camera.inverse().expect("a frame is invertible");
                self.gs.ctm = self.gs.ctm.mul(&camera_from_world);
            }
            "Transform" | "ConcatTransform" => {
                let v = numbers(lx, 16, name, at)?;
                let m = m4_row_major_from_pbrt(&v);
                self.gs.ctm = if name == "Transform" { m } else { self.gs.ctm.mul(&m) };
            }
            "CoordinateSystem" => {
                let (n, _) = self.string_arg(lx, name, at)?;
                self.named_coords.insert(n, self.gs.ctm);
            }
            "CoordSysTransform" => {
                let (n, o) = self.string_arg(lx, name, at)?;
                match self.named_coords.get(&n) {
                    Some(m) => self.gs.ctm = *m,
                    None => self.notes.note(
                        o,
                        format!("no coordinate system named \"{n}\": the transform is unchanged"),
                    ),
                }
            }
            "ActiveTransform" => {
                let t = lx.next_token().ok().flatten();
                self.notes.note(
                    at.clone(),
                    "motion blur (ActiveTransform) is not supported: the start transform is used",
                );
                let _ = t;
            }
            "TransformTimes" => {
                numbers(lx, 2, name, at)?;
            }
            "ReverseOrientation" => self.gs.reverse = !self.gs.reverse,
            "AttributeBegin" | "TransformBegin" => {
                if self.stack.len() >= 1 << 16 {
                    return err(at, "AttributeBegin nests deeper than 65536");
                }
                self.stack.push((self.gs.clone(), at.clone()));
            }
            "AttributeEnd" | "TransformEnd" => match self.stack.pop() {
                Some((gs, _)) => {
                    if name == "TransformEnd" {
                        self.gs.ctm = gs.ctm;
                    } else {
                        self.gs = gs;
                    }
                }
                None => {
                    return err(
                        at,
                        format!("{name} without a matching {}Begin", &name[..name.len() - 3]),
                    )
                }
            },
            "Attribute" => {
                let (target, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                if target == "shape" {
                    // Later values of a name replace earlier ones; a shape's own win.
                    for q in ps {
                        self.gs.shape_defaults.retain(|d| d.name != q.name);
                        self.gs.shape_defaults.push(q);
                    }
                    return Ok(());
                }
                self.notes.note(
                    at.clone(),
                    format!(
                        "Attribute \"{target}\" defaults are not supported: {} parameters ignored",
                        ps.len()
                    ),
                );
            }
            "Option" | "ColorSpace" | "Accelerator" | "Renderer" => {
                if name == "Option" {
                    // Option "name" value
                    let _ = self.params(lx)?;
                } else {
                    let _ = self.string_arg(lx, name, at)?;
                    let _ = self.params(lx)?;
                }
                self.notes
                    .note(at.clone(), format!("{name} is not used by lancer and was ignored"));
            }
            "Camera" => {
                let (kind, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                let camera_from_world = self.gs.ctm;
                let Some(world_from_camera) = camera_from_world.inverse() else {
                    return err(at, "the camera transform is singular");
                };
                self.named_coords.insert("camera".into(), world_from_camera);
                self.camera = Some((kind, ps, world_from_camera, at.clone()));
                self.camera_seen = true;
            }
            "Film" | "Sampler" | "Integrator" | "PixelFilter" | "SurfaceIntegrator" | "VolumeIntegrator" => {
                let (kind, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                match name {
                    "Film" => self.film(&kind, &ps, at)?,
                    "Sampler" => self.sampler(&kind, &ps, at)?,
                    "Integrator" | "SurfaceIntegrator" => self.integrator(&kind, &ps, at)?,
                    "PixelFilter" => self.filter(&kind, &ps, at)?,
                    _ => self
                        .notes
                        .note(at.clone(), "volume integrators are not supported and were ignored"),
                }
            }
            "WorldBegin" => {
                self.world = true;
                self.gs.ctm = M4::ID;
                self.named_coords.insert("world".into(), M4::ID);
            }
            "WorldEnd" => {}
            "MakeNamedMedium" | "MediumInterface" => {
                if name == "MakeNamedMedium" {
                    let _ = self.string_arg(lx, name, at)?;
                    let _ = self.params(lx)?;
                } else {
                    let _ = self.string_arg(lx, name, at)?;
                    if matches!(lx.peek(), Ok(Some(t)) if t.kind == Kind::Str) {
                        let _ = self.string_arg(lx, name, at)?;
                    }
                }
                self.notes
                    .note(at.clone(), "participating media are not supported and were ignored");
            }
            "Material" => {
                let (kind, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                self.material_count += 1;
                let n = self.unique(&format!("material_{}", self.material_count));
                let made = self.material(&n, &kind, &ps, at)?;
                self.gs.material = made;
            }
            "MakeNamedMaterial" => {
                let (n, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                let kind = ps.iter().find(|p| p.name == "type").and_then(|p| {
                    p.used.set(true);
                    match p.values.first() {
                        Some(Value::Str(s)) => Some(s.clone()),
                        _ => None,
                    }
                });
                let Some(kind) = kind else {
                    return err(
                        at,
                        format!("MakeNamedMaterial \"{n}\" needs a \"string type\" parameter"),
                    );
                };
                let reserved = self.pending_materials.remove(&n);
                let ln = match &reserved {
                    Some((name, _)) => name.clone(),
                    None => self.unique(&n),
                };
                let made = self.material(&ln, &kind, &ps, at)?;
                match made {
                    Some(m) => self.named_materials.insert(n, m),
                    None => {
                        if reserved.is_some() {
                            // Shapes before it already name it: they get the default.
                            let mut t = super::toml_out::Table::new(at.clone());
                            t.set("type", super::toml_out::string("diffuse"));
                            self.out.materials.push((ln, t));
                            self.notes.note(
                                at.clone(),
                                format!(
                                    "\"{n}\" is an interface, used by shapes before it is made: they are diffuse grey"
                                ),
                            );
                        }
                        self.named_materials.insert(n, String::new())
                    }
                };
            }
            "NamedMaterial" => {
                let (n, o) = self.string_arg(lx, name, at)?;
                match self.named_materials.get(&n) {
                    Some(m) if m.is_empty() => self.gs.material = None,
                    Some(m) => self.gs.material = Some(m.clone()),
                    // Made later (pbrt-v4 allows it): its lancer name is reserved now.
                    None => {
                        let name = match self.pending_materials.get(&n) {
                            Some((name, _)) => name.clone(),
                            None => {
                                let name = self.unique(&n);
                                self.pending_materials.insert(n, (name.clone(), o));
                                name
                            }
                        };
                        self.gs.material = Some(name);
                    }
                }
            }
            "Texture" => {
                let (n, _) = self.string_arg(lx, name, at)?;
                let (ty, _) = self.string_arg(lx, name, at)?;
                let (class, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                if ty == "float" {
                    self.float_texture(&n, &class, &ps, at)?;
                } else {
                    let v = self.texture(&n, &ty, &class, &ps, at)?;
                    self.textures.insert(n, v);
                }
            }
            "LightSource" => {
                let (kind, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                self.light(&kind, &ps, at)?;
            }
            "AreaLightSource" => {
                let (kind, _) = self.string_arg(lx, name, at)?;
                let ps = self.params(lx)?;
                self.gs.area_light = self.area_light(&kind, &ps, at)?;
            }
            "Shape" => {
                let (kind, _) = self.string_arg(lx, name, at)?;
                let mut ps = self.params(lx)?;
                for d in &self.gs.shape_defaults {
                    if !ps.iter().any(|q| q.name == d.name) {
                        // Defaults a shape does not take are not reported (nor by pbrt).
                        let d = d.clone();
                        d.used.set(true);
                        ps.push(d);
                    }
                }
                if let Some((_, list)) = &mut self.current_object {
                    list.push(Deferred {
                        kind,
                        params: ps,
                        state: self.gs.clone(),
                        origin: at.clone(),
                    });
                } else {
                    let gs = self.gs.clone();
                    self.shape(&kind, &ps, &gs, at, None)?;
                }
            }
            "ObjectBegin" => {
                let (n, _) = self.string_arg(lx, name, at)?;
                if self.current_object.is_some() {
                    return err(at, "ObjectBegin inside another ObjectBegin");
                }
                self.stack.push((self.gs.clone(), at.clone()));
                self.current_object = Some((n, Vec::new()));
            }
            "ObjectEnd" => {
                let Some((n, list)) = self.current_object.take() else {
                    return err(at, "ObjectEnd without ObjectBegin");
                };
                self.objects.insert(n, list);
                if let Some((gs, _)) = self.stack.pop() {
                    self.gs = gs;
                }
            }
            "ObjectInstance" => {
                let (n, o) = self.string_arg(lx, name, at)?;
                let Some(list) = self.objects.get(&n).cloned() else {
                    return err(&o, format!("no object named \"{n}\" (ObjectBegin must come first)"));
                };
                let inst = self.gs.ctm;
                for d in &list {
                    let mut gs = d.state.clone();
                    gs.ctm = inst.mul(&d.state.ctm);
                    self.shape(&d.kind, &d.params, &gs, &d.origin, Some(&d.origin))?;
                }
            }
            "Include" | "Import" => {
                let (file, o) = self.string_arg(lx, name, at)?;
                self.include(&file, &o, chain)?;
            }
            other => {
                return err(
                    at,
                    format!(
                        "unknown directive `{other}` (expected a pbrt-v4 directive such as Shape, Material, LookAt)"
                    ),
                )
            }
        }
        Ok(())
    }

    fn include(&mut self, file: &str, o: &Origin, chain: &mut Vec<PathBuf>) -> R<()> {
        let (index, canon) = match super::read_include(&self.dir, file, chain, &mut self.sources) {
            Ok(v) => v,
            Err(m) => return err(o, m),
        };
        chain.push(canon);
        let r = self.run(index, chain);
        chain.pop();
        r
    }

    /// A material name not used yet.
    pub fn unique(&mut self, wanted: &str) -> String {
        let mut name = wanted.to_string();
        let mut i = 2;
        while self.used_names.contains(&name) {
            name = format!("{wanted}_{i}");
            i += 1;
        }
        self.used_names.insert(name.clone());
        name
    }

    fn finish(&mut self) -> R<()> {
        if let Some((_, o)) = self.stack.last() {
            let o = o.clone();
            return err(&o, "AttributeBegin without a matching AttributeEnd");
        }
        if let Some((n, (_, o))) = self
            .pending_materials
            .iter()
            .min_by_key(|(_, (_, o))| (o.source, o.span.start))
        {
            return err(
                o,
                format!("no material named \"{n}\" (no MakeNamedMaterial defines it)"),
            );
        }
        let Some((kind, ps, m, o)) = self.camera.take() else {
            let o = Origin { source: 0, span: 0..0 };
            return err(&o, "the scene has no Camera (lancer needs one)");
        };
        self.write_camera(&kind, &ps, &m, &o)?;
        if self.out.film.is_none() {
            let o = Origin { source: 0, span: 0..0 };
            self.film("rgb", &[], &o)?;
        }
        if self.out.integrator.is_none() {
            let o = Origin { source: 0, span: 0..0 };
            self.integrator("volpath", &[], &o)?;
        }
        if self.out.sampler.is_none() {
            let o = Origin { source: 0, span: 0..0 };
            self.sampler("zsobol", &[], &o)?;
        }
        Ok(())
    }
}
