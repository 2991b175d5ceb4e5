//! Mitsuba's `.serialized` meshes: a file of zlib-compressed meshes with a table of their
//! offsets at the end (Mitsuba 0.6 documentation, "serialized" shape; versions 3 and 4).
//!
//! Each mesh: `u16` 0x041C, `u16` version, then a zlib stream holding `u32` flags, (v4) a
//! NUL-terminated name, `u64` vertex and triangle counts, positions, optional normals
//! (flag 0x1), uvs (0x2) and colours (0x8), then the indices (`u32`, or `u64` beyond 2³²
//! vertices). Values are `f32` (flag 0x1000) or `f64` (0x2000), little-endian.

use super::{MeshError, TriangleMesh, MAX_TRIANGLES, MAX_VERTICES};
use flate2::read::ZlibDecoder;
use std::io::Read;
use std::path::Path;

const MAGIC: u16 = 0x041C;
const HAS_NORMALS: u32 = 0x0001;
const HAS_UVS: u32 = 0x0002;
const HAS_COLORS: u32 = 0x0008;
const SINGLE: u32 = 0x1000;
const DOUBLE: u32 = 0x2000;
/// zlib cannot expand data by more than about 1032:1.
const MAX_EXPANSION: u64 = 1100;

/// Reads mesh `index` (Mitsuba's `shape_index`) of a `.serialized` file.
pub fn load(path: &Path, index: i64) -> Result<TriangleMesh, MeshError> {
    let file = path.display().to_string();
    let bytes = crate::files::read_regular(path).map_err(|e| MeshError::io(&file, e))?;
    let mut mesh = parse(&bytes, index, &file)?;
    mesh.validate_as(&file)?;
    if mesh.indices.is_empty() {
        return Err(MeshError::whole(&file, "the mesh has no triangles"));
    }
    Ok(mesh)
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?))
}

/// Parses mesh `index` from the bytes of a `.serialized` file.
pub fn parse(bytes: &[u8], index: i64, file: &str) -> Result<TriangleMesh, MeshError> {
    let bad = |m: String| MeshError::whole(file, m);
    if u16_at(bytes, 0) != Some(MAGIC) {
        return Err(bad(
            "not a Mitsuba .serialized file (it does not start with 0x041C)".into()
        ));
    }
    let version = u16_at(bytes, 2).unwrap_or(0);
    if version != 3 && version != 4 {
        return Err(bad(format!(
            "unsupported .serialized version {version} (expected 3 or 4)"
        )));
    }
    let n = bytes.len();
    let count = bytes
        .get(n.saturating_sub(4)..)
        .map(|b| u32::from_le_bytes(b.try_into().unwrap_or([0; 4])) as u64)
        .unwrap_or(0);
    let entry = if version == 4 { 8 } else { 4 };
    let table = 4 + count.saturating_mul(entry);
    if count == 0 || table > n as u64 {
        return Err(bad(format!(
            "the table of meshes at the end of the file is broken ({count} meshes)"
        )));
    }
    if index < 0 || index as u64 >= count {
        return Err(bad(format!(
            "shape_index = {index}, but the file holds {count} meshes (0 to {})",
            count - 1
        )));
    }
    let at = n - table as usize + index as usize * entry as usize;
    let offset = if version == 4 {
        u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"))
    } else {
        u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as u64
    };
    if offset + 4 > n as u64 || u16_at(bytes, offset as usize) != Some(MAGIC) {
        return Err(bad(format!(
            "mesh {index}: its offset {offset} does not point at a mesh"
        )));
    }
    let compressed = &bytes[offset as usize + 4..];
    let budget = (compressed.len() as u64).saturating_mul(MAX_EXPANSION);
    let mut z = Reader {
        inner: ZlibDecoder::new(compressed),
        file,
        index,
    };
    let flags = z.u32()?;
    if version == 4 {
        let mut name_len = 0;
        while z.u8()? != 0 {
            name_len += 1;
            if name_len > 1 << 16 {
                return Err(bad(format!("mesh {index}: its name is not terminated")));
            }
        }
    }
    let vertices = z.u64()?;
    let triangles = z.u64()?;
    if vertices > MAX_VERTICES || triangles > MAX_TRIANGLES {
        return Err(bad(format!(
            "mesh {index}: {vertices} vertices and {triangles} triangles exceed the limits ({MAX_VERTICES} vertices, {MAX_TRIANGLES} triangles)"
        )));
    }
    let double = flags & DOUBLE != 0;
    if double && flags & SINGLE != 0 {
        return Err(bad(format!("mesh {index}: flags say both single and double precision")));
    }
    let real = if double { 8 } else { 4 };
    let per_vertex = real
        * (3 + if flags & HAS_NORMALS != 0 { 3 } else { 0 }
            + if flags & HAS_UVS != 0 { 2 } else { 0 }
            + if flags & HAS_COLORS != 0 { 3 } else { 0 });
    let index_size = if vertices > u32::MAX as u64 { 8 } else { 4 };
    let need = vertices * per_vertex + triangles * 3 * index_size;
    if need > budget {
        return Err(bad(format!(
            "mesh {index}: {vertices} vertices and {triangles} triangles need {need} bytes, more than the compressed data can hold"
        )));
    }
    let mut mesh = TriangleMesh::default();
    let read3 = |z: &mut Reader, out: &mut Vec<[f32; 3]>| -> Result<(), MeshError> {
        out.reserve_exact(vertices as usize);
        for _ in 0..vertices {
            out.push([z.real(double)?, z.real(double)?, z.real(double)?]);
        }
        Ok(())
    };
    read3(&mut z, &mut mesh.positions)?;
    if flags & HAS_NORMALS != 0 {
        read3(&mut z, &mut mesh.normals)?;
        for n in &mut mesh.normals {
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if l > 0.0 && l.is_finite() {
                *n = n.map(|c| c / l);
            } else {
                *n = [0.0, 0.0, 1.0];
            }
        }
    }
    if flags & HAS_UVS != 0 {
        mesh.uvs.reserve_exact(vertices as usize);
        for _ in 0..vertices {
            mesh.uvs.push([z.real(double)?, z.real(double)?]);
        }
    }
    if flags & HAS_COLORS != 0 {
        for _ in 0..vertices * 3 {
            z.real(double)?;
        }
    }
    mesh.indices.reserve_exact(triangles as usize);
    for t in 0..triangles {
        let mut tri = [0u32; 3];
        for v in &mut tri {
            let i = if index_size == 8 { z.u64()? } else { z.u32()? as u64 };
            if i >= vertices {
                return Err(MeshError::at(
                    file,
                    format!("mesh {index} triangle {t}"),
                    format!("vertex index {i} out of range (the mesh has {vertices} vertices)"),
                ));
            }
            *v = i as u32;
        }
        mesh.indices.push(tri);
    }
    Ok(mesh)
}

