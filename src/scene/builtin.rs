//! Scenes compiled into the binary.

use super::{load_str, Scene, SceneError};
use std::path::Path;

/// The default scene's source: a Cornell-style box with a mirror and a glass sphere, a
/// Phong cube, a point light and an area light (`scenes/cornell.toml`).
pub const CORNELL: &str = include_str!("../../scenes/cornell.toml");

/// The name under which the built-in scene is reported.
pub const CORNELL_NAME: &str = "<built-in cornell box>";

/// The default scene, ready to render.
pub fn cornell() -> Result<Scene, SceneError> {
    load_str(CORNELL, Path::new(CORNELL_NAME))
}
