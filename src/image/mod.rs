//! Reading images for textures and environment maps: PNG (8/16-bit, sRGB decoded to linear),
//! OpenEXR (linear float) and Radiance HDR (RGBE), into one linear-RGB float image.

mod hdr;

use std::path::{Path, PathBuf};

/// A linear-RGB image, row-major from the top row.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, `width * height`, top row first.
    pub pixels: Vec<[f32; 3]>,
}

/// Why an image could not be read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct ImageReadError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// The most pixels [`Image::load`] accepts (256 Mpixel); scenes check their own, user-raisable
/// limit over all their images ([`crate::scene::Limit::TexturePixels`]) through
/// [`Image::load_checked`].
pub const MAX_IMAGE_PIXELS: u64 = 1 << 28;

/// The most pixels any image can have, a format limit: sizes are computed in 32 bits.
pub const HARD_IMAGE_PIXELS: u64 = 1 << 31;

/// A caller's check of an image's size, `(width, height)` from its header, run before its
/// pixels are allocated: an `Err` (its message naming the limit and how to raise it) refuses
/// the file.
pub type SizeCheck<'a> = &'a dyn Fn(u64, u64) -> Result<(), String>;

/// [`Image::load`]'s check: at most [`MAX_IMAGE_PIXELS`].
fn default_check(w: u64, h: u64) -> Result<(), String> {
    if w * h > MAX_IMAGE_PIXELS {
        return Err(crate::scene::Limit::TexturePixels.exceeded(
            format_args!("the image has {} pixels", crate::scene::grouped(w * h)),
            MAX_IMAGE_PIXELS,
        ));
    }
    Ok(())
}

fn err(path: &Path, m: impl std::fmt::Display) -> ImageReadError {
    ImageReadError {
        path: path.to_path_buf(),
        message: m.to_string(),
    }
}

/// The sRGB electro-optical transfer function: encoded value → linear.
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

impl Image {
    /// Reads `.png`, `.exr` or `.hdr` by extension (at most [`MAX_IMAGE_PIXELS`] pixels).
    pub fn load(path: &Path) -> Result<Image, ImageReadError> {
        Self::load_checked(path, &default_check)
    }

    /// [`Image::load`], with `check` run on the size the header declares before the pixels are
    /// allocated (after the format limit [`HARD_IMAGE_PIXELS`]).
    pub fn load_checked(path: &Path, check: SizeCheck) -> Result<Image, ImageReadError> {
        Ok(Self::load_with_alpha(path, check, false)?.0)
    }

    /// [`Image::load_checked`], and when `want_alpha`, the alpha channel of a PNG or OpenEXR
    /// file that has one (linear, row-major like `pixels`; `None` for other files, and for an
    /// OpenEXR file without one).
    pub fn load_with_alpha(
        path: &Path,
        check: SizeCheck,
        want_alpha: bool,
    ) -> Result<(Image, Option<Vec<f32>>), ImageReadError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        // A FIFO or device would block or never end: regular files only, for every format.
        crate::files::open_regular(path).map_err(|e| err(path, e))?;
        let (img, alpha) = match ext.as_deref() {
            Some("png") => load_png(path, check, want_alpha)?,
            Some("exr") => load_exr(path, check, want_alpha)?,
            Some("hdr") => (hdr::load_hdr(path, check)?, None),
            _ => return Err(err(path, "unknown image format (expected .png, .exr or .hdr)")),
        };
        let finite = |v: &f32| v.is_finite();
        if !img.pixels.iter().all(|p| p.iter().all(finite)) || !alpha.iter().flatten().all(finite) {
            return Err(err(path, "the image holds NaN or infinite values"));
        }
        Ok((img, alpha))
    }

    /// The pixel at (x, y), clamped to the image.
    #[inline]
    pub fn texel(&self, x: i64, y: i64) -> [f32; 3] {
        let x = x.clamp(0, self.width as i64 - 1) as usize;
        let y = y.clamp(0, self.height as i64 - 1) as usize;
        self.pixels[y * self.width as usize + x]
    }

    /// Bilinear lookup at continuous pixel coordinates (pixel centres at half-integers), with
    /// x wrapping around when `wrap_x` (environment maps) and clamping otherwise.
    pub fn bilinear(&self, px: f32, py: f32, wrap_x: bool) -> [f32; 3] {
        let (fx, fy) = (px - 0.5, py - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let w = self.width as i64;
        let ix = |x: i64| if wrap_x { x.rem_euclid(w) } else { x };
        let (x0, y0) = (x0 as i64, y0 as i64);
        let a = self.texel(ix(x0), y0);
        let b = self.texel(ix(x0 + 1), y0);
        let c = self.texel(ix(x0), y0 + 1);
        let d = self.texel(ix(x0 + 1), y0 + 1);
        let mut out = [0.0; 3];
        for i in 0..3 {
            out[i] = (a[i] * (1.0 - tx) + b[i] * tx) * (1.0 - ty) + (c[i] * (1.0 - tx) + d[i] * tx) * ty;
        }
        out
    }
}

