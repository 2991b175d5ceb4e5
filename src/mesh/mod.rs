//! Triangle meshes from the files people have: Wavefront OBJ (+ MTL), PLY (ASCII and both
//! binary byte orders) and glTF 2.0 (`.gltf` with external or `data:` buffers, `.glb`), all
//! loaded into one compact indexed form, [`TriangleMesh`].
//!
//! Loading never panics on bad input: a broken file gives a [`MeshError`] naming the file, the
//! element (`face 12`, `vertex 7`, `accessor 3`, `line 40`) and what was expected. Every mesh is
//! validated before it is returned (see [`TriangleMesh::validate`]): coordinates are finite,
//! indices are in range, normals are unit length, and zero-area triangles are dropped and
//! counted in [`TriangleMesh::degenerate_dropped`].
//!
//! ```no_run
//! let mut mesh = lancer::mesh::load_mesh("scenes/bunny.ply".as_ref())?;
//! if mesh.normals.is_empty() {
//!     mesh.compute_smooth_normals();
//! }
//! let (lo, hi) = mesh.bounds();
//! println!("{} triangles in {lo:?}..{hi:?}", mesh.indices.len());
//! # Ok::<(), lancer::mesh::MeshError>(())
//! ```

mod error;
mod gltf;
mod icosphere;
mod obj;
mod ply;
mod ply_write;
pub mod serialized;
pub mod subdivide;

pub use error::MeshError;
pub use icosphere::icosphere;

pub use ply_write::{ply_bytes, write_ply};
use std::path::Path;

/// The most triangles a mesh can have, a format limit (triangle indices are `u32`), checked
/// before allocating where the format declares its sizes up front. Scenes have a lower,
/// user-raisable limit over all their meshes ([`crate::scene::Limit::Triangles`]).
pub const MAX_TRIANGLES: u64 = 1 << 31;
/// The most vertices a mesh can have, a format limit: indices are `u32`.
pub const MAX_VERTICES: u64 = u32::MAX as u64;

/// A caller's check of a mesh's size, `(triangles, vertices)` as the file declares them (or
/// as counted from its text), run before they are allocated: an `Err` (its message naming the
/// limit and how to raise it) refuses the file. See [`load_mesh_checked`].
pub type MeshCheck<'a> = &'a dyn Fn(u64, u64) -> Result<(), String>;

/// An indexed triangle mesh: every vertex stored once, triangles as index triples.
///
/// Counter-clockwise triangles (seen from outside) are front faces, as in OBJ and glTF.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions, each vertex stored once.
    pub positions: Vec<[f32; 3]>,
    /// Unit shading normals: empty, or one per position.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates: empty, or one per position.
    pub uvs: Vec<[f32; 2]>,
    /// Triangles as indices into `positions`, counter-clockwise = front.
    pub indices: Vec<[u32; 3]>,
    /// Empty (no materials), or one per triangle: an index into `materials`.
    pub face_materials: Vec<u32>,
    /// Materials from MTL files or glTF materials.
    pub materials: Vec<MeshMaterial>,
    /// How many zero-area (or repeated-index) triangles were removed while loading.
    pub degenerate_dropped: usize,
}

/// A material as a mesh file describes it: its name and diffuse colour.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshMaterial {
    /// The name in the file (OBJ `newmtl`, glTF `name`; `material N` when unnamed).
    pub name: String,
    /// Linear RGB diffuse colour: OBJ `Kd`, glTF `baseColorFactor` (rgb); `None` when not given.
    pub diffuse: Option<[f32; 3]>,
}

/// Loads a mesh, choosing the format by the extension (`.obj`, `.ply`, `.gltf`, `.glb`, any
/// case), then validates it. Files an OBJ or glTF refers to (MTL libraries, buffers) are
/// resolved relative to the file. A mesh left with no triangles is an error.
pub fn load_mesh(path: &Path) -> Result<TriangleMesh, MeshError> {
    load_mesh_checked(path, &|_, _| Ok(()))
}

