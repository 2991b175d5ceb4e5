//! NRRD files (<http://teem.sourceforge.net/nrrd/format.html>): the header parser, the reader and the writer.

use super::*;
use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, Read, Write};
use std::path::Path;

impl Volume {
    /// Reads a NRRD file (<http://teem.sourceforge.net/nrrd/format.html>); see [`Volume::read_nrrd_geometry`] for the
    /// supported subset. When the header gives no geometry, `fallback` (min, max) is used, and without a fallback the
    /// grid gets unit spacing from the origin (min = 0, max = dims − 1).
    pub fn read_nrrd(path: &Path, fallback: Option<(Vec3A, Vec3A)>) -> Result<Self, VolumeError> {
        Self::read_nrrd_geometry(path, fallback).map(|(vol, _)| vol)
    }

    /// [`Volume::read_nrrd`] with the caller's sample-count `check` (run on the header's `sizes`, before anything
    /// is allocated) instead of [`MAX_SAMPLES`].
    pub fn read_nrrd_checked(
        path: &Path,
        fallback: Option<(Vec3A, Vec3A)>,
        check: SampleCheck,
    ) -> Result<Self, VolumeError> {
        Self::read_nrrd_with(path, fallback, check).map(|(vol, _)| vol)
    }

    /// Reads a NRRD file and also returns whether the header gave its geometry (`true`) or `fallback` / unit spacing
    /// was used (`false`).
    ///
    /// Supported: magic "NRRD0001".."NRRD0005"; fields `type` (uchar/unsigned char/uint8/uint8_t,
    /// ushort/unsigned short/uint16/uint16_t, float), `dimension: 3`, `sizes`, `encoding: raw` (any other encoding
    /// is an "unsupported encoding" error), `endian` (little/big; required for multi-byte types), `byte skip`
    /// (≥ 0, or -1 for "data at the end of the file"), and geometry from `space origin` with axis-aligned
    /// `space directions` (a negative direction flips that axis so min < max) or from `spacings` (with
    /// `space origin`, else origin 0). Comments (`#`) and `key:=value` pairs are ignored, other fields too; the
    /// header ends at the first empty line. Detached headers (`data file`) are rejected. Errors name the file and
    /// the header line.
    pub fn read_nrrd_geometry(path: &Path, fallback: Option<(Vec3A, Vec3A)>) -> Result<(Self, bool), VolumeError> {
        Self::read_nrrd_with(path, fallback, &default_check)
    }

    fn read_nrrd_with(
        path: &Path,
        fallback: Option<(Vec3A, Vec3A)>,
        check: SampleCheck,
    ) -> Result<(Self, bool), VolumeError> {
        let name = path.display().to_string();
        let file = crate::files::open_regular(path).map_err(|e| err(&name, format_args!("cannot open: {e}")))?;
        let file_len = file
            .metadata()
            .map_err(|e| err(&name, format_args!("cannot read: {e}")))?
            .len();
        let mut reader = BufReader::new(file);
        let header = NrrdHeader::parse(&name, &mut reader, check)?;
        let n = header.dims.iter().product::<usize>();
        let expected = n * header.dtype.size();
        let after_header = file_len.saturating_sub(header.bytes);
        let ends = header.last_line;
        let describe = || format!("{} {} samples", dims_str(header.dims), header.type_name);
        if header.byte_skip >= 0 {
            let skip = header.byte_skip as u64;
            if after_header != skip + expected as u64 {
                return Err(err(
                    &name,
                    format_args!(
                        "line {ends}: expected {} bytes after the header for {} (byte skip {skip}), found \
                         {after_header} bytes",
                        skip + expected as u64,
                        describe()
                    ),
                ));
            }
            io::copy(&mut (&mut reader).take(skip), &mut io::sink())
                .map_err(|e| err(&name, format_args!("cannot read: {e}")))?;
        } else {
            // byte skip -1: the data are the last `expected` bytes of the file.
            if after_header < expected as u64 {
                return Err(err(
                    &name,
                    format_args!(
                        "line {ends}: expected at least {expected} bytes after the header for {}, found \
                         {after_header} bytes",
                        describe()
                    ),
                ));
            }
            io::copy(&mut (&mut reader).take(after_header - expected as u64), &mut io::sink())
                .map_err(|e| err(&name, format_args!("cannot read: {e}")))?;
        }
        let mut data = read_samples(&mut reader, n, header.dtype, header.big_endian).map_err(|e| {
            err(
                &name,
                format_args!("line {ends}: cannot read {expected} bytes of data after the header: {e}"),
            )
        })?;

        let dims = header.dims;
        let cells = Vec3A::new((dims[0] - 1) as f32, (dims[1] - 1) as f32, (dims[2] - 1) as f32);
        let (min, max, given) = match header.spacing {
            Some(spacing) => {
                let origin = header.origin.unwrap_or([0.0; 3]);
                let (mut lo, mut hi) = ([0.0f32; 3], [0.0f32; 3]);
                for a in 0..3 {
                    let end = origin[a] + (dims[a] - 1) as f64 * spacing[a];
                    if spacing[a] < 0.0 {
                        flip_axis(&mut data, dims, a);
                        (lo[a], hi[a]) = (end as f32, origin[a] as f32);
                    } else {
                        (lo[a], hi[a]) = (origin[a] as f32, end as f32);
                    }
                }
                (Vec3A::from_array(lo), Vec3A::from_array(hi), true)
            }
            None => match fallback {
                Some((lo, hi)) => (lo, hi, false),
                None => {
                    let origin = header
                        .origin
                        .map_or(Vec3A::ZERO, |o| Vec3A::new(o[0] as f32, o[1] as f32, o[2] as f32));
                    (origin, origin + cells, false)
                }
            },
        };
        Self::from_parts(&name, dims, data, min, max).map(|v| (v, given))
    }
}