/// The format limits, then the caller's `check`.
fn check_size(path: &Path, w: u64, h: u64, check: SizeCheck) -> Result<(), ImageReadError> {
    if w == 0 || h == 0 {
        return Err(err(path, format!("unsupported image size {w} × {h}")));
    }
    if w * h > HARD_IMAGE_PIXELS {
        let found = format!(
            "unsupported image size {w} × {h}: {} pixels",
            crate::scene::grouped(w * h)
        );
        let why = "image sizes are 32-bit";
        return Err(err(path, crate::scene::format_limit(found, HARD_IMAGE_PIXELS, why)));
    }
    check(w, h).map_err(|m| err(path, format!("{w} × {h} pixels: {m}")))
}

fn load_png(path: &Path, check: SizeCheck, want_alpha: bool) -> Result<(Image, Option<Vec<f32>>), ImageReadError> {
    let file = crate::files::open_regular(path).map_err(|e| err(path, e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| err(path, e))?;
    let (w, h) = (reader.info().width, reader.info().height);
    check_size(path, w as u64, h as u64, check)?;
    let mut buf = vec![
        0;
        reader
            .output_buffer_size()
            .ok_or_else(|| err(path, "image too large"))?
    ];
    let frame = reader.next_frame(&mut buf).map_err(|e| err(path, e))?;
    let bytes = &buf[..frame.buffer_size()];
    let channels = frame.color_type.samples();
    let sixteen = frame.bit_depth == png::BitDepth::Sixteen;
    let value = |i: usize| -> f32 {
        if sixteen {
            u16::from_be_bytes([bytes[2 * i], bytes[2 * i + 1]]) as f32 / 65535.0
        } else {
            bytes[i] as f32 / 255.0
        }
    };
    let n = (w * h) as usize;
    if bytes.len() < n * channels * if sixteen { 2 } else { 1 } {
        return Err(err(path, "truncated image data"));
    }
    let pixels = (0..n)
        .map(|p| {
            let c = |k: usize| srgb_to_linear(value(p * channels + k));
            match channels {
                1 | 2 => [c(0); 3],
                _ => [c(0), c(1), c(2)],
            }
        })
        .collect();
    // Grey + alpha and RGBA: the last channel, linear.
    let alpha = (want_alpha && (channels == 2 || channels == 4))
        .then(|| (0..n).map(|p| value(p * channels + channels - 1)).collect());
    Ok((
        Image {
            width: w,
            height: h,
            pixels,
        },
        alpha,
    ))
}

/// The most an OpenEXR file's pixel data can expand to, per byte of the file: its lossless
/// codecs (RLE at most 64:1, ZIP ~1032:1, PIZ, PXR24, B44) stay well below this. A header
/// that declares more pixels than its file can hold is refused before anything is allocated
/// (a 600-byte file once asked for 3 GB).
pub const EXR_MAX_EXPANSION: u64 = 4096;

/// Reads an OpenEXR file's headers and refuses, before its pixels are allocated, a layer past
/// [`MAX_IMAGE_PIXELS`] or one that declares more samples than the file's bytes can expand to
/// ([`EXR_MAX_EXPANSION`]). Used by every EXR reader of lancer (textures, environment maps,
/// film states).
pub fn check_exr_header(path: &Path) -> Result<(), ImageReadError> {
    check_exr_header_with(path, &default_check)
}

/// [`check_exr_header`] with the caller's size check instead of [`MAX_IMAGE_PIXELS`].
pub fn check_exr_header_with(path: &Path, check: SizeCheck) -> Result<(), ImageReadError> {
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| err(path, e))?;
    let file_len = std::fs::metadata(path).map_err(|e| err(path, e))?.len();
    let mut samples = 0u64;
    for h in &meta.headers {
        let (w, hgt) = (h.layer_size.width() as u64, h.layer_size.height() as u64);
        check_size(path, w, hgt, check)?;
        samples = samples.saturating_add(w * hgt * h.channels.list.len().max(1) as u64);
        // At least two bytes (a half float) per sample once decoded.
        if samples.saturating_mul(2) > file_len.saturating_mul(EXR_MAX_EXPANSION) {
            return Err(err(
                path,
                format!("the header declares {w} × {hgt} pixels, more than a file of {file_len} bytes can hold"),
            ));
        }
    }
    Ok(())
}

