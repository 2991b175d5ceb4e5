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
    bench_trace_rays(mesh, repeats).report
}

/// lancer's run of `bench-trace` with what another kernel needs to be checked against it ray
/// for ray: the two ray sets and lancer's hit distances.
pub struct TracedRays {
    /// The measurements, as [`bench_trace`] returns them.
    pub report: TraceReport,
    /// The coherent set.
    pub coherent: Vec<Ray>,
    /// The incoherent set (in the mesh's bounds).
    pub incoherent: Vec<Ray>,
    /// lancer's closest-hit distance per coherent ray (∞ for a miss).
    pub coherent_t: Vec<f32>,
    /// lancer's closest-hit distance per incoherent ray.
    pub incoherent_t: Vec<f32>,
}

/// [`bench_trace`], also returning the ray sets and the hit distances of the last timed pass.
pub fn bench_trace_rays(mesh: crate::mesh::TriangleMesh, repeats: usize) -> TracedRays {
    let (lo, hi) = mesh.bounds();
    let data = MeshData::new(mesh);
    let coherent = coherent_rays();
    let incoherent = incoherent_rays(lo, hi);
    let best = |rays: &[Ray]| {
        let mut ts = Vec::new();
        let mut seconds = f64::INFINITY;
        for _ in 0..repeats.max(1) {
            let (t, s) = trace_all(&data, rays, 1e37);
            ts = t;
            seconds = seconds.min(s);
        }
        (ts, rays.len() as f64 / seconds / 1e6)
    };
    let (coherent_t, coherent_mrays_per_s) = best(&coherent);
    let (incoherent_t, incoherent_mrays_per_s) = best(&incoherent);
    let report = TraceReport {
        triangles: data.mesh.indices.len(),
        build_seconds: data.build_seconds,
        bvh_bytes: data.bvh.memory_bytes(),
        coherent_mrays_per_s,
        incoherent_mrays_per_s,
        threads: rayon::current_num_threads(),
        hits_coherent: count_hits(&coherent_t),
        hits_incoherent: count_hits(&incoherent_t),
    };
    TracedRays {
        report,
        coherent,
        incoherent,
        coherent_t,
        incoherent_t,
    }
}

/// Rays with a finite hit distance.
pub fn count_hits(ts: &[f32]) -> u64 {
    ts.iter().filter(|t| t.is_finite()).count() as u64
}