/// Little-endian reads from the zlib stream, with errors that name the mesh.
struct Reader<'a> {
    inner: ZlibDecoder<&'a [u8]>,
    file: &'a str,
    index: i64,
}

impl Reader<'_> {
    fn bytes<const N: usize>(&mut self) -> Result<[u8; N], MeshError> {
        let mut b = [0u8; N];
        self.inner.read_exact(&mut b).map_err(|e| {
            MeshError::whole(
                self.file,
                format!(
                    "mesh {}: the compressed data ends early or is corrupt ({e})",
                    self.index
                ),
            )
        })?;
        Ok(b)
    }
    fn u8(&mut self) -> Result<u8, MeshError> {
        Ok(self.bytes::<1>()?[0])
    }
    fn u32(&mut self) -> Result<u32, MeshError> {
        Ok(u32::from_le_bytes(self.bytes()?))
    }
    fn u64(&mut self) -> Result<u64, MeshError> {
        Ok(u64::from_le_bytes(self.bytes()?))
    }
    fn real(&mut self, double: bool) -> Result<f32, MeshError> {
        Ok(if double {
            f64::from_le_bytes(self.bytes()?) as f32
        } else {
            f32::from_le_bytes(self.bytes()?)
        })
    }
}

/// Writes meshes as a version-4 `.serialized` file (single precision), for tests and tools.
pub fn write(meshes: &[&TriangleMesh]) -> Vec<u8> {
    use flate2::write::ZlibEncoder;
    use std::io::Write;
    let mut out = Vec::new();
    let mut offsets = Vec::new();
    for m in meshes {
        offsets.push(out.len() as u64);
        out.extend_from_slice(&MAGIC.to_le_bytes());
        out.extend_from_slice(&4u16.to_le_bytes());
        let mut flags = SINGLE;
        if !m.normals.is_empty() {
            flags |= HAS_NORMALS;
        }
        if !m.uvs.is_empty() {
            flags |= HAS_UVS;
        }
        let mut z = ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
        let mut w = |b: &[u8]| z.write_all(b).expect("writing to memory");
        w(&flags.to_le_bytes());
        w(b"mesh\0");
        w(&(m.positions.len() as u64).to_le_bytes());
        w(&(m.indices.len() as u64).to_le_bytes());
        for p in m.positions.iter().chain(&m.normals) {
            p.iter().for_each(|c| w(&c.to_le_bytes()));
        }
        for uv in &m.uvs {
            uv.iter().for_each(|c| w(&c.to_le_bytes()));
        }
        for t in &m.indices {
            t.iter().for_each(|i| w(&i.to_le_bytes()));
        }
        out.extend(z.finish().expect("writing to memory"));
    }
    for o in &offsets {
        out.extend_from_slice(&o.to_le_bytes());
    }
    out.extend_from_slice(&(meshes.len() as u32).to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(z: f32) -> TriangleMesh {
        TriangleMesh {
            positions: vec![[0., 0., z], [1., 0., z], [1., 1., z], [0., 1., z]],
            normals: vec![[0., 0., 1.]; 4],
            uvs: vec![[0., 0.], [1., 0.], [1., 1.], [0., 1.]],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        }
    }

    #[test]
    fn round_trip_picks_the_indexed_mesh() {
        let (a, b) = (quad(0.0), quad(2.0));
        let bytes = write(&[&a, &b]);
        assert_eq!(parse(&bytes, 0, "x").unwrap().positions, a.positions);
        let m = parse(&bytes, 1, "x").unwrap();
        assert_eq!(m.positions, b.positions);
        assert_eq!(m.uvs, b.uvs);
        assert_eq!(m.indices, b.indices);
        let e = parse(&bytes, 2, "x").unwrap_err().to_string();
        assert!(e.contains("holds 2 meshes"), "{e}");
    }

    #[test]
    fn broken_files_give_errors() {
        let bytes = write(&[&quad(0.0)]);
        for cut in [0, 3, 10, bytes.len() / 2, bytes.len() - 1] {
            assert!(parse(&bytes[..cut], 0, "x").is_err(), "cut at {cut}");
        }
        let mut flipped = bytes.clone();
        for i in (6..flipped.len() - 12).step_by(3) {
            flipped[i] ^= 0x5a;
            let _ = parse(&flipped, 0, "x");
        }
    }
}
