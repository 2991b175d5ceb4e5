//! Tests of the voxel volume: interpolation, bounds, raw and NRRD files.

use super::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// SplitMix64: a tiny deterministic PRNG for tests.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    fn vec(&mut self, lo: Vec3A, hi: Vec3A) -> Vec3A {
        Vec3A::new(self.range(lo.x, hi.x), self.range(lo.y, hi.y), self.range(lo.z, hi.z))
    }
}

/// A unique temp file path, removed when dropped.
struct TempFile(PathBuf);
impl TempFile {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        TempFile(std::env::temp_dir().join(format!("lancer-volume-{}-{n}-{tag}", std::process::id())))
    }
    fn write(tag: &str, bytes: &[u8]) -> Self {
        let t = Self::new(tag);
        std::fs::write(&t.0, bytes).unwrap();
        t
    }
}
impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn random_volume(seed: u64, dims: [usize; 3]) -> Volume {
    let mut rng = Rng(seed);
    let data = (0..dims.iter().product::<usize>())
        .map(|_| rng.range(-1.0, 1.0))
        .collect();
    Volume::new(dims, data, Vec3A::new(-1.0, -0.5, 0.25), Vec3A::new(1.0, 2.0, 1.0)).unwrap()
}

fn linear_volume(dims: [usize; 3], min: Vec3A, max: Vec3A, f: impl Fn(Vec3A) -> f32) -> Volume {
    let s = (max - min) / Vec3A::new((dims[0] - 1) as f32, (dims[1] - 1) as f32, (dims[2] - 1) as f32);
    let mut data = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                data.push(f(min + s * Vec3A::new(i as f32, j as f32, k as f32)));
            }
        }
    }
    Volume::new(dims, data, min, max).unwrap()
}

fn assert_err(r: Result<impl fmt::Debug, VolumeError>, parts: &[&str]) {
    let e = r.expect_err("expected an error").0;
    for p in parts {
        assert!(e.contains(p), "error {e:?} should contain {p:?}");
    }
}

#[test]
fn new_validates() {
    let (lo, hi) = (Vec3A::ZERO, Vec3A::ONE);
    assert!(Volume::new([2, 2, 2], vec![0.0; 8], lo, hi).is_ok());
    assert_err(Volume::new([1, 2, 2], vec![0.0; 4], lo, hi), &["at least 2"]);
    assert_err(Volume::new([2, 2, 2], vec![0.0; 7], lo, hi), &["8 samples", "got 7"]);
    assert_err(Volume::new([2, 2, 2], vec![0.0; 8], hi, lo), &["min < max"]);
    assert_err(
        Volume::new([2, 2, 2], vec![0.0; 8], lo, Vec3A::new(1.0, f32::NAN, 1.0)),
        &["finite"],
    );
    let mut d = vec![0.0; 8];
    d[6] = f32::INFINITY;
    assert_err(
        Volume::new([2, 2, 2], d, lo, hi),
        &["sample 6", "x 0, y 1, z 1", "infinite"],
    );
    assert_err(Volume::new([usize::MAX, 2, 2], vec![], lo, hi), &["too many"]);
}

#[test]
fn value_reproduces_nodes() {
    let v = random_volume(1, [5, 4, 3]);
    let s = v.spacing();
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..5 {
                let p = v.min() + s * Vec3A::new(i as f32, j as f32, k as f32);
                let (a, b) = (v.value(p), v.sample(i, j, k));
                assert!((a - b).abs() < 1e-6, "node {i},{j},{k}: {a} vs {b}");
                assert!((v.value_grad(p).0 - b).abs() < 1e-6);
            }
        }
    }
    // the max corner exactly, and the min corner
    assert!((v.value(v.max()) - v.sample(4, 3, 2)).abs() < 1e-6);
    assert_eq!(v.value(v.min()), v.sample(0, 0, 0));
}

#[test]
fn linear_field_exact() {
    let (min, max) = (Vec3A::new(-2.0, 0.5, -1.0), Vec3A::new(3.0, 1.5, 4.0));
    let g = Vec3A::new(0.7, -1.3, 0.25);
    let f = |p: Vec3A| g.dot(p) + 0.5;
    let v = linear_volume([6, 3, 9], min, max, f);
    let mut rng = Rng(7);
    for _ in 0..2000 {
        let p = rng.vec(min, max);
        let (val, grad) = v.value_grad(p);
        assert!((v.value(p) - f(p)).abs() < 1e-5, "value at {p}");
        assert!((val - f(p)).abs() < 1e-5);
        assert!((grad - g).abs().max_element() < 1e-4, "grad {grad} at {p}");
    }
}

