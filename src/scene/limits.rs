//! What a scene may ask of the machine: the user-raisable [`Limits`] (checked while loading,
//! before the memory is allocated) and the memory budget ([`LoadOptions::max_memory`]).
//!
//! A scene file is untrusted input (downloaded scenes, render-farm queues): every count that
//! decides a large allocation — triangles, texture pixels, volume samples, film pixels,
//! photons, radiosity patches, expression size and nesting, CSG depth — has a default limit
//! here, and an error past it names the limit, the value found and the command-line option
//! that raises it (`--limit NAME=N`). Limits that come from the data formats themselves (u32
//! indices, the 16384-pixel film side, the fixed evaluation stack of expressions) are hard:
//! [`Limit::hard_max`], and their errors say so.
//!
//! ```
//! use lancer::scene::{Limit, Limits, LoadOptions};
//! let mut limits = Limits::default();
//! limits.set(Limit::Triangles, lancer::scene::parse_count("1e9").unwrap()).unwrap();
//! let opts = LoadOptions { limits, max_memory: None };
//! let scene = lancer::scene::load_file_with("scenes/cornell.toml".as_ref(), &opts);
//! # let _ = scene;
//! ```

use std::fmt;

/// One user-raisable limit, named on the command line as `--limit NAME=N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Limit {
    /// Triangles loaded, over the whole scene (a mesh file used by several shapes counts once).
    Triangles,
    /// Pixels of the scene's texture and environment images, all together.
    TexturePixels,
    /// Samples of the scene's volume grids, all together.
    Voxels,
    /// Pixels of the rendered image (width × height).
    FilmPixels,
    /// Photon paths a photon mapper traces per map (SPPM: per pass).
    Photons,
    /// Radiosity patches the scene may be cut into (the scene's `max_patches` may lower it).
    Patches,
    /// Patches of radiosity's `method = "matrix"`, which stores N² form factors.
    MatrixPatches,
    /// Operations of one implicit-surface expression once compiled.
    ExpressionOps,
    /// Nesting depth of one implicit-surface expression (a parenthesis counts twice).
    ExpressionDepth,
    /// Nesting depth of an sdf (CSG) tree.
    CsgDepth,
}

impl Limit {
    /// Every limit, in the order the documentation lists them.
    pub const ALL: [Limit; 10] = [
        Limit::Triangles,
        Limit::TexturePixels,
        Limit::Voxels,
        Limit::FilmPixels,
        Limit::Photons,
        Limit::Patches,
        Limit::MatrixPatches,
        Limit::ExpressionOps,
        Limit::ExpressionDepth,
        Limit::CsgDepth,
    ];

