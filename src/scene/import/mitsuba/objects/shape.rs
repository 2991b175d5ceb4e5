//! Mitsuba shapes and emitters → lancer shapes and lights.

use super::super::{err, Elem, R};
use super::Converter;
use crate::scene::import::relative_to;
use crate::scene::import::toml_out::{arr, num, string, Table};
use crate::scene::import::xform::M4;
use std::path::Path;

impl Converter<'_> {
    /// A `<shape>` under `parent` (a shapegroup instance's transform).
    pub(super) fn shape(&mut self, e: &Elem, parent: &M4, _group: Option<&str>) -> R<()> {
        let p = self.props(e)?;
        let kind = p.kind().to_string();
        let mut t = Table::new(e.origin.clone());
        match kind.as_str() {
            "obj" | "ply" => {
                let Some((file, _)) = p.string("filename")? else {
                    return err(&e.origin, format!("a {kind} shape needs a `filename`"));
                };
                t.set("type", string("mesh"));
                t.set(
                    "file",
                    string(&relative_to(&self.dir, &self.find(&file), self.base.as_deref())),
                );
                t.set("smooth", (!p.bool("face_normals", false)?).to_string());
                // Mitsuba's images have v = 0 at their top row; its OBJ loader uses 1 − v by
                // default, its PLY loader only when asked (flip_tex_coords, Mitsuba 3.4).
                if p.bool("flip_tex_coords", kind == "obj")? {
                    t.set("flip_v", "true".to_string());
                }
            }
            "serialized" => {
                let Some((file, fe)) = p.string("filename")? else {
                    return err(&e.origin, "a serialized shape needs a `filename`");
                };
                let index = p.int("shape_index", 0)?;
                let path = self.dir.join(self.find(&file));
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
                // Mitsuba computes vertex normals for a mesh stored without them.
                let smooth = !p.bool("face_normals", false)?;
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
                    if let Some(a) = self.opacities.get(&m) {
                        t.set("opacity", a.clone());
                    }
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
        if t.has("emission") && t.has("opacity") {
            t.remove("opacity");
            self.note(
                e,
                "an emitter's opacity mask is not supported: it emits from its whole surface",
            );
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

    pub(super) fn emitter(&mut self, e: &Elem) -> R<()> {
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
                t.set(
                    "file",
                    string(&relative_to(&self.dir, &self.find(&file), self.base.as_deref())),
                );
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