#[test]
fn clamping_and_nan_never_panic() {
    let v = random_volume(2, [4, 5, 6]);
    let (lo, hi) = v.range(v.min(), v.max());
    let far = [
        Vec3A::splat(1e30),
        Vec3A::splat(-1e30),
        Vec3A::splat(f32::INFINITY),
        Vec3A::splat(f32::NEG_INFINITY),
        Vec3A::new(f32::NAN, 0.0, 0.0),
        Vec3A::splat(f32::NAN),
        v.max(),
        v.max() + Vec3A::splat(1e-3),
    ];
    for p in far {
        let a = v.value(p);
        let (b, g) = v.value_grad(p);
        assert!(a.is_finite() && b.is_finite() && g.is_finite(), "at {p}");
        assert!(a >= lo && a <= hi);
    }
    // outside the box the value is that of the clamped point
    let inside = Vec3A::new(0.3, v.max().y, 0.5);
    assert_eq!(v.value(inside + Vec3A::Y * 10.0), v.value(inside));
    // NaN boxes do not panic either
    let _ = v.range(Vec3A::splat(f32::NAN), Vec3A::splat(f32::NAN));
    let _ = v.grad_bound(Vec3A::splat(f32::NAN), Vec3A::splat(f32::INFINITY));
}

#[test]
fn gradient_matches_central_differences() {
    let v = random_volume(3, [7, 6, 5]);
    let s = v.spacing();
    let mut rng = Rng(11);
    for _ in 0..500 {
        // a point well inside a random cell, so that p ± h stays in it
        let c = Vec3A::new(
            rng.range(0.0, 6.0).floor(),
            rng.range(0.0, 5.0).floor(),
            rng.range(0.0, 4.0).floor(),
        );
        let f = Vec3A::new(rng.range(0.1, 0.9), rng.range(0.1, 0.9), rng.range(0.1, 0.9));
        let p = v.min() + s * (c + f);
        let (_, g) = v.value_grad(p);
        let h = s * 1e-2;
        let num = Vec3A::new(
            (v.value(p + Vec3A::X * h.x) - v.value(p - Vec3A::X * h.x)) / (2.0 * h.x),
            (v.value(p + Vec3A::Y * h.y) - v.value(p - Vec3A::Y * h.y)) / (2.0 * h.y),
            (v.value(p + Vec3A::Z * h.z) - v.value(p - Vec3A::Z * h.z)) / (2.0 * h.z),
        );
        let tol = 2e-3 * (1.0 + g.length());
        assert!((num - g).abs().max_element() < tol, "grad {g} vs numeric {num} at {p}");
    }
}