/// [`load_mesh`], with `check` run on the mesh's size before it is allocated (after the
/// format limits [`MAX_TRIANGLES`] and [`MAX_VERTICES`]); its `Err` becomes
/// [`MeshError::Refused`]. Scenes check their triangle limit and memory budget this way.
pub fn load_mesh_checked(path: &Path, check: MeshCheck) -> Result<TriangleMesh, MeshError> {
    let file = path.display().to_string();
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let mut mesh = match ext.as_deref() {
        Some("obj") => obj::load(path, &file, check)?,
        Some("ply") => ply::load(path, &file, check)?,
        Some("gltf") | Some("glb") => gltf::load(path, &file, check)?,
        _ => return Err(MeshError::UnknownFormat { file }),
    };
    mesh.validate_as(&file)?;
    if mesh.indices.is_empty() {
        let dropped = match mesh.degenerate_dropped {
            0 => String::new(),
            n => format!(" ({n} degenerate triangles were dropped)"),
        };
        return Err(MeshError::whole(&file, format!("the mesh has no triangles{dropped}")));
    }
    Ok(mesh)
}

/// Reads a whole file, naming it in the error.
fn read_file(path: &Path, file: &str) -> Result<Vec<u8>, MeshError> {
    crate::files::read_regular(path).map_err(|e| MeshError::io(file, e))
}

/// Checks the format limits, then the caller's `check`.
fn check_sizes(file: &str, triangles: u64, vertices: u64, check: MeshCheck) -> Result<(), MeshError> {
    check_limits(file, triangles, vertices)?;
    check(triangles, vertices).map_err(|message| MeshError::Refused {
        file: file.into(),
        message,
    })
}

/// Checks the triangle and vertex format limits.
fn check_limits(file: &str, triangles: u64, vertices: u64) -> Result<(), MeshError> {
    if triangles > MAX_TRIANGLES {
        let (count, limit) = (triangles, MAX_TRIANGLES);
        return Err(MeshError::TooLarge {
            file: file.into(),
            what: "triangles",
            count,
            limit,
        });
    }
    if vertices > MAX_VERTICES {
        let (count, limit) = (vertices, MAX_VERTICES);
        return Err(MeshError::TooLarge {
            file: file.into(),
            what: "vertices",
            count,
            limit,
        });
    }
    Ok(())
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| a[k] as f64 - b[k] as f64)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `v / |v|` in f32, or `None` when `v` is zero or not finite.
fn normalize(v: [f64; 3]) -> Option<[f32; 3]> {
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let n = [(v[0] / len) as f32, (v[1] / len) as f32, (v[2] / len) as f32];
    n.iter().all(|c| c.is_finite()).then_some(n)
}

impl TriangleMesh {
    /// The unnormalised face normal of triangle `t` (twice its area, as a vector), in f64 so
    /// that tiny triangles do not underflow to zero; zero when an index is out of range.
    fn face_cross(&self, t: [u32; 3]) -> [f64; 3] {
        match t.map(|i| self.positions.get(i as usize)) {
            [Some(&a), Some(&b), Some(&c)] => cross(sub(b, a), sub(c, a)),
            _ => [0.0; 3],
        }
    }

    /// Per-vertex area-weighted normals: the sum of the unnormalised cross products of the
    /// faces around each vertex, normalised. Vertices on no (non-degenerate) face get +z.
    fn smooth_normals(&self) -> Vec<[f32; 3]> {
        let mut sum = vec![[0.0f64; 3]; self.positions.len()];
        for &t in &self.indices {
            let n = self.face_cross(t);
            for i in t {
                if let Some(s) = sum.get_mut(i as usize) {
                    (s[0], s[1], s[2]) = (s[0] + n[0], s[1] + n[1], s[2] + n[2]);
                }
            }
        }
        sum.into_iter()
            .map(|s| normalize(s).unwrap_or([0.0, 0.0, 1.0]))
            .collect()
    }

    /// Replaces `normals` by area-weighted vertex normals (the sum of the unnormalised face
    /// cross products around each vertex, normalised); vertices on no face get +z. Triangles
    /// with an index out of range are ignored.
    pub fn compute_smooth_normals(&mut self) {
        self.normals = self.smooth_normals();
    }