/// The parsed part of a NRRD header that the reader uses.
struct NrrdHeader {
    dims: [usize; 3],
    dtype: VoxelType,
    /// The `type:` value as written, for messages.
    type_name: String,
    big_endian: bool,
    byte_skip: i64,
    /// Per-axis spacing (signed) when the header gives geometry.
    spacing: Option<[f64; 3]>,
    origin: Option<[f64; 3]>,
    /// Header length in bytes, including the empty line.
    bytes: u64,
    /// Line number of the empty line that ends the header.
    last_line: usize,
}

/// Parses a NRRD vector "(x,y,z)" (spaces allowed around the numbers).
fn parse_vector(s: &str) -> Option<[f64; 3]> {
    let inner = s.trim().strip_prefix('(')?.strip_suffix(')')?;
    let mut out = [0.0; 3];
    let mut parts = inner.split(',');
    for o in &mut out {
        *o = parts.next()?.trim().parse::<f64>().ok().filter(|v| v.is_finite())?;
    }
    parts.next().is_none().then_some(out)
}

/// Splits a list of NRRD vectors "(..) (..) (..)" into the text of each vector (or a bare word like "none").
fn split_vectors(s: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = s.trim();
    while !rest.is_empty() {
        let end = if rest.starts_with('(') {
            rest.find(')').map_or(rest.len(), |e| e + 1)
        } else {
            rest.find(char::is_whitespace).unwrap_or(rest.len())
        };
        out.push(&rest[..end]);
        rest = rest[end..].trim_start();
    }
    out
}

