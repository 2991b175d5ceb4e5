//! Scalar voxel volumes for implicit surfaces: a regular grid of samples, trilinear interpolation with exact
//! gradients, conservative value/gradient bounds over boxes (for Lipschitz ray marching), and readers for raw
//! sample files and NRRD files (plus a NRRD writer).
//!
//! Grid convention: sample `(i, j, k)` lies at `min + (i, j, k) * spacing` with
//! `spacing = (max - min) / (dims - 1)`, so the first and last samples of each axis lie on `min` and `max`.
//! Samples are stored x fastest, then y, then z: index `i + nx * (j + ny * k)`.

use std::fmt;
use std::io::{self, BufReader, Read};
use std::path::Path;

use crate::math::Vec3A;

/// Largest number of samples the file readers accept by default (2^28, i.e. 1 GiB of `f32`), checked before
/// allocating; scenes check their own, user-raisable limit over all their volumes
/// ([`crate::scene::Limit::Voxels`]) through the `_checked` readers.
pub const MAX_SAMPLES: usize = 1 << 28;

/// A caller's check of a volume's sample count (from the header or the given dims), run before the samples are
/// allocated: an `Err` (its message naming the limit and how to raise it) refuses the file.
pub type SampleCheck<'a> = &'a dyn Fn(u64) -> Result<(), String>;

/// The readers' default check: at most [`MAX_SAMPLES`].
fn default_check(n: u64) -> Result<(), String> {
    if n > MAX_SAMPLES as u64 {
        return Err(crate::scene::Limit::Voxels.exceeded(
            format_args!("the volume has {} samples", crate::scene::grouped(n)),
            MAX_SAMPLES as u64,
        ));
    }
    Ok(())
}

/// Sample type of a raw file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VoxelType {
    /// Unsigned 8-bit integers, read as their integer value (0–255) unless a caller rescales them.
    U8,
    /// Unsigned 16-bit integers, read as their integer value (0–65535).
    U16,
    /// IEEE 754 single-precision floats.
    F32,
}

impl VoxelType {
    /// Bytes per sample.
    pub fn size(self) -> usize {
        match self {
            VoxelType::U8 => 1,
            VoxelType::U16 => 2,
            VoxelType::F32 => 4,
        }
    }

    /// Short lower-case name used in messages ("u8", "u16", "f32").
    pub fn name(self) -> &'static str {
        match self {
            VoxelType::U8 => "u8",
            VoxelType::U16 => "u16",
            VoxelType::F32 => "f32",
        }
    }

    /// The NRRD `type:` value written for this sample type.
    fn nrrd_name(self) -> &'static str {
        match self {
            VoxelType::U8 => "uint8",
            VoxelType::U16 => "uint16",
            VoxelType::F32 => "float",
        }
    }
}

/// A scalar voxel grid: samples at the nodes of a regular grid whose first and last samples lie
/// on `min` and `max` (so spacing = (max - min) / (dims - 1) per axis), x varying fastest, then y, then z.
/// (`Debug` prints the geometry, the sample count and a hash of the samples, not the samples.)
#[derive(Clone)]
pub struct Volume {
    dims: [usize; 3],
    data: Vec<f32>,
    min: Vec3A,
    max: Vec3A,
    /// `(max - min) / (dims - 1)`.
    spacing: Vec3A,
    /// `1 / spacing`, so that grid coordinates are `(p - min) * inv_spacing`.
    inv_spacing: Vec3A,
    /// `dims - 1` as floats: the largest grid coordinate per axis.
    upper: [f32; 3],
    /// `nx * ny`, the z stride.
    nxy: usize,
}

impl Volume {
    /// FNV-1a (64 bits) of the samples' bits: what `Debug` shows of them (so that
    /// [`crate::scene::Scene::content_hash`] follows the samples).
    fn data_hash(&self) -> u64 {
        self.data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
            v.to_bits()
                .to_le_bytes()
                .iter()
                .fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
        })
    }
}

impl fmt::Debug for Volume {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Volume")
            .field("dims", &self.dims)
            .field("min", &self.min)
            .field("max", &self.max)
            .field("samples", &self.data.len())
            .field("samples_hash", &self.data_hash())
            .finish_non_exhaustive()
    }
}

