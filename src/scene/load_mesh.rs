//! Mesh files for the loader: each read, checked against the scene's limits and given its BVH
//! once however many shapes use it, with the scene materials made from its own; part of the
//! loader (`load.rs`).

use super::description::*;
use super::error::SpanError;
use super::limits::Budget;
use crate::material::Material;
use crate::math::Transform;
use crate::mesh::load_mesh_checked;
use crate::shape::{MeshData, MeshInstance};
use crate::spectrum::Spectrum;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Per-triangle scene material indices of a mesh instance.
type FaceMaterials = Arc<[u32]>;

/// The scene's materials, to which meshes that use their file's materials add theirs, and the
/// scene's limits and memory, which each new mesh file is checked against.
pub(super) struct MaterialLibrary<'a> {
    pub(super) materials: &'a mut Vec<Material>,
    pub(super) names: &'a mut Vec<String>,
    pub(super) budget: &'a std::cell::RefCell<Budget>,
}

/// A mesh file loaded once, with the scene materials made from its own (when asked).
struct CachedMesh {
    data: Arc<MeshData>,
    summary: usize,
    file_materials: Option<Vec<Option<u32>>>,
}

/// Mesh files by (canonical path, smooth, subdivision levels, flip_v): each is read and its BVH
/// built once, however many shapes use it (instancing).
#[derive(Default)]
pub(super) struct MeshCache {
    entries: HashMap<(PathBuf, bool, u32, bool), CachedMesh>,
    pub(super) summaries: Vec<super::MeshSummary>,
    /// Meshes that an imported scene had inline, by the file name its text gives them.
    inline: HashMap<String, crate::mesh::TriangleMesh>,
}

impl MeshCache {
    /// An empty cache that knows an imported scene's inline meshes by their names.
    pub(super) fn new(inline: HashMap<String, crate::mesh::TriangleMesh>) -> Self {
        Self {
            inline,
            ..Self::default()
        }
    }

    /// The instance for one `type = "mesh"` shape, and its per-triangle materials when
    /// `use_mtl` is set.
    pub(super) fn instance(
        &mut self,
        m: &MeshDesc,
        dir: &Path,
        to_world: &Transform,
        emissive: bool,
        fallback: u32,
        lib: &mut MaterialLibrary,
    ) -> Result<(MeshInstance, Option<FaceMaterials>), SpanError> {
        let budget = lib.budget;
        let path = dir.join(m.file.get_ref());
        let levels = m.subdivision.0;
        let key = (
            std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone()),
            m.smooth,
            levels,
            m.flip_v,
        );
        if !self.entries.contains_key(&key) {
            let text = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"));
            let check = |t: u64, v: u64| budget.borrow().check_mesh(t, v, text);
            let mut mesh = match self.inline.remove(m.file.get_ref()) {
                Some(mesh) => {
                    check(mesh.indices.len() as u64, mesh.positions.len() as u64)
                        .map_err(|e| SpanError::new(m.file.span(), e.to_string()))?;
                    mesh
                }
                None => load_mesh_checked(&path, &check)
                    .map_err(|e| SpanError::new(m.file.span(), format!("cannot load the mesh: {e}")))?,
            };
            budget
                .borrow_mut()
                .add_mesh(mesh.indices.len() as u64, mesh.positions.len() as u64);
            if mesh.indices.is_empty() {
                return Err(SpanError::new(
                    m.file.span(),
                    format!("{} has no triangles", path.display()),
                ));
            }
            if m.flip_v {
                for uv in &mut mesh.uvs {
                    uv[1] = 1.0 - uv[1];
                }
            }
            if levels > 0 {
                let grown = (mesh.indices.len() as u64).saturating_mul(1 << (2 * levels));
                check(grown, grown / 2 + mesh.positions.len() as u64)
                    .map_err(|e| SpanError::new(m.file.span(), format!("subdivision = {levels}: {e}")))?;
                mesh = crate::mesh::subdivide::subdivide_mesh(&mesh, levels)
                    .map_err(|e| SpanError::new(m.file.span(), format!("subdivision = {levels}: {e}")))?;
                budget
                    .borrow_mut()
                    .add_mesh(mesh.indices.len() as u64, mesh.positions.len() as u64);
            }
            if m.smooth && mesh.normals.is_empty() {
                mesh.compute_smooth_normals();
            }
            let data = Arc::new(MeshData::new(mesh));
            self.summaries.push(super::MeshSummary {
                file: path.clone(),
                vertices: data.mesh.positions.len(),
                triangles: data.mesh.indices.len(),
                degenerate_dropped: data.mesh.degenerate_dropped,
                instances: 0,
                bytes: data.memory_bytes(),
                build_seconds: data.build_seconds,
            });
            let summary = self.summaries.len() - 1;
            self.entries.insert(
                key.clone(),
                CachedMesh {
                    data,
                    summary,
                    file_materials: None,
                },
            );
        }
        let entry = self.entries.get_mut(&key).expect("inserted above");
        self.summaries[entry.summary].instances += 1;
        let faces = if m.use_mtl && !entry.data.mesh.face_materials.is_empty() {
            let data = &entry.data;
            let file_materials = entry.file_materials.get_or_insert_with(|| {
                data.mesh
                    .materials
                    .iter()
                    .map(|fm| {
                        fm.diffuse.map(|kd| {
                            let kd =
                                Spectrum::from_array(kd.map(|c| if c.is_finite() { c.clamp(0.0, 1.0) } else { 0.5 }));
                            lib.materials.push(Material::diffuse(kd));
                            lib.names.push(format!("{}:{}", m.file.get_ref(), fm.name));
                            lib.materials.len() as u32 - 1
                        })
                    })
                    .collect()
            });
            let map: Arc<[u32]> = data
                .mesh
                .face_materials
                .iter()
                .map(|&f| file_materials.get(f as usize).copied().flatten().unwrap_or(fallback))
                .collect();
            Some(map)
        } else {
            None
        };
        Ok((
            MeshInstance::new(entry.data.clone(), *to_world, m.smooth || levels > 0, emissive),
            faces,
        ))
    }
}