impl NrrdHeader {
    fn parse(name: &str, reader: &mut impl BufRead, check: SampleCheck) -> Result<Self, VolumeError> {
        const MAX_LINE: u64 = 1 << 16;
        const MAX_LINES: usize = 10_000;
        let mut line_no = 0usize;
        let mut bytes = 0u64;
        let mut buf = Vec::new();
        // Field values with the line they came from.
        let mut dimension: Option<(usize, usize)> = None;
        let mut sizes: Option<([usize; 3], usize)> = None;
        let mut dtype: Option<(VoxelType, String, usize)> = None;
        let mut encoding: Option<usize> = None;
        let mut endian: Option<(bool, usize)> = None;
        let mut byte_skip = 0i64;
        let mut directions: Option<([f64; 3], usize)> = None;
        let mut spacings: Option<([f64; 3], usize)> = None;
        let mut origin: Option<[f64; 3]> = None;
        let mut seen: Vec<String> = Vec::new();
        loop {
            buf.clear();
            line_no += 1;
            let at = |msg: &dyn fmt::Display| err(name, format_args!("line {line_no}: {msg}"));
            if line_no > MAX_LINES {
                return Err(at(&"header is too long (no empty line ends it)"));
            }
            let read = reader
                .by_ref()
                .take(MAX_LINE)
                .read_until(b'\n', &mut buf)
                .map_err(|e| at(&format_args!("cannot read: {e}")))?;
            if read == 0 {
                return Err(at(&"end of file before the empty line that ends the header"));
            }
            if buf.last() != Some(&b'\n') {
                if read as u64 == MAX_LINE {
                    return Err(at(&"header line is too long"));
                }
                return Err(at(&"end of file before the empty line that ends the header"));
            }
            bytes += read as u64;
            let line = std::str::from_utf8(&buf).map_err(|_| at(&"header is not valid UTF-8"))?;
            let line = line.trim_end_matches(['\n', '\r']);
            if line_no == 1 {
                let ok = line.len() == 8 && line.starts_with("NRRD000") && matches!(line.as_bytes()[7], b'1'..=b'5');
                if !ok {
                    return Err(at(&format_args!(
                        "not a NRRD file: expected magic \"NRRD0001\"..\"NRRD0005\", found {line:?}"
                    )));
                }
                continue;
            }
            if line.trim().is_empty() {
                break;
            }
            if line.starts_with('#') {
                continue;
            }
            let Some(colon) = line.find(':') else {
                return Err(at(&format_args!("expected \"field: value\", found {line:?}")));
            };
            if line[colon + 1..].starts_with('=') {
                continue; // key:=value pair
            }
            let field = line[..colon].trim();
            let value = line[colon + 1..].trim();
            if seen.iter().any(|f| f == field) {
                return Err(at(&format_args!("field \"{field}\" appears twice")));
            }
            seen.push(field.to_string());
            let numbers = |what: &str| -> Result<[f64; 3], VolumeError> {
                let parts: Vec<&str> = value.split_whitespace().collect();
                if parts.len() != 3 {
                    return Err(at(&format_args!("{field}: expected 3 numbers, found {}", parts.len())));
                }
                let mut out = [0.0; 3];
                for (o, p) in out.iter_mut().zip(&parts) {
                    *o = p
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| at(&format_args!("{field}: {p:?} is not a valid {what}")))?;
                }
                Ok(out)
            };
            match field {
                "type" => {
                    let t = match value {
                        "uchar" | "unsigned char" | "uint8" | "uint8_t" => VoxelType::U8,
                        "ushort" | "unsigned short" | "uint16" | "uint16_t" => VoxelType::U16,
                        "float" => VoxelType::F32,
                        _ => {
                            return Err(at(&format_args!(
                                "unsupported type {value:?} (supported: uint8, uint16, float)"
                            )));
                        }
                    };
                    dtype = Some((t, value.to_string(), line_no));
                }
                "dimension" => {
                    let d: usize = value
                        .parse()
                        .map_err(|_| at(&format_args!("dimension: {value:?} is not a whole number")))?;
                    if d != 3 {
                        return Err(at(&format_args!(
                            "dimension {d} is not supported (volumes need dimension 3)"
                        )));
                    }
                    dimension = Some((d, line_no));
                }
                "sizes" => {
                    let parts: Vec<&str> = value.split_whitespace().collect();
                    if parts.len() != 3 {
                        return Err(at(&format_args!("sizes: expected 3 sizes, found {}", parts.len())));
                    }
                    let mut d = [0usize; 3];
                    for (o, p) in d.iter_mut().zip(&parts) {
                        *o = p
                            .parse()
                            .map_err(|_| at(&format_args!("sizes: {p:?} is not a whole number")))?;
                    }
                    check_dims(name, d, check)
                        .map_err(|e| VolumeError(e.0.replacen(name, &format!("{name}: line {line_no}: sizes"), 1)))?;
                    sizes = Some((d, line_no));
                }
                "encoding" => {
                    if value != "raw" {
                        return Err(at(&format_args!(
                            "unsupported encoding {value:?} (only raw is supported)"
                        )));
                    }
                    encoding = Some(line_no);
                }
                "endian" => {
                    let big = match value {
                        "little" => false,
                        "big" => true,
                        _ => return Err(at(&format_args!("endian: expected little or big, found {value:?}"))),
                    };
                    endian = Some((big, line_no));
                }
                "byte skip" | "byteskip" => {
                    byte_skip = value
                        .parse::<i64>()
                        .ok()
                        .filter(|&s| s >= -1)
                        .ok_or_else(|| at(&format_args!("byte skip: {value:?} is not -1 or a byte count")))?;
                }
                "line skip" | "lineskip" if value != "0" => {
                    return Err(at(&format_args!("line skip {value:?} is not supported")));
                }
                "data file" | "datafile" => {
                    return Err(at(
                        &"detached headers (\"data file\") are not supported; use a single .nrrd file",
                    ));
                }
                "space dimension" if value != "3" => {
                    return Err(at(&format_args!("space dimension {value:?} is not supported (need 3)")));
                }
                "space origin" => {
                    origin = Some(
                        parse_vector(value)
                            .ok_or_else(|| at(&format_args!("space origin: expected \"(x,y,z)\", found {value:?}")))?,
                    );
                }
                "space directions" => {
                    let vecs = split_vectors(value);
                    if vecs.len() != 3 {
                        return Err(at(&format_args!(
                            "space directions: expected 3 vectors, found {}",
                            vecs.len()
                        )));
                    }
                    let mut s = [0.0; 3];
                    for (axis, v) in vecs.iter().enumerate() {
                        let d = parse_vector(v).ok_or_else(|| {
                            at(&format_args!(
                                "space directions: expected \"(x,y,z)\" for axis {axis}, found {v:?}"
                            ))
                        })?;
                        let off_axis = (0..3).any(|c| c != axis && d[c] != 0.0);
                        if off_axis || d[axis] == 0.0 {
                            return Err(at(&format_args!(
                                "space directions: axis {axis} direction {v} is not along axis {axis} (only \
                                 axis-aligned grids are supported)"
                            )));
                        }
                        s[axis] = d[axis];
                    }
                    directions = Some((s, line_no));
                }
                "spacings" => {
                    let s = numbers("spacing")?;
                    if s.contains(&0.0) {
                        return Err(at(&"spacings: a spacing is 0"));
                    }
                    spacings = Some((s, line_no));
                }
                _ => {} // content, space, kinds, centers, units, ...: not needed
            }
        }
        let last_line = line_no;
        let missing = |f: &str| err(name, format_args!("header (lines 1–{last_line}) has no \"{f}\" field"));
        dimension.ok_or_else(|| missing("dimension"))?;
        let (dims, _) = sizes.ok_or_else(|| missing("sizes"))?;
        let (dtype, type_name, type_line) = dtype.ok_or_else(|| missing("type"))?;
        encoding.ok_or_else(|| missing("encoding"))?;
        let big_endian = match endian {
            Some((big, _)) => big,
            None if dtype == VoxelType::U8 => false,
            None => {
                return Err(err(
                    name,
                    format_args!(
                        "line {type_line}: type {type_name:?} has more than one byte per sample, but the header \
                         (lines 1–{last_line}) has no \"endian\" field"
                    ),
                ));
            }
        };
        if let (Some((_, l1)), Some((_, l2))) = (directions, spacings) {
            return Err(err(
                name,
                format_args!(
                    "line {}: \"space directions\" (line {l1}) and \"spacings\" both given",
                    l1.max(l2)
                ),
            ));
        }
        let spacing = directions.or(spacings).map(|(s, _)| s);
        Ok(NrrdHeader {
            dims,
            dtype,
            type_name,
            big_endian,
            byte_skip,
            spacing,
            origin,
            bytes,
            last_line,
        })
    }
}