    /// The name on the command line (`--limit NAME=N`).
    pub fn name(self) -> &'static str {
        match self {
            Limit::Triangles => "triangles",
            Limit::TexturePixels => "texture_pixels",
            Limit::Voxels => "voxels",
            Limit::FilmPixels => "film_pixels",
            Limit::Photons => "photons",
            Limit::Patches => "patches",
            Limit::MatrixPatches => "matrix_patches",
            Limit::ExpressionOps => "expression_ops",
            Limit::ExpressionDepth => "expression_depth",
            Limit::CsgDepth => "csg_depth",
        }
    }

    /// The limit named `name`, or an error listing the valid names.
    pub fn from_name(name: &str) -> Result<Limit, String> {
        Limit::ALL.into_iter().find(|l| l.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Limit::ALL.iter().map(|l| l.name()).collect();
            format!("unknown limit `{name}`: expected one of {}", names.join(", "))
        })
    }

    /// The default value (what lancer accepted before limits could be raised).
    pub fn default_value(self) -> u64 {
        match self {
            Limit::Triangles => 1 << 28,
            Limit::TexturePixels => crate::image::MAX_IMAGE_PIXELS,
            Limit::Voxels => crate::shape::implicit::volume::MAX_SAMPLES as u64,
            Limit::FilmPixels => super::MAX_PIXELS,
            Limit::Photons => 10_000_000,
            Limit::Patches => 2_000_000,
            Limit::MatrixPatches => crate::integrator::radiosity::MAX_MATRIX_PATCHES as u64,
            Limit::ExpressionOps => crate::shape::implicit::program::MAX_OPS as u64,
            Limit::ExpressionDepth => crate::shape::implicit::expr::MAX_DEPTH as u64,
            Limit::CsgDepth => 32,
        }
    }

    /// The most the limit can be raised to, and why: beyond it the data no longer fit their
    /// representation (u32 indices and sizes, the film's 16384-pixel sides) or the loaders'
    /// recursion would risk the thread's stack.
    pub fn hard_max(self) -> (u64, &'static str) {
        match self {
            Limit::Triangles => (u64::MAX, "none"),
            Limit::TexturePixels => (crate::image::HARD_IMAGE_PIXELS, "image sizes are 32-bit"),
            Limit::Voxels => (
                1 << 34,
                "volumes are addressed with 64-bit offsets; beyond 2^34 samples is 64 GiB of floats",
            ),
            Limit::FilmPixels => (1 << 28, "the film's sides are at most 16384 pixels"),
            Limit::Photons => (super::photon_desc::MAX_PHOTONS as u64, "photon counts are 32-bit"),
            Limit::Patches => (1 << 31, "patch indices are 32-bit"),
            Limit::MatrixPatches => (1 << 20, "the matrix's N² form factors would not fit any machine"),
            Limit::ExpressionOps => (1 << 16, "the compiler recurses once per operation"),
            Limit::ExpressionDepth => (
                crate::shape::implicit::expr::HARD_MAX_DEPTH as u64,
                "the parser recurses once per level",
            ),
            Limit::CsgDepth => (
                super::implicit_desc::MAX_SDF_DEPTH as u64,
                "the tree is built and evaluated recursively",
            ),
        }
    }

    /// What it counts, for `--help` and errors.
    pub fn what(self) -> &'static str {
        match self {
            Limit::Triangles => "triangles loaded, the whole scene together",
            Limit::TexturePixels => "pixels of texture and environment images, all together",
            Limit::Voxels => "samples of volume grids, all together",
            Limit::FilmPixels => "pixels of the image (width × height)",
            Limit::Photons => "photon paths per photon map (SPPM: per pass)",
            Limit::Patches => "radiosity patches",
            Limit::MatrixPatches => "patches of radiosity's matrix method",
            Limit::ExpressionOps => "operations of one implicit-surface expression",
            Limit::ExpressionDepth => "nesting depth of one implicit-surface expression",
            Limit::CsgDepth => "nesting depth of an sdf (CSG) tree",
        }
    }

    /// The error for a count past this limit: `found` says what was found ("the scene has
    /// 3,000,000,000 triangles"), followed by the limit and how to raise it.
    pub fn exceeded(self, found: impl fmt::Display, limit: u64) -> String {
        format!(
            "{found}, more than the limit of {} (raise it with --limit {}=N)",
            grouped(limit),
            self.name()
        )
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error for a count past a hard (format) limit, which no option raises.
pub fn format_limit(found: impl fmt::Display, limit: u64, why: &str) -> String {
    format!(
        "{found}, more than the format limit of {} ({why}; no option raises it)",
        grouped(limit)
    )
}

/// `n` with thousands separated by commas: 268,435,456.
pub fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A byte count for people: 1.5 GiB, 300 MiB, 12 KiB, 512 B.
pub fn bytes(n: u64) -> String {
    const UNITS: [(&str, u64); 4] = [("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (unit, size) in UNITS {
        if n >= size {
            let v = n as f64 / size as f64;
            return if v < 10.0 {
                format!("{v:.1} {unit}")
            } else {
                format!("{v:.0} {unit}")
            };
        }
    }
    format!("{n} B")
}

/// The user-raisable limits of one load, [`Limit::default_value`] each by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// [`Limit::Triangles`].
    pub triangles: u64,
    /// [`Limit::TexturePixels`].
    pub texture_pixels: u64,
    /// [`Limit::Voxels`].
    pub voxels: u64,
    /// [`Limit::FilmPixels`].
    pub film_pixels: u64,
    /// [`Limit::Photons`].
    pub photons: u64,
    /// [`Limit::Patches`].
    pub patches: u64,
    /// [`Limit::MatrixPatches`].
    pub matrix_patches: u64,
    /// [`Limit::ExpressionOps`].
    pub expression_ops: u64,
    /// [`Limit::ExpressionDepth`].
    pub expression_depth: u64,
    /// [`Limit::CsgDepth`].
    pub csg_depth: u64,
}

impl Default for Limits {
    fn default() -> Self {
        let mut l = Limits {
            triangles: 0,
            texture_pixels: 0,
            voxels: 0,
            film_pixels: 0,
            photons: 0,
            patches: 0,
            matrix_patches: 0,
            expression_ops: 0,
            expression_depth: 0,
            csg_depth: 0,
        };
        for limit in Limit::ALL {
            *l.slot(limit) = limit.default_value();
        }
        l
    }
}

impl Limits {
    fn slot(&mut self, limit: Limit) -> &mut u64 {
        match limit {
            Limit::Triangles => &mut self.triangles,
            Limit::TexturePixels => &mut self.texture_pixels,
            Limit::Voxels => &mut self.voxels,
            Limit::FilmPixels => &mut self.film_pixels,
            Limit::Photons => &mut self.photons,
            Limit::Patches => &mut self.patches,
            Limit::MatrixPatches => &mut self.matrix_patches,
            Limit::ExpressionOps => &mut self.expression_ops,
            Limit::ExpressionDepth => &mut self.expression_depth,
            Limit::CsgDepth => &mut self.csg_depth,
        }
    }

    /// The value of `limit`.
    pub fn get(&self, limit: Limit) -> u64 {
        let mut copy = *self;
        *copy.slot(limit)
    }

    /// Sets `limit` to `value`: an error for 0 or a value past [`Limit::hard_max`].
    pub fn set(&mut self, limit: Limit, value: u64) -> Result<(), String> {
        let (max, why) = limit.hard_max();
        if value == 0 {
            return Err(format!("--limit {limit}=0: a limit must be at least 1"));
        }
        if value > max {
            return Err(format!(
                "--limit {limit}={}: at most {} ({why})",
                grouped(value),
                grouped(max)
            ));
        }
        *self.slot(limit) = value;
        Ok(())
    }

    /// Applies one `NAME=VALUE` of `--limit` (see [`parse_count`] for the values).
    pub fn apply(&mut self, arg: &str) -> Result<(), String> {
        let Some((name, value)) = arg.split_once('=') else {
            return Err(format!("--limit {arg}: expected NAME=VALUE, such as triangles=1e9"));
        };
        let limit = Limit::from_name(name.trim())?;
        let value = parse_count(value).map_err(|e| format!("--limit {name}={value}: {e}"))?;
        self.set(limit, value)
    }
}

/// How a scene is loaded: its [`Limits`] and memory budget. `LoadOptions::default()` is what
/// [`load_file`](super::load_file) uses: default limits, no memory budget.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// The limits on what the scene may ask for.
    pub limits: Limits,
    /// The most bytes that the scene's meshes, images and volumes may take while loading
    /// (checked from their headers, before they are read); `None`: no check.
    pub max_memory: Option<u64>,
}