#[test]
fn range_and_grad_bound_are_true_bounds() {
    let v = random_volume(4, [9, 7, 8]);
    let (vmin, vmax) = (v.min(), v.max());
    let ext = vmax - vmin;
    let mut rng = Rng(5);
    for case in 0..300 {
        // boxes of every size, some sticking out of the grid, some on node planes
        let scale = [0.02, 0.2, 0.6, 1.3][case % 4];
        let a = rng.vec(vmin - ext * 0.2, vmax);
        let b = a + rng.vec(Vec3A::ZERO, ext * scale);
        let (lo, hi) = v.range(a, b);
        let l = v.grad_bound(a, b);
        assert!(lo <= hi && l.is_finite() && l >= 0.0);
        let eps = 1e-5;
        let mut pts: Vec<Vec3A> = (0..200).map(|_| rng.vec(a, b)).collect();
        pts.extend([a, b, Vec3A::new(a.x, b.y, a.z), Vec3A::new(b.x, a.y, b.z)]);
        for &p in &pts {
            let (val, g) = v.value_grad(p);
            assert!(
                val >= lo - eps && val <= hi + eps,
                "value {val} outside [{lo}, {hi}] in box {a}..{b}"
            );
            assert!(
                g.length() <= l * (1.0 + eps) + eps,
                "‖∇‖ {} > bound {l} in box {a}..{b}",
                g.length()
            );
        }
        // Lipschitz: |v(p) - v(q)| ≤ L |p - q| for pairs in the box
        for w in pts.windows(2) {
            let d = (v.value(w[0]) - v.value(w[1])).abs();
            assert!(
                d <= l * (w[0] - w[1]).length() * (1.0 + eps) + eps,
                "Lipschitz violated in box {a}..{b}"
            );
        }
    }
    // the whole box: exact range of the samples, and the bound covers every cell's gradient
    let (lo, hi) = v.range(vmin, vmax);
    let all_min = v.data().iter().copied().fold(f32::INFINITY, f32::min);
    let all_max = v.data().iter().copied().fold(f32::NEG_INFINITY, f32::max);
    assert_eq!((lo, hi), (all_min, all_max));
    // a box inside one cell sees only that cell's 8 samples
    let s = v.spacing();
    let p = vmin + s * Vec3A::new(2.25, 3.5, 1.75);
    let (lo, hi) = v.range(p, p + s * 0.1);
    let corner: Vec<f32> = (0..8)
        .map(|c| v.sample(2 + (c & 1), 3 + ((c >> 1) & 1), 1 + (c >> 2)))
        .collect();
    assert_eq!(lo, corner.iter().copied().fold(f32::INFINITY, f32::min));
    assert_eq!(hi, corner.iter().copied().fold(f32::NEG_INFINITY, f32::max));
    // a linear field: the bound is the exact gradient norm
    let g = Vec3A::new(1.0, -2.0, 0.5);
    let lin = linear_volume([5, 5, 5], Vec3A::ZERO, Vec3A::ONE, |p| g.dot(p));
    let l = lin.grad_bound(Vec3A::splat(0.1), Vec3A::splat(0.6));
    assert!((l - g.length()).abs() < 1e-4, "{l} vs {}", g.length());
}

fn raw_bytes(data: &[f32], dtype: VoxelType, big: bool) -> Vec<u8> {
    let mut out = Vec::new();
    for &v in data {
        match (dtype, big) {
            (VoxelType::U8, _) => out.push(v as u8),
            (VoxelType::U16, false) => out.extend((v as u16).to_le_bytes()),
            (VoxelType::U16, true) => out.extend((v as u16).to_be_bytes()),
            (VoxelType::F32, false) => out.extend(v.to_le_bytes()),
            (VoxelType::F32, true) => out.extend(v.to_be_bytes()),
        }
    }
    out
}

#[test]
fn raw_round_trip() {
    let dims = [3, 4, 5];
    let (min, max) = (Vec3A::new(-1.0, -2.0, -3.0), Vec3A::new(1.0, 2.0, 3.0));
    let mut rng = Rng(9);
    for dtype in [VoxelType::U8, VoxelType::U16, VoxelType::F32] {
        for big in [false, true] {
            let data: Vec<f32> = (0..60)
                .map(|_| match dtype {
                    VoxelType::U8 => (rng.next_u64() % 256) as f32,
                    VoxelType::U16 => (rng.next_u64() % 65536) as f32,
                    VoxelType::F32 => rng.range(-1e3, 1e3),
                })
                .collect();
            let f = TempFile::write("rt.raw", &raw_bytes(&data, dtype, big));
            let v = Volume::read_raw(&f.0, dims, dtype, big, min, max).unwrap();
            assert_eq!(v.data(), &data[..], "{dtype:?} big={big}");
            assert_eq!((v.dims(), v.min(), v.max()), (dims, min, max));
            assert!(v.memory_bytes() >= 60 * 4);
            // the other byte order is different data (and for f32 may even hold NaN): never panics
            let _ = Volume::read_raw(&f.0, dims, dtype, !big, min, max);
        }
    }
}

