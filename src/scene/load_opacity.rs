//! A shape's `opacity` (description → [`Opacity`]), its mask images read once per file and
//! channel.

use super::limits::Budget;
use super::opacity_desc::{MaskChannel, OpacityDesc, OpacityTexture};
use super::SpanError;
use crate::image::Image;
use crate::shape::opacity::MaskImage;
use crate::shape::Opacity;
use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Mask images by file and channel.
#[derive(Default)]
pub(super) struct MaskCache {
    masks: HashMap<(PathBuf, MaskChannel), Arc<MaskImage>>,
}

impl MaskCache {
    /// The opacity `d` describes (`span`: its place in the scene file, for errors).
    pub fn build(
        &mut self,
        d: &OpacityDesc,
        span: Range<usize>,
        dir: &Path,
        budget: &RefCell<Budget>,
    ) -> Result<Opacity, SpanError> {
        Ok(match d {
            OpacityDesc::Constant(a) => Opacity::Constant(a.0),
            OpacityDesc::Texture(OpacityTexture::Checkerboard { value0, value1, scale }) => Opacity::Checkerboard {
                value0: value0.0,
                value1: value1.0,
                scale: scale.0,
            },
            OpacityDesc::Texture(OpacityTexture::Bitmap { file, channel, to_uv }) => {
                let path = dir.join(file);
                let key = (path.clone(), *channel);
                let to_uv = to_uv.map(|m| crate::material::UvTransform(m.0));
                if let Some(m) = self.masks.get(&key) {
                    return Ok(Opacity::Image(m.clone(), to_uv));
                }
                let check = |w: u64, h: u64| budget.borrow().check_image(w, h);
                let (img, alpha) = Image::load_with_alpha(&path, &check, true)
                    .map_err(|e| SpanError::new(span.clone(), format!("cannot load the opacity image: {e}")))?;
                budget.borrow_mut().add_image(img.width as u64, img.height as u64);
                let mask = Arc::new(select(&img, alpha, *channel));
                self.masks.insert(key, mask.clone());
                Opacity::Image(mask, to_uv)
            }
        })
    }
}

/// The channel `channel` of an image and its alpha, clamped to \[0, 1\].
fn select(img: &Image, alpha: Option<Vec<f32>>, channel: MaskChannel) -> MaskImage {
    let luminance = |p: &[f32; 3]| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    let alpha = alpha.filter(|a| channel == MaskChannel::Alpha || a.iter().any(|&v| v != 1.0));
    let values: Vec<f32> = match (channel, alpha) {
        (MaskChannel::Alpha | MaskChannel::Auto, Some(a)) => a,
        (MaskChannel::Alpha, None) => vec![1.0; img.pixels.len()],
        (MaskChannel::Auto | MaskChannel::Luminance, _) => img.pixels.iter().map(luminance).collect(),
        (MaskChannel::Red, _) => img.pixels.iter().map(|p| p[0]).collect(),
        (MaskChannel::Green, _) => img.pixels.iter().map(|p| p[1]).collect(),
        (MaskChannel::Blue, _) => img.pixels.iter().map(|p| p[2]).collect(),
    };
    MaskImage {
        width: img.width,
        height: img.height,
        values: values.into_iter().map(|v| v.clamp(0.0, 1.0)).collect(),
    }
}