/// What a scene has taken so far while it loads, against its [`LoadOptions`]: the counts the
/// limits are over the whole scene for, and the bytes of the large allocations.
#[derive(Clone, Debug, Default)]
pub(crate) struct Budget {
    /// The options of this load.
    pub opts: LoadOptions,
    /// Triangles loaded so far.
    pub triangles: u64,
    /// Texture and environment pixels so far.
    pub texture_pixels: u64,
    /// Volume samples so far.
    pub voxels: u64,
    /// Bytes of meshes, images and volumes so far (as estimated before loading them).
    pub bytes: u64,
}

/// Bytes one triangle and one vertex of a binary mesh (PLY, glTF) take at the peak of loading
/// it: the file's own bytes, the indices, the BVH's nodes and packed leaf blocks and its
/// builder's per-primitive bounds (measured: a 2·10⁶-triangle PLY peaks at 145 MiB).
pub(crate) const BINARY_MESH_BYTES: (u64, u64) = (64, 32);
/// The same for an OBJ file, whose text and `tobj`'s per-model copies come on top (measured:
/// the same mesh as OBJ peaks at 406 MiB).
pub(crate) const TEXT_MESH_BYTES: (u64, u64) = (176, 64);
/// Bytes one texture pixel takes at the peak of loading (decode buffer and linear RGB f32).
pub(crate) const BYTES_PER_TEXEL: u64 = 24;
/// Bytes one volume sample takes (f32; the bytes read are streamed).
pub(crate) const BYTES_PER_VOXEL: u64 = 4;

