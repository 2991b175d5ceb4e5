//! `lancer bench-trace`: the BVH's build time and closest-hit throughput on two fixed ray
//! sets (coherent camera rays and incoherent random rays), exactly specified so that other
//! kernels (Embree) can trace the same rays and be compared ray for ray.

#[cfg(feature = "embree")]
pub mod embree;
pub mod implicit;
mod rays;

pub use rays::{coherent_rays, incoherent_rays, splitmix_uniform, BENCH_SEED};

use crate::math::Ray;
use crate::shape::MeshData;
use std::time::Instant;

/// What `bench-trace` measures; printed as one JSON line.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TraceReport {
    /// Triangles in the mesh (after dropping degenerate ones).
    pub triangles: usize,
    /// Seconds to build the BVH.
    pub build_seconds: f64,
    /// Bytes of the BVH (nodes and triangle order).
    pub bvh_bytes: usize,
    /// Closest-hit throughput on the coherent set, millions of rays per second.
    pub coherent_mrays_per_s: f64,
    /// Closest-hit throughput on the incoherent set.
    pub incoherent_mrays_per_s: f64,
    /// Threads used.
    pub threads: usize,
    /// Coherent rays that hit.
    pub hits_coherent: u64,
    /// Incoherent rays that hit.
    pub hits_incoherent: u64,
}

/// Closest hit for every ray, in parallel; returns the hit distances (∞ for misses) and
/// the seconds taken.
pub fn trace_all(mesh: &MeshData, rays: &[Ray], t_max: f32) -> (Vec<f32>, f64) {
    use rayon::prelude::*;
    let start = Instant::now();
    let ts: Vec<f32> = rays
        .par_chunks(4096)
        .flat_map_iter(|c| {
            c.iter()
                .map(|r| mesh.intersect(r, t_max).map_or(f32::INFINITY, |h| h.t))
        })
        .collect();
    (ts, start.elapsed().as_secs_f64())
}

/// Builds the BVH of `mesh` and traces both ray sets on the current rayon pool; the best of
/// `repeats` timings of each set is reported.
pub fn bench_trace(mesh: crate::mesh::TriangleMesh, repeats: usize) -> TraceReport {
    let bench = Bench::new(mesh);
    let (mut coherent, mut incoherent) = (Best::default(), Best::default());
    for _ in 0..repeats.max(1) {
        coherent.add(bench.trace(true));
    }
    for _ in 0..repeats.max(1) {
        incoherent.add(bench.trace(false));
    }
    bench.report(&coherent, &incoherent)
}

/// lancer's side of a `bench-trace` run: the mesh under its BVH (built when this is made) and
/// the two ray sets, traced one timed pass at a time so that another kernel's passes can be
/// interleaved with lancer's.
pub struct Bench {
    data: MeshData,
    /// The coherent set.
    pub coherent: Vec<Ray>,
    /// The incoherent set (in the mesh's bounds).
    pub incoherent: Vec<Ray>,
}

impl Bench {
    /// Builds the BVH of `mesh` (timed) and generates the ray sets.
    pub fn new(mesh: crate::mesh::TriangleMesh) -> Self {
        let (lo, hi) = mesh.bounds();
        Self {
            data: MeshData::new(mesh),
            coherent: coherent_rays(),
            incoherent: incoherent_rays(lo, hi),
        }
    }

    /// One timed pass over the coherent or the incoherent set: hit distances and seconds.
    pub fn trace(&self, coherent: bool) -> (Vec<f32>, f64) {
        let rays = if coherent { &self.coherent } else { &self.incoherent };
        trace_all(&self.data, rays, 1e37)
    }

    /// Triangles under the BVH (after dropping degenerate ones).
    pub fn triangles(&self) -> usize {
        self.data.mesh.indices.len()
    }

    /// The report of lancer's best passes.
    pub fn report(&self, coherent: &Best, incoherent: &Best) -> TraceReport {
        TraceReport {
            triangles: self.triangles(),
            build_seconds: self.data.build_seconds,
            bvh_bytes: self.data.bvh.memory_bytes(),
            coherent_mrays_per_s: coherent.mrays_per_s(self.coherent.len()),
            incoherent_mrays_per_s: incoherent.mrays_per_s(self.incoherent.len()),
            threads: rayon::current_num_threads(),
            hits_coherent: count_hits(&coherent.ts),
            hits_incoherent: count_hits(&incoherent.ts),
        }
    }
}

/// The fastest of several timed passes over one ray set, with the hit distances of the last.
#[derive(Clone, Debug, Default)]
pub struct Best {
    /// Hit distances per ray (∞ for misses), from the last pass.
    pub ts: Vec<f32>,
    seconds: Option<f64>,
}

impl Best {
    /// Takes in one pass: its hit distances and seconds.
    pub fn add(&mut self, (ts, seconds): (Vec<f32>, f64)) {
        self.ts = ts;
        self.seconds = Some(self.seconds.map_or(seconds, |s| s.min(seconds)));
    }

    /// Millions of rays per second of the fastest pass over `rays` rays (0 before any pass).
    pub fn mrays_per_s(&self, rays: usize) -> f64 {
        self.seconds.map_or(0.0, |s| rays as f64 / s / 1e6)
    }
}

/// Rays with a finite hit distance.
pub fn count_hits(ts: &[f32]) -> u64 {
    ts.iter().filter(|t| t.is_finite()).count() as u64
}