#[test]
fn raw_errors() {
    let (min, max) = (Vec3A::ZERO, Vec3A::ONE);
    let f = TempFile::write("ct.raw", &[0u8; 1000]);
    let name = f.0.display().to_string();
    assert_err(
        Volume::read_raw(&f.0, [64, 64, 64], VoxelType::U8, false, min, max),
        &[
            &name,
            "expected 262144 bytes for 64 × 64 × 64 u8 samples, the file has 1000 bytes",
        ],
    );
    assert_err(
        Volume::read_raw(&f.0, [10, 10, 10], VoxelType::U16, false, min, max),
        &["2000 bytes", "u16"],
    );
    // too many samples: rejected before any allocation or read
    assert_err(
        Volume::read_raw(&f.0, [1 << 10, 1 << 10, 1 << 9], VoxelType::F32, false, min, max),
        &[&name, "too many", "268,435,456", "--limit voxels=N"],
    );
    assert_err(
        Volume::read_raw(&f.0, [usize::MAX / 2, 3, 3], VoxelType::F32, false, min, max),
        &["too many"],
    );
    assert_err(
        Volume::read_raw(&f.0, [1000, 1, 1], VoxelType::U8, false, min, max),
        &["at least 2"],
    );
    // NaN sample names its index and position
    let mut data = vec![0.5f32; 24];
    data[17] = f32::NAN;
    let g = TempFile::write("nan.raw", &raw_bytes(&data, VoxelType::F32, true));
    assert_err(
        Volume::read_raw(&g.0, [2, 3, 4], VoxelType::F32, true, min, max),
        &["sample 17", "x 1, y 2, z 2", "NaN"],
    );
    let missing = TempFile::new("missing.raw");
    assert_err(
        Volume::read_raw(&missing.0, [2, 2, 2], VoxelType::U8, false, min, max),
        &["cannot open"],
    );
    assert_err(
        Volume::read_raw(&f.0, [10, 10, 10], VoxelType::U8, false, max, min),
        &["min < max"],
    );
}

#[test]
fn flip_axis_matches_reference() {
    for dims in [[3, 4, 5], [4, 5, 2], [2, 3, 3]] {
        let data: Vec<f32> = (0..dims.iter().product::<usize>()).map(|i| i as f32).collect();
        for axis in 0..3 {
            let mut flipped = data.clone();
            flip_axis(&mut flipped, dims, axis);
            for k in 0..dims[2] {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        let mut src = [i, j, k];
                        src[axis] = dims[axis] - 1 - src[axis];
                        let at = |[x, y, z]: [usize; 3]| x + dims[0] * (y + dims[1] * z);
                        assert_eq!(flipped[at([i, j, k])], data[at(src)], "dims {dims:?} axis {axis}");
                    }
                }
            }
        }
    }
    let v = random_volume(1, [2, 2, 2]);
    let dbg = format!("{v:?}");
    assert!(dbg.contains("samples: 8") && dbg.len() < 200, "{dbg}");
}

#[test]
fn nrrd_round_trip() {
    let v = random_volume(12, [4, 3, 5]);
    let f = TempFile::new("rt.nrrd");
    write_nrrd(&f.0, &v, VoxelType::F32).unwrap();
    let (w, given) = Volume::read_nrrd_geometry(&f.0, None).unwrap();
    assert!(given);
    assert_eq!(w.data(), v.data());
    assert_eq!(w.dims(), v.dims());
    assert!(
        (w.min() - v.min()).abs().max_element() < 1e-6,
        "{} vs {}",
        w.min(),
        v.min()
    );
    assert!(
        (w.max() - v.max()).abs().max_element() < 1e-6,
        "{} vs {}",
        w.max(),
        v.max()
    );
    let text = std::fs::read(&f.0).unwrap();
    assert!(String::from_utf8_lossy(&text[..200]).contains("lancer"));

    // integer types: quantised clamp(v,0,1)·255 / ·65535
    let data: Vec<f32> = (0..60).map(|i| i as f32 / 40.0 - 0.2).collect();
    let q = Volume::new([3, 4, 5], data.clone(), Vec3A::ZERO, Vec3A::ONE).unwrap();
    for (dtype, scale) in [(VoxelType::U8, 255.0f32), (VoxelType::U16, 65535.0)] {
        write_nrrd(&f.0, &q, dtype).unwrap();
        let r = Volume::read_nrrd(&f.0, None).unwrap();
        for (a, b) in r.data().iter().zip(&data) {
            assert_eq!(*a, (b.clamp(0.0, 1.0) * scale).round());
        }
        assert!((r.max() - Vec3A::ONE).abs().max_element() < 1e-6);
    }
}