impl Budget {
    /// A budget for a load with `opts`.
    pub fn new(opts: &LoadOptions) -> Self {
        Budget {
            opts: *opts,
            ..Default::default()
        }
    }

    /// Refuses `more` bytes (for `what`, with its `terms` shown) past `--max-memory`.
    pub fn memory(&self, what: &str, more: u64, terms: &str) -> Result<(), String> {
        let Some(max) = self.opts.max_memory else {
            return Ok(());
        };
        let total = self.bytes.saturating_add(more);
        if total <= max {
            return Ok(());
        }
        let before = match self.bytes {
            0 => String::new(),
            b => format!(" on top of the {} loaded before", bytes(b)),
        };
        Err(format!(
            "{what} needs about {} ({terms}){before}, more than --max-memory {} allows (raise it with --max-memory SIZE)",
            bytes(more),
            bytes(max)
        ))
    }

    /// Checks a mesh of `t` triangles and `v` vertices before it is allocated; `text` for an
    /// OBJ file, which takes more memory while it loads.
    pub fn check_mesh(&self, t: u64, v: u64, text: bool) -> Result<(), String> {
        let limit = self.opts.limits.triangles;
        let total = self.triangles.saturating_add(t);
        if total > limit {
            let found = match self.triangles {
                0 => format!("the scene has {} triangles", grouped(total)),
                before => format!(
                    "the scene has {} triangles ({} in this file, {} before)",
                    grouped(total),
                    grouped(t),
                    grouped(before)
                ),
            };
            return Err(Limit::Triangles.exceeded(found, limit));
        }
        let (bt, bv) = if text { TEXT_MESH_BYTES } else { BINARY_MESH_BYTES };
        let terms = format!("{} triangles × {bt} B + {} vertices × {bv} B", grouped(t), grouped(v));
        let need = t.saturating_mul(bt).saturating_add(v.saturating_mul(bv));
        self.memory("loading the mesh", need, &terms)
    }

    /// Counts a mesh once loaded (what it keeps: about the binary loading figures).
    pub fn add_mesh(&mut self, t: u64, v: u64) {
        self.triangles += t;
        self.bytes += t * BINARY_MESH_BYTES.0 + v * BINARY_MESH_BYTES.1;
    }

    /// Checks an image of `w` × `h` pixels before it is allocated.
    pub fn check_image(&self, w: u64, h: u64) -> Result<(), String> {
        let limit = self.opts.limits.texture_pixels;
        let n = w * h;
        let total = self.texture_pixels.saturating_add(n);
        if total > limit {
            let found = match self.texture_pixels {
                0 => format!("the scene's images have {} pixels", grouped(total)),
                before => format!(
                    "the scene's images have {} pixels ({} before this one)",
                    grouped(total),
                    grouped(before)
                ),
            };
            return Err(Limit::TexturePixels.exceeded(found, limit));
        }
        let terms = format!("{} pixels × {BYTES_PER_TEXEL} B", grouped(n));
        self.memory("loading the image", n.saturating_mul(BYTES_PER_TEXEL), &terms)
    }