fn load_exr(path: &Path, check: SizeCheck, want_alpha: bool) -> Result<(Image, Option<Vec<f32>>), ImageReadError> {
    use exr::prelude::read_first_rgba_layer_from_file;
    check_exr_header_with(path, check)?;
    let image = read_first_rgba_layer_from_file(
        path,
        move |resolution, _| {
            let (w, h) = (resolution.width(), resolution.height());
            let n = w.saturating_mul(h).min(HARD_IMAGE_PIXELS as usize);
            (
                w,
                h,
                vec![[0.0f32; 3]; n],
                if want_alpha { vec![1.0f32; n] } else { Vec::new() },
            )
        },
        |(w, _h, px, alpha), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            let i = pos.y() * *w + pos.x();
            if let Some(p) = px.get_mut(i) {
                *p = [r, g, b];
            }
            if let Some(p) = alpha.get_mut(i) {
                *p = a;
            }
        },
    )
    .map_err(|e| err(path, e))?;
    let (w, h, pixels, alpha) = image.layer_data.channel_data.pixels;
    check_size(path, w as u64, h as u64, check)?;
    if pixels.len() != w * h {
        return Err(err(path, "image too large"));
    }
    Ok((
        self::Image {
            width: w as u32,
            height: h as u32,
            pixels,
        },
        want_alpha.then_some(alpha),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_and_exr_round_trip_through_the_film_writers() {
        let dir = std::env::temp_dir().join(format!("lancer-img-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut film = crate::film::Film::new(3, 2);
        for (i, v) in [0.0f32, 0.2, 0.5, 1.0, 0.05, 0.8].iter().enumerate() {
            film.add_sample(
                i as u32 % 3,
                i as u32 / 3,
                crate::spectrum::Spectrum::rgb(*v, v * 0.5, 1.0 - v),
                1.0,
            );
        }
        crate::film::write_png(&film, &dir.join("a.png"), 0.0).unwrap();
        crate::film::write_exr(&film, &dir.join("a.exr")).unwrap();
        let png = Image::load(&dir.join("a.png")).unwrap();
        let exr = Image::load(&dir.join("a.exr")).unwrap();
        assert_eq!((png.width, png.height, exr.width, exr.height), (3, 2, 3, 2));
        for (i, (p, e)) in png.pixels.iter().zip(&exr.pixels).enumerate() {
            let f = film.pixel(i as u32 % 3, i as u32 / 3).to_array();
            for c in 0..3 {
                assert!((e[c] - f[c]).abs() < 1e-6, "exr is exact");
                assert!((p[c] - f[c]).abs() < 0.01, "png is 8-bit sRGB: {} vs {}", p[c], f[c]);
            }
        }
        assert!(Image::load(&dir.join("missing.png")).is_err());
        std::fs::write(dir.join("bad.png"), b"not a png").unwrap();
        assert!(Image::load(&dir.join("bad.png")).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
