//! Ray counters, kept per tile and summed, so the hot loop touches no shared memory.

use std::ops::AddAssign;

/// How many rays of each kind were traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RayStats {
    /// Primary rays from the camera.
    pub camera: u64,
    /// Shadow (visibility) rays towards lights.
    pub shadow: u64,
    /// Reflected and refracted rays.
    pub secondary: u64,
}

impl RayStats {
    /// All rays.
    pub fn total(&self) -> u64 {
        self.camera + self.shadow + self.secondary
    }
}

impl AddAssign for RayStats {
    fn add_assign(&mut self, o: RayStats) {
        self.camera += o.camera;
        self.shadow += o.shadow;
        self.secondary += o.secondary;
    }
}