/// A NRRD file from header lines and data bytes.
fn nrrd(lines: &[&str], data: &[u8]) -> TempFile {
    let mut bytes = lines.join("\n").into_bytes();
    bytes.extend_from_slice(b"\n\n");
    bytes.extend_from_slice(data);
    TempFile::write("t.nrrd", &bytes)
}

const GOOD: [&str; 6] = [
    "NRRD0004",
    "# comment",
    "type: uint16",
    "dimension: 3",
    "sizes: 2 3 4",
    "endian: big",
];

fn header_with(replace: &str, with: Option<&str>) -> Vec<String> {
    let mut h: Vec<String> = GOOD.iter().map(|s| s.to_string()).collect();
    h.push("encoding: raw".into());
    h.retain(|l| !l.starts_with(replace) || replace.is_empty());
    if let Some(w) = with {
        h.push(w.to_string());
    }
    h
}

fn read_header(lines: &[String], data: &[u8]) -> Result<(Volume, bool), VolumeError> {
    let refs: Vec<&str> = lines.iter().map(|s| s.as_str()).collect();
    let f = nrrd(&refs, data);
    Volume::read_nrrd_geometry(&f.0, None)
}

#[test]
fn nrrd_reads_headers() {
    let data: Vec<u8> = (0..24u16).flat_map(|v| (v * 1000).to_be_bytes()).collect();
    // no geometry: unit spacing, or the fallback
    let (v, given) = read_header(&header_with("", Some("k:=v: x")), &data).unwrap();
    assert!(!given);
    assert_eq!((v.min(), v.max()), (Vec3A::ZERO, Vec3A::new(1.0, 2.0, 3.0)));
    assert_eq!(v.sample(1, 2, 3), 23000.0);
    let f = nrrd(
        &header_with("", None).iter().map(|s| s.as_str()).collect::<Vec<_>>(),
        &data,
    );
    let fb = (Vec3A::splat(-1.0), Vec3A::splat(1.0));
    let v = Volume::read_nrrd(&f.0, Some(fb)).unwrap();
    assert_eq!((v.min(), v.max()), fb);
    // spacings + origin
    let mut h = header_with("", Some("spacings: 0.5 1 2"));
    h.push("space origin: (1, 2, 3)".into());
    let (v, given) = read_header(&h, &data).unwrap();
    assert!(given);
    assert_eq!(
        (v.min(), v.max()),
        (Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(1.5, 4.0, 9.0))
    );
    // a negative direction flips that axis
    let mut h = header_with("", Some("space directions: (1,0,0) (0,-1,0) (0,0,1)"));
    h.push("space origin: (0,0,0)".into());
    h.push("space: left-posterior-superior".into());
    let (v, _) = read_header(&h, &data).unwrap();
    assert_eq!(
        (v.min(), v.max()),
        (Vec3A::new(0.0, -2.0, 0.0), Vec3A::new(1.0, 0.0, 3.0))
    );
    assert_eq!(v.sample(1, 0, 3), 23000.0);
    assert_eq!(v.sample(0, 2, 0), 0.0);
    // byte skip -1: data at the end of the file
    let mut padded = vec![7u8; 5];
    padded.extend(&data);
    let (v, _) = read_header(&header_with("", Some("byte skip: -1")), &padded).unwrap();
    assert_eq!(v.sample(1, 2, 3), 23000.0);
    let (v, _) = read_header(&header_with("", Some("byte skip: 5")), &padded).unwrap();
    assert_eq!(v.sample(1, 2, 3), 23000.0);
    // uint8 needs no endian; CRLF line ends are accepted
    let bytes = b"NRRD0005\r\ntype: unsigned char\r\ndimension: 3\r\nsizes: 2 2 2\r\nencoding: raw\r\n\r\n\x01\x02\x03\x04\x05\x06\x07\x08";
    let f = TempFile::write("crlf.nrrd", bytes);
    assert_eq!(Volume::read_nrrd(&f.0, None).unwrap().sample(1, 1, 1), 8.0);
}

