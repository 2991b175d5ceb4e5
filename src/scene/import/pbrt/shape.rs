//! pbrt's shapes → lancer shapes: analytic ones, inline meshes (trianglemesh, bilinearmesh,
//! loopsubdiv) and PLY files.

use super::lexer::Param;
use super::params::Ps;
use super::{err, GraphicsState, Parser, R};
use crate::mesh::TriangleMesh;
use crate::scene::import::relative_to;
use crate::scene::import::toml_out::{arr, int, matrix_step, num, string, Origin, Table};
use crate::scene::import::xform::M4;

impl Parser<'_> {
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
        if let Some(a) = self.shape_alpha(&p)? {
            if gs.area_light.is_some() && a.parse::<f64>() == Ok(0.0) {
                // pbrt-v4's area lights emit nothing where the alpha test masks the surface.
                self.notes.note(
                    at.clone(),
                    "an emitter with alpha 0 is neither seen nor emits in pbrt: it was skipped",
                );
                p.finish(self);
                return Ok(());
            }
            if gs.area_light.is_some() {
                self.notes.note(
                    at.clone(),
                    "an emitter's alpha mask is not supported: it emits from its whole surface",
                );
            } else {
                t.set("opacity", a);
            }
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
    pub(super) fn inline_mesh(&mut self, kind: &str, p: &Ps, at: &Origin, flip: bool) -> R<TriangleMesh> {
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