/// Error reading a volume: a human-readable message that names the file and what is wrong
/// (e.g. "ct.raw: expected 262144 bytes for 64 × 64 × 64 u8 samples, the file has 1000 bytes").
#[derive(Clone, Debug, PartialEq)]
pub struct VolumeError(pub String);

impl fmt::Display for VolumeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for VolumeError {}

/// Builds a `VolumeError` from a file name and a formatted message: `"{name}: {msg}"`.
fn err(name: &str, msg: impl fmt::Display) -> VolumeError {
    VolumeError(format!("{name}: {msg}"))
}

/// Clamps a grid coordinate into `[0, hi]`; NaN maps to 0 (`f32::max` returns the non-NaN operand).
#[inline(always)]
fn clamp_coord(g: f32, hi: f32) -> f32 {
    g.max(0.0).min(hi)
}

/// Splits a clamped grid coordinate `g ∈ [0, n-1]` into the cell index `i ∈ [0, n-2]` and the fraction
/// `g - i ∈ [0, 1]` (a point on the max face gets cell `n-2` and fraction 1).
#[inline(always)]
fn cell(g: f32, n: usize) -> (usize, f32) {
    let i = (g as usize).min(n - 2);
    (i, g - i as f32)
}

#[inline(always)]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// Formats dims as "64 × 64 × 64".
fn dims_str(dims: [usize; 3]) -> String {
    format!("{} × {} × {}", dims[0], dims[1], dims[2])
}

/// Checks that every dim is at least 2 and that the sample count passes `check`; returns the count.
fn check_dims(name: &str, dims: [usize; 3], check: SampleCheck) -> Result<usize, VolumeError> {
    if dims.iter().any(|&d| d < 2) {
        return Err(err(
            name,
            format_args!("dims {} must be at least 2 along every axis", dims_str(dims)),
        ));
    }
    match dims[0].checked_mul(dims[1]).and_then(|n| n.checked_mul(dims[2])) {
        Some(n) => check(n as u64)
            .map(|()| n)
            .map_err(|m| err(name, format_args!("{} samples is too many: {m}", dims_str(dims)))),
        None => Err(err(
            name,
            format_args!("{} samples is too many (the count overflows)", dims_str(dims)),
        )),
    }
}

/// Checks that the grid box is finite with `min < max` on every axis.
fn check_bounds(name: &str, min: Vec3A, max: Vec3A) -> Result<(), VolumeError> {
    if min.is_finite() && max.is_finite() && min.cmplt(max).all() {
        Ok(())
    } else {
        Err(err(
            name,
            format_args!("bounds min {min} .. max {max} must be finite with min < max on every axis"),
        ))
    }
}

/// Decodes `n` samples of `dtype` from `reader`, in chunks so that no byte buffer of the whole file is held.
fn read_samples(reader: &mut impl Read, n: usize, dtype: VoxelType, big_endian: bool) -> io::Result<Vec<f32>> {
    const CHUNK_SAMPLES: usize = 1 << 16;
    let size = dtype.size();
    let mut data = Vec::with_capacity(n);
    let mut buf = vec![0u8; CHUNK_SAMPLES.min(n) * size];
    let mut left = n;
    while left > 0 {
        let count = left.min(CHUNK_SAMPLES);
        let bytes = &mut buf[..count * size];
        reader.read_exact(bytes)?;
        match (dtype, big_endian) {
            (VoxelType::U8, _) => data.extend(bytes.iter().map(|&b| b as f32)),
            (VoxelType::U16, false) => {
                data.extend(bytes.chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]]) as f32))
            }
            (VoxelType::U16, true) => {
                data.extend(bytes.chunks_exact(2).map(|c| u16::from_be_bytes([c[0], c[1]]) as f32))
            }
            (VoxelType::F32, false) => data.extend(
                bytes
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            ),
            (VoxelType::F32, true) => data.extend(
                bytes
                    .chunks_exact(4)
                    .map(|c| f32::from_be_bytes([c[0], c[1], c[2], c[3]])),
            ),
        }
        left -= count;
    }
    Ok(data)
}

