//! Image files: 8-bit sRGB PNG and linear float OpenEXR.

use super::{tonemap_8bit_with, Film, ToneMap};
use std::path::{Path, PathBuf};

/// Failure to write an image, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file could not be created or written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The extension names no format lancer writes.
    #[error("cannot write {path}: unknown image format (expected a .png or .exr file name)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> ImageError {
    ImageError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Writes the film as an 8-bit sRGB PNG after scaling by 2^exposure and clamping.
pub fn write_png(film: &Film, path: &Path, exposure: f32) -> Result<(), ImageError> {
    write_png_with(film, path, exposure, ToneMap::Clamp)
}

/// Writes the film as an 8-bit sRGB PNG after scaling by 2^exposure and the tone curve `op`.
pub fn write_png_with(film: &Film, path: &Path, exposure: f32, op: ToneMap) -> Result<(), ImageError> {
    let mut data = Vec::with_capacity(film.width as usize * film.height as usize * 3);
    for y in 0..film.height {
        for x in 0..film.width {
            data.extend_from_slice(&tonemap_8bit_with(film.pixel(x, y), exposure, op));
        }
    }
    let file = std::fs::File::create(path).map_err(|e| write_err(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), film.width, film.height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut w = enc.write_header().map_err(|e| write_err(path, e))?;
    w.write_image_data(&data).map_err(|e| write_err(path, e))?;
    w.finish().map_err(|e| write_err(path, e))
}

/// Writes the film's linear radiance as 32-bit float RGB OpenEXR.
pub fn write_exr(film: &Film, path: &Path) -> Result<(), ImageError> {
    let (w, h) = (film.width as usize, film.height as usize);
    exr::prelude::write_rgb_file(path, w, h, |x, y| {
        let p = film.pixel(x as u32, y as u32).0;
        (p.x, p.y, p.z)
    })
    .map_err(|e| write_err(path, e))
}

/// Writes linear RGB plus named AOV images as extra channels of one OpenEXR layer
/// (`albedo.R`, `normal.X`, `depth.Z`, … as compositing tools expect), 32-bit float; each AOV
/// writes as many channels as it has names.
pub fn write_exr_with_aovs(film: &Film, aovs: &[(&str, &[&str], &Film)], path: &Path) -> Result<(), ImageError> {
    use exr::prelude::*;
    let (w, h) = (film.width as usize, film.height as usize);
    let channel = |name: String, f: &Film, c: usize| {
        let data: Vec<f32> = (0..h)
            .flat_map(|y| (0..w).map(move |x| f.pixel(x as u32, y as u32).to_array()[c]))
            .collect();
        AnyChannel::new(name.as_str(), FlatSamples::F32(data))
    };
    let mut list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        list.push(channel(name.to_string(), film, c));
    }
    for (prefix, names, f) in aovs {
        if (f.width, f.height) != (film.width, film.height) {
            return Err(write_err(path, format!("the {prefix} image has another size")));
        }
        for (c, name) in names.iter().enumerate() {
            list.push(channel(format!("{prefix}.{name}"), f, c));
        }
    }
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(list),
    );
    Image::from_layer(layer)
        .write()
        .to_file(path)
        .map_err(|e| write_err(path, e))
}

/// Writes `.png` (tone mapped by `op` after `exposure`) or `.exr` (linear) by the file's
/// extension.
pub fn write_image(film: &Film, path: &Path, exposure: f32, op: ToneMap) -> Result<(), ImageError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("png") => write_png_with(film, path, exposure, op),
        Some("exr") => write_exr(film, path),
        _ => Err(ImageError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