    /// Counts an image once loaded.
    pub fn add_image(&mut self, w: u64, h: u64) {
        self.texture_pixels += w * h;
        self.bytes += w * h * BYTES_PER_TEXEL;
    }

    /// Checks a volume of `n` samples before it is allocated.
    pub fn check_volume(&self, n: u64) -> Result<(), String> {
        let limit = self.opts.limits.voxels;
        let total = self.voxels.saturating_add(n);
        if total > limit {
            let found = match self.voxels {
                0 => format!("the scene's volumes have {} samples", grouped(total)),
                before => format!(
                    "the scene's volumes have {} samples ({} before this one)",
                    grouped(total),
                    grouped(before)
                ),
            };
            return Err(Limit::Voxels.exceeded(found, limit));
        }
        let terms = format!("{} samples × {BYTES_PER_VOXEL} B", grouped(n));
        self.memory("loading the volume", n.saturating_mul(BYTES_PER_VOXEL), &terms)
    }

    /// Counts a volume once loaded.
    pub fn add_volume(&mut self, n: u64) {
        self.voxels += n;
        self.bytes += n * BYTES_PER_VOXEL;
    }
}

/// A count for `--limit`: a whole number written plainly (`268435456`, `268_435_456`), in
/// scientific notation (`1e9`, `2.5e6`) or as a power (`2^31`); at least 1.
pub fn parse_count(s: &str) -> Result<u64, String> {
    let t: String = s.trim().chars().filter(|&c| c != '_').collect();
    let bad = || {
        format!(
            "expected a whole number such as 1000000, 1e9 or 2^31, found `{}`",
            s.trim()
        )
    };
    if t.is_empty() {
        return Err(bad());
    }
    let v = if let Some((base, exp)) = t.split_once('^') {
        let base: u64 = base.parse().map_err(|_| bad())?;
        let exp: u32 = exp.parse().map_err(|_| bad())?;
        base.checked_pow(exp)
            .ok_or_else(|| format!("`{}` is too large", s.trim()))?
    } else if t.bytes().all(|b| b.is_ascii_digit()) {
        t.parse().map_err(|_| format!("`{}` is too large", s.trim()))?
    } else if t.contains(['e', 'E']) {
        let f: f64 = t.parse().map_err(|_| bad())?;
        if !(f.is_finite() && f >= 0.0 && f.fract() == 0.0) {
            return Err(bad());
        }
        if f >= u64::MAX as f64 {
            return Err(format!("`{}` is too large", s.trim()));
        }
        f as u64
    } else {
        return Err(bad());
    };
    if v == 0 {
        return Err("a limit must be at least 1".to_string());
    }
    Ok(v)
}

/// A memory size for `--max-memory`: bytes (`1000000`), or a number with a binary unit, `K`,
/// `M`, `G` or `T` (`512M`, `1.5G`; `KiB`, `MB`, `GB`… mean the same powers of 1024).
pub fn parse_memory(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let bad = || format!("expected a memory size such as 8G, 512M or 1000000 (bytes), found `{t}`");
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let scale: u64 = match unit.to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(bad()),
    };
    let v: f64 = number.trim().parse().map_err(|_| bad())?;
    let total = v * scale as f64;
    if !(total.is_finite() && total >= 1.0) {
        return Err(bad());
    }
    if total >= u64::MAX as f64 {
        return Err(format!("`{t}` is too large"));
    }
    Ok(total as u64)
}

/// The memory this machine has available now (`MemAvailable` of `/proc/meminfo`), or `None`
/// when it cannot be read (then there is no default `--max-memory`).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    mem_available(&text)
}