/// Reverses the sample order along `axis` (used for NRRD files with negative space directions).
fn flip_axis(data: &mut [f32], dims: [usize; 3], axis: usize) {
    let [nx, ny, nz] = dims;
    match axis {
        0 => data.chunks_exact_mut(nx).for_each(|row| row.reverse()),
        1 => {
            for slab in data.chunks_exact_mut(nx * ny) {
                for j in 0..ny / 2 {
                    let (a, b) = slab.split_at_mut((ny - 1 - j) * nx);
                    a[j * nx..(j + 1) * nx].swap_with_slice(&mut b[..nx]);
                }
            }
        }
        _ => {
            let nxy = nx * ny;
            for k in 0..nz / 2 {
                let (a, b) = data.split_at_mut((nz - 1 - k) * nxy);
                a[k * nxy..(k + 1) * nxy].swap_with_slice(&mut b[..nxy]);
            }
        }
    }
}

impl Volume {
    /// Builds from samples already in memory (checks dims ≥ 2 each, data.len() == product, all finite, min < max per
    /// axis).
    pub fn new(dims: [usize; 3], data: Vec<f32>, min: Vec3A, max: Vec3A) -> Result<Self, VolumeError> {
        Self::from_parts("volume", dims, data, min, max)
    }

    /// `new` with the name used in error messages.
    fn from_parts(name: &str, dims: [usize; 3], data: Vec<f32>, min: Vec3A, max: Vec3A) -> Result<Self, VolumeError> {
        let n = check_dims(name, dims, &|_| Ok(()))?;
        if data.len() != n {
            return Err(err(
                name,
                format_args!("{} grid needs {n} samples, got {}", dims_str(dims), data.len()),
            ));
        }
        check_bounds(name, min, max)?;
        if let Some(idx) = data.iter().position(|v| !v.is_finite()) {
            let (x, y, z) = (idx % dims[0], (idx / dims[0]) % dims[1], idx / (dims[0] * dims[1]));
            let what = if data[idx].is_nan() { "NaN" } else { "infinite" };
            return Err(err(name, format_args!("sample {idx} (x {x}, y {y}, z {z}) is {what}")));
        }
        let cells = Vec3A::new((dims[0] - 1) as f32, (dims[1] - 1) as f32, (dims[2] - 1) as f32);
        let spacing = (max - min) / cells;
        if !spacing.cmpgt(Vec3A::ZERO).all() || !spacing.recip().is_finite() {
            return Err(err(
                name,
                format_args!("grid spacing {spacing} is too small to represent"),
            ));
        }
        Ok(Volume {
            dims,
            data,
            min,
            max,
            spacing,
            inv_spacing: spacing.recip(),
            upper: cells.to_array(),
            nxy: dims[0] * dims[1],
        })
    }

    /// Reads a raw file of little- or big-endian samples. Checks the size BEFORE allocating
    /// (limit: at most 2^28 samples), the exact byte length, NaN/inf samples (error naming the sample index and its
    /// x,y,z). Integer samples keep their integer values (u8 0–255, u16 0–65535).
    pub fn read_raw(
        path: &Path,
        dims: [usize; 3],
        dtype: VoxelType,
        big_endian: bool,
        min: Vec3A,
        max: Vec3A,
    ) -> Result<Self, VolumeError> {
        Self::read_raw_checked(path, dims, dtype, big_endian, (min, max), &default_check)
    }

    /// [`Volume::read_raw`] with the caller's sample-count `check` instead of [`MAX_SAMPLES`]; `bounds` is
    /// (min, max).
    pub fn read_raw_checked(
        path: &Path,
        dims: [usize; 3],
        dtype: VoxelType,
        big_endian: bool,
        (min, max): (Vec3A, Vec3A),
        check: SampleCheck,
    ) -> Result<Self, VolumeError> {
        let name = path.display().to_string();
        let n = check_dims(&name, dims, check)?;
        check_bounds(&name, min, max)?;
        let expected = n * dtype.size();
        let file = crate::files::open_regular(path).map_err(|e| err(&name, format_args!("cannot open: {e}")))?;
        let len = file
            .metadata()
            .map_err(|e| err(&name, format_args!("cannot read: {e}")))?
            .len();
        if len != expected as u64 {
            return Err(err(
                &name,
                format_args!(
                    "expected {expected} bytes for {} {} samples, the file has {len} bytes",
                    dims_str(dims),
                    dtype.name()
                ),
            ));
        }
        let data = read_samples(&mut BufReader::new(file), n, dtype, big_endian)
            .map_err(|e| err(&name, format_args!("cannot read {expected} bytes of samples: {e}")))?;
        Self::from_parts(&name, dims, data, min, max)
    }
    /// Number of samples along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// World position of the first sample (the grid box's min corner).
    pub fn min(&self) -> Vec3A {
        self.min
    }