#[test]
fn nrrd_broken_headers() {
    let data: Vec<u8> = vec![0; 48];
    let cases: Vec<(Vec<String>, Vec<u8>, Vec<&str>)> = vec![
        (
            header_with("", None),
            vec![0; 47],
            vec!["line 8", "expected 48 bytes", "found 47"],
        ),
        (header_with("", None), vec![0; 49], vec!["line 8", "found 49"]),
        (
            header_with("sizes", None),
            data.clone(),
            vec!["lines 1–7", "no \"sizes\""],
        ),
        (header_with("type", None), data.clone(), vec!["no \"type\""]),
        (header_with("encoding", None), data.clone(), vec!["no \"encoding\""]),
        (header_with("dimension", None), data.clone(), vec!["no \"dimension\""]),
        (
            header_with("endian", None),
            data.clone(),
            vec!["line 3", "no \"endian\""],
        ),
        (
            header_with("dimension", Some("dimension: 2")),
            data.clone(),
            vec!["line 7", "dimension 2"],
        ),
        (
            header_with("encoding", Some("encoding: gzip")),
            data.clone(),
            vec!["line 7", "unsupported encoding"],
        ),
        (
            header_with("sizes", Some("sizes: 2 3")),
            data.clone(),
            vec!["line 7", "expected 3 sizes, found 2"],
        ),
        (
            header_with("sizes", Some("sizes: 2 x 4")),
            data.clone(),
            vec!["line 7", "\"x\" is not a whole number"],
        ),
        (
            header_with("sizes", Some("sizes: 2 1 4")),
            data.clone(),
            vec!["line 7", "at least 2"],
        ),
        (
            header_with("sizes", Some("sizes: 4096 4096 4096")),
            data.clone(),
            vec!["line 7", "too many"],
        ),
        (
            header_with("dimension", Some("dimension: three")),
            data.clone(),
            vec!["line 7", "not a whole number"],
        ),
        (
            header_with("type", Some("type: double")),
            data.clone(),
            vec!["line 7", "unsupported type \"double\""],
        ),
        (
            header_with("endian", Some("endian: middle")),
            data.clone(),
            vec!["line 7", "little or big"],
        ),
        (
            header_with("", Some("spacings: 1 1e400 1")),
            data.clone(),
            vec!["line 8", "\"1e400\""],
        ),
        (
            header_with("", Some("spacings: 1 1")),
            data.clone(),
            vec!["line 8", "expected 3 numbers"],
        ),
        (
            header_with("", Some("space origin: 0 0 0")),
            data.clone(),
            vec!["line 8", "space origin"],
        ),
        (
            header_with("", Some("space directions: (1,0,0) (0,0,1) (0,1,0)")),
            data.clone(),
            vec!["line 8", "axis-aligned"],
        ),
        (
            header_with("", Some("space directions: none (0,1,0) (0,0,1)")),
            data.clone(),
            vec!["line 8", "axis 0"],
        ),
        (
            header_with("", Some("data file: ct.raw")),
            data.clone(),
            vec!["line 8", "detached"],
        ),
        (
            header_with("", Some("sizes: 2 3 4")),
            data.clone(),
            vec!["line 8", "twice"],
        ),
        (
            header_with("", Some("no colon here")),
            data.clone(),
            vec!["line 8", "field: value"],
        ),
        (
            header_with("", Some("byte skip: -2")),
            data.clone(),
            vec!["line 8", "byte skip"],
        ),
    ];
    for (lines, bytes, parts) in cases {
        let r = read_header(&lines, &bytes);
        let mut p = parts.clone();
        p.push("t.nrrd");
        assert_err(r, &p);
    }
    // magic, non-UTF-8, missing blank line, empty file
    let bad = |bytes: &[u8], parts: &[&str]| {
        let f = TempFile::write("bad.nrrd", bytes);
        assert_err(Volume::read_nrrd(&f.0, None), parts);
    };
    bad(b"P5 2 2\n", &["line 1", "not a NRRD file"]);
    bad(
        b"NRRD0004\ntype: uint8\nsizes: 2 2 \xff\xfe\n\n",
        &["line 3", "not valid UTF-8"],
    );
    bad(b"NRRD0004\ntype: uint8\ndimension: 3\n", &["line 4", "end of file"]);
    bad(b"NRRD0004\ntype: uint8\ndimension: 3", &["line 3", "end of file"]);
    bad(b"", &["line 1", "end of file"]);
    bad(&[0xffu8; 100_000], &["line 1"]);
    let missing = TempFile::new("missing.nrrd");
    assert_err(Volume::read_nrrd(&missing.0, None), &["missing.nrrd", "cannot open"]);
}