/// `MemAvailable` of a `/proc/meminfo` text, in bytes.
fn mem_available(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let mut words = line.split_whitespace().skip(1);
    let n: u64 = words.next()?.parse().ok()?;
    match words.next() {
        Some("kB") | None => n.checked_mul(1024),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_parse_plain_scientific_and_powers() {
        assert_eq!(parse_count("268435456"), Ok(268_435_456));
        assert_eq!(parse_count(" 268_435_456 "), Ok(268_435_456));
        assert_eq!(parse_count("1e9"), Ok(1_000_000_000));
        assert_eq!(parse_count("2.5e6"), Ok(2_500_000));
        assert_eq!(parse_count("2^31"), Ok(1 << 31));
        assert_eq!(parse_count("10^6"), Ok(1_000_000));
        for bad in [
            "",
            "x",
            "1.5",
            "-3",
            "1e-3",
            "2^",
            "^3",
            "1e400",
            "2^64",
            "99999999999999999999",
            "1k",
        ] {
            assert!(parse_count(bad).is_err(), "{bad}");
        }
        assert!(parse_count("0").unwrap_err().contains("at least 1"));
    }

    #[test]
    fn memory_sizes_parse_with_binary_units() {
        assert_eq!(parse_memory("1000000"), Ok(1_000_000));
        assert_eq!(parse_memory("512M"), Ok(512 << 20));
        assert_eq!(parse_memory("8G"), Ok(8 << 30));
        assert_eq!(parse_memory("8GiB"), Ok(8 << 30));
        assert_eq!(parse_memory("1.5g"), Ok(3 << 29));
        assert_eq!(parse_memory("64k"), Ok(64 << 10));
        assert_eq!(parse_memory("2T"), Ok(2 << 40));
        for bad in ["", "G", "8X", "-1G", "0", "nanG", "1e30T"] {
            assert!(parse_memory(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn limits_are_set_by_name_within_their_hard_maximum() {
        let mut l = Limits::default();
        assert_eq!(l.triangles, 1 << 28);
        l.apply("triangles=1e9").unwrap();
        assert_eq!(l.get(Limit::Triangles), 1_000_000_000);
        l.apply("csg_depth = 64").unwrap();
        assert_eq!(l.csg_depth, 64);
        let e = l.apply("triangels=5").unwrap_err();
        assert!(
            e.contains("unknown limit `triangels`") && e.contains("texture_pixels, voxels"),
            "{e}"
        );
        assert!(l.apply("film_pixels=2^40").unwrap_err().contains("16384"));
        assert!(l.apply("photons").unwrap_err().contains("NAME=VALUE"));
        assert!(l.apply("photons=lots").unwrap_err().contains("whole number"));
        for limit in Limit::ALL {
            assert_eq!(Limit::from_name(limit.name()), Ok(limit));
            assert!(limit.default_value() <= limit.hard_max().0, "{limit}");
        }
    }

    #[test]
    fn messages_name_the_value_the_limit_and_the_option() {
        let m = Limit::Triangles.exceeded("the scene has 3,000,000,000 triangles", 1 << 28);
        assert_eq!(
            m,
            "the scene has 3,000,000,000 triangles, more than the limit of 268,435,456 (raise it with --limit triangles=N)"
        );
        assert!(format_limit("x", 1 << 31, "indices are u32").contains("format limit of 2,147,483,648"));
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1000), "1,000");
        assert_eq!(bytes(512), "512 B");
        assert_eq!(bytes(3 << 29), "1.5 GiB");
        assert_eq!(bytes(300 << 20), "300 MiB");
    }

    #[test]
    fn mem_available_is_read_in_kilobytes() {
        let text = "MemTotal:       24000000 kB\nMemFree:  1 kB\nMemAvailable:   23000000 kB\n";
        assert_eq!(mem_available(text), Some(23_000_000 * 1024));
        assert_eq!(mem_available("MemTotal: 5 kB\n"), None);
        assert_eq!(mem_available("MemAvailable: x kB\n"), None);
    }
}