    /// World position of the last sample (the grid box's max corner).
    pub fn max(&self) -> Vec3A {
        self.max
    }

    /// Sample spacing `(max - min) / (dims - 1)` per axis.
    pub fn spacing(&self) -> Vec3A {
        self.spacing
    }

    /// The samples, x fastest, then y, then z.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// Sample at grid node (i, j, k); panics when out of range.
    pub fn sample(&self, i: usize, j: usize, k: usize) -> f32 {
        assert!(
            i < self.dims[0] && j < self.dims[1] && k < self.dims[2],
            "sample index out of range"
        );
        self.data[i + self.dims[0] * j + self.nxy * k]
    }

    /// Clamped grid coordinates `clamp((p - min) / spacing, 0, dims - 1)` (NaN components map to 0).
    #[inline(always)]
    fn grid(&self, p: Vec3A) -> [f32; 3] {
        let g = (p - self.min) * self.inv_spacing;
        [
            clamp_coord(g.x, self.upper[0]),
            clamp_coord(g.y, self.upper[1]),
            clamp_coord(g.z, self.upper[2]),
        ]
    }

    /// The cell containing p (clamped) and the 8 corner samples `c[dx + 2 dy + 4 dz]`, plus the fractions.
    #[inline(always)]
    fn corners(&self, p: Vec3A) -> ([f32; 8], [f32; 3]) {
        let g = self.grid(p);
        let (i, fx) = cell(g[0], self.dims[0]);
        let (j, fy) = cell(g[1], self.dims[1]);
        let (k, fz) = cell(g[2], self.dims[2]);
        let nx = self.dims[0];
        let nxy = self.nxy;
        let base = i + nx * j + nxy * k;
        // One bounds check for the whole 2×2×2 block (i ≤ nx-2, j ≤ ny-2, k ≤ nz-2 keep it inside the data).
        let d = &self.data[base..base + nxy + nx + 2];
        let c = [
            d[0],
            d[1],
            d[nx],
            d[nx + 1],
            d[nxy],
            d[nxy + 1],
            d[nxy + nx],
            d[nxy + nx + 1],
        ];
        (c, [fx, fy, fz])
    }

