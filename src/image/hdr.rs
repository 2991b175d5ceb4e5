//! Radiance HDR (RGBE) images (Ward 1991), flat or run-length encoded scanlines.

use super::{check_size, err, Image, ImageReadError, SizeCheck};
use std::path::Path;

/// Reads a `.hdr` file (`#?RADIANCE` or `#?RGBE`, `FORMAT=32-bit_rle_rgbe`, `-Y h +X w`).
pub fn load_hdr(path: &Path, check: SizeCheck) -> Result<Image, ImageReadError> {
    let data = crate::files::read_regular(path).map_err(|e| err(path, e))?;
    let mut pos = 0;
    let mut line = || -> Option<String> {
        let start = pos;
        let end = data[start..].iter().position(|&b| b == b'\n')? + start;
        pos = end + 1;
        Some(String::from_utf8_lossy(&data[start..end]).into_owned())
    };
    let magic = line().ok_or_else(|| err(path, "not a Radiance HDR file"))?;
    if !magic.starts_with("#?") {
        return Err(err(path, "not a Radiance HDR file (no #? header)"));
    }
    loop {
        let l = line().ok_or_else(|| err(path, "truncated header"))?;
        if l.is_empty() {
            break;
        }
        if let Some(f) = l.strip_prefix("FORMAT=") {
            if f.trim() != "32-bit_rle_rgbe" {
                return Err(err(path, format!("unsupported pixel format {f}")));
            }
        }
    }
    let res = line().ok_or_else(|| err(path, "missing resolution line"))?;
    let parts: Vec<&str> = res.split_whitespace().collect();
    let (h, w) = match parts.as_slice() {
        ["-Y", h, "+X", w] => (h.parse::<u32>().ok(), w.parse::<u32>().ok()),
        _ => (None, None),
    };
    let (Some(h), Some(w)) = (h, w) else {
        return Err(err(
            path,
            format!("unsupported resolution line `{res}` (expected -Y h +X w)"),
        ));
    };
    check_size(path, w as u64, h as u64, check)?;
    let body = &data[pos..];
    let mut rgbe = vec![[0u8; 4]; (w * h) as usize];
    let mut i = 0usize;
    for y in 0..h as usize {
        let row = &mut rgbe[y * w as usize..(y + 1) * w as usize];
        let rle = (8..32768).contains(&w)
            && body.len() >= i + 4
            && body[i] == 2
            && body[i + 1] == 2
            && body[i + 2] & 0x80 == 0;
        if rle {
            if ((body[i + 2] as u32) << 8 | body[i + 3] as u32) != w {
                return Err(err(path, format!("scanline {y}: wrong length")));
            }
            i += 4;
            for c in 0..4 {
                let mut x = 0usize;
                while x < w as usize {
                    let &n = body.get(i).ok_or_else(|| err(path, "truncated pixel data"))?;
                    i += 1;
                    if n > 128 {
                        let run = (n - 128) as usize;
                        let &v = body.get(i).ok_or_else(|| err(path, "truncated pixel data"))?;
                        i += 1;
                        if x + run > w as usize {
                            return Err(err(path, format!("scanline {y}: run too long")));
                        }
                        for p in &mut row[x..x + run] {
                            p[c] = v;
                        }
                        x += run;
                    } else {
                        let run = n as usize;
                        if run == 0 || x + run > w as usize || i + run > body.len() {
                            return Err(err(path, format!("scanline {y}: bad run")));
                        }
                        for (k, p) in row[x..x + run].iter_mut().enumerate() {
                            p[c] = body[i + k];
                        }
                        i += run;
                        x += run;
                    }
                }
            }
        } else {
            for p in row.iter_mut() {
                let px = body.get(i..i + 4).ok_or_else(|| err(path, "truncated pixel data"))?;
                p.copy_from_slice(px);
                i += 4;
            }
        }
    }
    let pixels = rgbe
        .iter()
        .map(|&[r, g, b, e]| {
            if e == 0 {
                [0.0; 3]
            } else {
                let f = (e as f32 - 136.0).exp2();
                [r as f32 * f, g as f32 * f, b as f32 * f]
            }
        })
        .collect();
    Ok(Image {
        width: w,
        height: h,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_and_rle_scanlines() {
        let dir = std::env::temp_dir().join(format!("lancer-hdr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A 2 × 1 flat image: (1, 0.5, 0.25) and (2, 2, 2) with exponents.
        let mut flat = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n".to_vec();
        flat.extend_from_slice(&[128, 64, 32, 129, 128, 128, 128, 130]);
        std::fs::write(dir.join("flat.hdr"), &flat).unwrap();
        let img = load_hdr(&dir.join("flat.hdr"), &|_, _| Ok(())).unwrap();
        assert_eq!(img.pixels, vec![[1.0, 0.5, 0.25], [2.0, 2.0, 2.0]]);
        // An 8 × 1 RLE image of one colour per channel run.
        let mut rle = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 8\n".to_vec();
        rle.extend_from_slice(&[2, 2, 0, 8]);
        for v in [128u8, 64, 32, 129] {
            rle.extend_from_slice(&[128 + 8, v]);
        }
        std::fs::write(dir.join("rle.hdr"), &rle).unwrap();
        let img = load_hdr(&dir.join("rle.hdr"), &|_, _| Ok(())).unwrap();
        assert!(img.pixels.iter().all(|p| *p == [1.0, 0.5, 0.25]));
        std::fs::write(dir.join("bad.hdr"), b"#?RADIANCE\n\n-Y 1 +X 8\n\x02\x02\x00").unwrap();
        assert!(load_hdr(&dir.join("bad.hdr"), &|_, _| Ok(())).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