    /// The axis-aligned bounds `(min, max)` of the vertices that triangles use (indices out of
    /// range are ignored). A mesh without triangles gives `([+inf; 3], [-inf; 3])`.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in self
            .indices
            .iter()
            .flatten()
            .filter_map(|&i| self.positions.get(i as usize))
        {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// Checks and cleans a mesh built in memory; errors name it `<in-memory mesh>`.
    /// [`load_mesh`] runs the same checks, naming the file.
    ///
    /// Errors: more than [`MAX_TRIANGLES`] triangles or [`MAX_VERTICES`] vertices (checked
    /// first), `normals`/`uvs`/`face_materials` of the wrong length, a material index out of
    /// range, a NaN or infinite position or texture coordinate (naming the vertex), a vertex
    /// index out of range (naming the triangle).
    ///
    /// Cleaning: triangles with a repeated index or zero area are removed (with their
    /// `face_materials` entry) and counted in `degenerate_dropped`; normals are renormalised,
    /// and a zero or non-finite normal is replaced by the area-weighted normal at its vertex.
    pub fn validate(&mut self) -> Result<(), MeshError> {
        self.validate_as("<in-memory mesh>")
    }

    /// [`validate`](Self::validate), naming `file` in errors.
    pub(crate) fn validate_as(&mut self, file: &str) -> Result<(), MeshError> {
        let (n, t) = (self.positions.len(), self.indices.len());
        check_limits(file, t as u64, n as u64)?;
        let lengths = [
            ("normals", self.normals.len(), n, "vertices"),
            ("uvs", self.uvs.len(), n, "vertices"),
            ("face_materials", self.face_materials.len(), t, "triangles"),
        ];
        for (name, len, want, per) in lengths {
            if len != 0 && len != want {
                let msg = format!("{len} {name} for {want} {per} (expected none or one each)");
                return Err(MeshError::whole(file, msg));
            }
        }
        if let Some(i) = self
            .face_materials
            .iter()
            .position(|&m| m as usize >= self.materials.len())
        {
            let msg = format!(
                "material index {} out of range (there are {} materials)",
                self.face_materials[i],
                self.materials.len()
            );
            return Err(MeshError::at(file, format!("triangle {i}"), msg));
        }
        let non_finite = |vertex, what, value: &[f32]| MeshError::NonFinite {
            file: file.into(),
            vertex,
            what,
            value: value.to_vec(),
        };
        if let Some(v) = self.positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(non_finite(v, "position", &self.positions[v]));
        }
        if let Some(v) = self.uvs.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(non_finite(v, "texture coordinate", &self.uvs[v]));
        }
        for (i, tri) in self.indices.iter().enumerate() {
            if let Some(&bad) = tri.iter().find(|&&v| v as usize >= n) {
                return Err(MeshError::IndexOutOfRange {
                    file: file.into(),
                    element: format!("triangle {i}"),
                    index: bad as i64,
                    vertex_count: n,
                    scope: "the mesh",
                });
            }
        }
        self.drop_degenerate();
        self.fix_normals();
        Ok(())
    }

    /// Removes triangles with a repeated index or an exactly zero cross product.
    fn drop_degenerate(&mut self) {
        let keep: Vec<bool> = self
            .indices
            .iter()
            .map(|&t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && self.face_cross(t) != [0.0; 3])
            .collect();
        let dropped = keep.iter().filter(|k| !**k).count();
        if dropped == 0 {
            return;
        }
        let mut it = keep.iter();
        self.indices.retain(|_| *it.next().unwrap_or(&true));
        if !self.face_materials.is_empty() {
            let mut it = keep.iter();
            self.face_materials.retain(|_| *it.next().unwrap_or(&true));
        }
        self.degenerate_dropped += dropped;
    }

    /// Renormalises the normals; zero or non-finite ones get the smooth normal of their vertex.
    fn fix_normals(&mut self) {
        let mut bad = false;
        for n in &mut self.normals {
            match normalize(n.map(f64::from)) {
                Some(u) => *n = u,
                None => bad = true,
            }
        }
        if bad {
            let smooth = self.smooth_normals();
            for (n, s) in self.normals.iter_mut().zip(smooth) {
                if normalize(n.map(f64::from)).is_none() {
                    *n = s;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