/// Writes a NRRD file with raw little-endian samples (header with type, dimension 3, sizes, endian little,
/// encoding raw, space origin / space directions matching min/max, a comment line naming lancer).
/// Conversion: u8 = round(clamp(v, 0, 1) · 255), u16 = round(clamp(v, 0, 1) · 65535), f32 as is.
pub fn write_nrrd(path: &Path, vol: &Volume, dtype: VoxelType) -> io::Result<()> {
    let mut w = BufWriter::new(File::create(path)?);
    let [nx, ny, nz] = vol.dims;
    // Spacing in f64 so that reading back recovers min/max to f32 precision.
    let s: [f64; 3] = [0, 1, 2].map(|a| (vol.max[a] as f64 - vol.min[a] as f64) / (vol.dims[a] - 1) as f64);
    let o = vol.min;
    write!(
        w,
        "NRRD0004\n# Written by lancer (physically based ray tracer)\ntype: {}\ndimension: 3\nspace dimension: 3\n\
         sizes: {nx} {ny} {nz}\nspace directions: ({},0,0) (0,{},0) (0,0,{})\nspace origin: ({},{},{})\n\
         endian: little\nencoding: raw\n\n",
        dtype.nrrd_name(),
        s[0],
        s[1],
        s[2],
        o.x as f64,
        o.y as f64,
        o.z as f64
    )?;
    for chunk in vol.data.chunks(1 << 14) {
        let mut bytes = Vec::with_capacity(chunk.len() * dtype.size());
        match dtype {
            VoxelType::U8 => bytes.extend(chunk.iter().map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)),
            VoxelType::U16 => bytes.extend(
                chunk
                    .iter()
                    .flat_map(|&v| ((v.clamp(0.0, 1.0) * 65535.0).round() as u16).to_le_bytes()),
            ),
            VoxelType::F32 => bytes.extend(chunk.iter().flat_map(|&v| v.to_le_bytes())),
        }
        w.write_all(&bytes)?;
    }
    w.flush()
}