    /// Trilinear interpolation at world point p (p clamped into the grid box):
    /// `Σ c_ijk · wx_i · wy_j · wz_k` with weights `(1 - f, f)` of the fractional grid coordinates in the cell.
    /// Never allocates; a NaN coordinate is treated as the min face (the result is finite).
    #[inline]
    pub fn value(&self, p: Vec3A) -> f32 {
        let (c, [fx, fy, fz]) = self.corners(p);
        let x00 = lerp(c[0], c[1], fx);
        let x10 = lerp(c[2], c[3], fx);
        let x01 = lerp(c[4], c[5], fx);
        let x11 = lerp(c[6], c[7], fx);
        lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz)
    }

    /// Value and the exact gradient of the trilinear interpolant (world units) at p. p is clamped like in
    /// [`Volume::value`], and the gradient is that of the cell containing the clamped point (on a cell face the
    /// cell above is used, except at the max face): e.g. `∂v/∂x = lerp_yz(c1·· − c0··) / spacing_x`.
    #[inline]
    pub fn value_grad(&self, p: Vec3A) -> (f32, Vec3A) {
        let (c, [fx, fy, fz]) = self.corners(p);
        let x00 = lerp(c[0], c[1], fx);
        let x10 = lerp(c[2], c[3], fx);
        let x01 = lerp(c[4], c[5], fx);
        let x11 = lerp(c[6], c[7], fx);
        let y0 = lerp(x00, x10, fy);
        let y1 = lerp(x01, x11, fy);
        let v = lerp(y0, y1, fz);
        let dx0 = lerp(c[1] - c[0], c[3] - c[2], fy);
        let dx1 = lerp(c[5] - c[4], c[7] - c[6], fy);
        let dx = lerp(dx0, dx1, fz);
        let dy = lerp(x10 - x00, x11 - x01, fz);
        let dz = y1 - y0;
        (v, Vec3A::new(dx, dy, dz) * self.inv_spacing)
    }

    /// Clamped grid-coordinate intervals `[a, b]` per axis of the world box (corners in any order).
    fn grid_box(&self, bmin: Vec3A, bmax: Vec3A) -> [(f32, f32); 3] {
        let (g0, g1) = (self.grid(bmin), self.grid(bmax));
        [0, 1, 2].map(|a| (g0[a].min(g1[a]), g0[a].max(g1[a])))
    }

    /// Node index range `[floor(a), ceil(b)]` per axis: the nodes whose samples the interpolant over `[a, b]` depends
    /// on (a box on a node plane only depends on that plane's nodes).
    fn node_range(&self, gb: [(f32, f32); 3]) -> [(usize, usize); 3] {
        [0, 1, 2].map(|a| {
            let n = self.dims[a];
            let lo = (gb[a].0.floor() as usize).min(n - 1);
            let hi = (gb[a].1.ceil() as usize).clamp(lo, n - 1);
            (lo, hi)
        })
    }

    /// Conservative bounds (lo, hi) of the interpolant over the world box [bmin, bmax] (clamped to the grid):
    /// min and max of all samples of the cells the box touches (exact for trilinear interpolation, since the
    /// interpolant is a convex combination of those samples; nodes are `floor(g_min) ..= ceil(g_max)` per axis in grid
    /// coordinates `g`). Up to the rounding of [`Volume::value`] (an ulp or so).
    pub fn range(&self, bmin: Vec3A, bmax: Vec3A) -> (f32, f32) {
        let [(i0, i1), (j0, j1), (k0, k1)] = self.node_range(self.grid_box(bmin, bmax));
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        let nx = self.dims[0];
        for k in k0..=k1 {
            for j in j0..=j1 {
                let row = nx * j + self.nxy * k;
                for &v in &self.data[row + i0..=row + i1] {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        (lo, hi)
    }

    /// Upper bound of ‖∇‖ of the interpolant over the box: sqrt(gx²+gy²+gz²) where gx is the largest
    /// |v\[i+1,j,k\] − v\[i,j,k\]| / spacing_x over the cells touched, etc. (each partial derivative is a bilinear blend
    /// of its cell's four edge differences, so it is bounded by the largest of them). Along an axis the edges are
    /// those of the cells overlapping the box's interior (`floor(a) ..= ceil(b) − 1`, at least one); across it the
    /// nodes `floor(a) ..= ceil(b)`. This is a Lipschitz constant of [`Volume::value`] over the box.
    pub fn grad_bound(&self, bmin: Vec3A, bmax: Vec3A) -> f32 {
        let gb = self.grid_box(bmin, bmax);
        let nodes = self.node_range(gb);
        let edges = [0, 1, 2].map(|a| {
            let n = self.dims[a];
            let lo = (gb[a].0.floor() as usize).min(n - 2);
            let hi = ((gb[a].1.ceil() as usize).saturating_sub(1)).clamp(lo, n - 2);
            (lo, hi)
        });
        let nx = self.dims[0];
        let strides = [1, nx, self.nxy];
        let mut g = [0.0f32; 3];
        for (axis, ga) in g.iter_mut().enumerate() {
            let mut r = nodes;
            r[axis] = edges[axis];
            let s = strides[axis];
            let mut m = 0.0f32;
            for k in r[2].0..=r[2].1 {
                for j in r[1].0..=r[1].1 {
                    let row = nx * j + self.nxy * k;
                    for idx in row + r[0].0..=row + r[0].1 {
                        m = m.max((self.data[idx + s] - self.data[idx]).abs());
                    }
                }
            }
            *ga = m * self.inv_spacing[axis];
        }
        (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt()
    }

    /// Approximate heap bytes (the samples plus the struct).
    pub fn memory_bytes(&self) -> usize {
        self.data.capacity() * std::mem::size_of::<f32>() + std::mem::size_of::<Self>()
    }
}

mod nrrd;
pub use nrrd::write_nrrd;

#[cfg(test)]
mod tests;
