//! `bench-trace --backend embree`: the same two ray sets traced by Intel Embree 3 (through the
//! `embree3` crate) in the same run as lancer, ray for ray, so the two kernels are measured
//! side by side and their hits checked against each other.
//!
//! Embree gets the mesh's vertices and triangles as they are (one triangle geometry, default
//! scene flags, [`BuildQuality::MEDIUM`], Embree's default), its build threads limited to the
//! rayon pool's size; its build time is the `rtcCommitScene` call. Every ray is traced with
//! `rtcIntersect1` over `[0, 1e37]`, in parallel chunks like [`super::trace_all`].

use super::{count_hits, Bench, Best, TraceReport};
use crate::math::Ray;
use embree3::{
    BufferUsage, BuildQuality, Config, Device, Format, GeometryKind, IntersectContext, RayHit, Scene, SceneFlags,
};
use rayon::prelude::*;
use std::sync::atomic::{AtomicIsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Relative difference of the hit distances above which lancer and Embree disagree on a ray.
pub const T_TOLERANCE: f32 = 1e-4;

/// What can go wrong setting Embree up; the codes are Embree's `RTCError`.
#[derive(Debug, thiserror::Error)]
pub enum EmbreeError {
    /// `rtcNewDevice` failed (e.g. the CPU lacks the ISA libembree3 was built for).
    #[error("cannot create the Embree device: {0}")]
    Device(embree3::Error),
    /// `rtcNewScene` failed.
    #[error("cannot create the Embree scene: {0}")]
    Scene(embree3::Error),
    /// The triangle geometry or its vertex and index buffers could not be created.
    #[error("cannot create the Embree triangle geometry: {0}")]
    Geometry(embree3::Error),
    /// `rtcCommitScene` reported an error (out of memory, most likely).
    #[error("Embree could not build its BVH: {0}")]
    Build(embree3::Error),
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
}

/// lancer's and Embree's measurements of the same rays, and how many rays they disagree on.
#[derive(Clone, Debug)]
pub struct EmbreeComparison {
    /// lancer's report, exactly as [`super::bench_trace`] gives it.
    pub lancer: TraceReport,
    /// Embree's: `build_seconds` is the scene commit, `bvh_bytes` what Embree's device holds
    /// after the commit beyond the vertex and index buffers (its BVH and triangle leaves), as
    /// its memory monitor counts it: in the blocks Embree allocates, so rounded up.
    pub embree: TraceReport,
    /// Coherent rays where one kernel hits and the other misses, or both hit at distances more
    /// than [`T_TOLERANCE`] apart (relative). Embree's default triangle test is not watertight
    /// (its `RTC_SCENE_FLAG_ROBUST` mode is), so a few rays through shared edges and vertices
    /// that lancer hits pass through in Embree; very short hits (a ray starting next to the
    /// surface) can also differ by more than the tolerance from rounding alone.
    pub mismatches_coherent: u64,
    /// The same for the incoherent rays.
    pub mismatches_incoherent: u64,
}

/// Builds an Embree scene of the triangles of `mesh`, then lancer's BVH of them (as
/// [`super::bench_trace`] does), and traces the same rays through both on the current rayon pool, one
/// pass of lancer then one of Embree, `repeats` times per ray set; the best pass of each set
/// is reported for each kernel. Interleaved passes see the same state of a shared machine
/// (whose speed drifts by 10 % and more within a minute), so the two kernels' figures are
/// comparable pass for pass.
pub fn bench_trace(mesh: crate::mesh::TriangleMesh, repeats: usize) -> Result<EmbreeComparison, EmbreeError> {
    if mesh.indices.is_empty() {
        return Err(EmbreeError::Empty);
    }
    let (positions, indices) = (&mesh.positions, &mesh.indices);
    let threads = rayon::current_num_threads();
    let device = new_device(threads)?;
    let allocated = Arc::new(AtomicIsize::new(0));
    {
        let allocated = allocated.clone();
        device.set_memory_monitor_function(move |bytes, _post| {
            allocated.fetch_add(bytes, Ordering::Relaxed);
            true
        });
    }
    let mut scene = device.create_scene().map_err(EmbreeError::Scene)?;
    scene.set_flags(SceneFlags::NONE);
    scene.set_build_quality(BuildQuality::MEDIUM);
    let mut geometry = device
        .create_geometry(GeometryKind::TRIANGLE)
        .map_err(EmbreeError::Geometry)?;
    geometry.set_build_quality(BuildQuality::MEDIUM);
    geometry
        .set_new_buffer::<[f32; 3]>(BufferUsage::VERTEX, 0, Format::FLOAT3, 12, positions.len())
        .map_err(EmbreeError::Geometry)?
        .copy_from_slice(positions);
    geometry
        .set_new_buffer::<[u32; 3]>(BufferUsage::INDEX, 0, Format::UINT3, 12, indices.len())
        .map_err(EmbreeError::Geometry)?
        .copy_from_slice(indices);
    let geometry = geometry.commit();
    scene.attach_geometry(&geometry);
    check(&device).map_err(EmbreeError::Geometry)?;

    let before = allocated.load(Ordering::Relaxed);
    let start = Instant::now();
    scene.commit();
    let build_seconds = start.elapsed().as_secs_f64();
    check(&device).map_err(EmbreeError::Build)?;
    let bvh_bytes = (allocated.load(Ordering::Relaxed) - before).max(0) as usize;
    // lancer builds second, in a process where Embree's BVH already holds its memory: the
    // first build of a fresh process can find the machine's memory in a better state (with
    // lancer's BVH in huge pages first, Embree's build took 0.73-1.13 s instead of
    // 0.57-0.79 s), and the advantage, if any, goes to Embree.
    let lancer = Bench::new(mesh);

    let mut ours = [Best::default(), Best::default()];
    let mut theirs = [Best::default(), Best::default()];
    for (set, coherent) in [true, false].into_iter().enumerate() {
        let rays = if coherent { &lancer.coherent } else { &lancer.incoherent };
        for _ in 0..repeats.max(1) {
            ours[set].add(lancer.trace(coherent));
            theirs[set].add(trace_embree(&scene, rays, coherent));
        }
    }
    let [coherent, incoherent] = &theirs;
    let embree = TraceReport {
        triangles: lancer.triangles(),
        build_seconds,
        bvh_bytes,
        coherent_mrays_per_s: coherent.mrays_per_s(lancer.coherent.len()),
        incoherent_mrays_per_s: incoherent.mrays_per_s(lancer.incoherent.len()),
        threads,
        hits_coherent: count_hits(&coherent.ts),
        hits_incoherent: count_hits(&incoherent.ts),
    };
    Ok(EmbreeComparison {
        mismatches_coherent: mismatches(&ours[0].ts, &coherent.ts),
        mismatches_incoherent: mismatches(&ours[1].ts, &incoherent.ts),
        lancer: lancer.report(&ours[0], &ours[1]),
        embree,
    })
}

/// An Embree device whose build threads number `threads`.
///
/// The `embree3` crate sets the flush-to-zero and denormals-are-zero modes of the thread that
/// creates a device; it is created on a short-lived thread of its own so that the rayon workers
/// (which trace for lancer as well as for Embree) keep the same floating-point mode for both.
fn new_device(threads: usize) -> Result<Device, EmbreeError> {
    let config = Config {
        threads: threads as u32,
        ..Config::default()
    };
    std::thread::scope(|s| s.spawn(move || Device::with_config(config)).join())
        .unwrap_or(Err(embree3::Error::UNKNOWN))
        .map_err(EmbreeError::Device)
}

/// The device's pending error, if any (reading it clears it).
fn check(device: &Device) -> Result<(), embree3::Error> {
    match device.get_error() {
        embree3::Error::NONE => Ok(()),
        e => Err(e),
    }
}

/// Closest hit of every ray through `scene` with `rtcIntersect1`, in parallel; the hit
/// distances (∞ for misses) and the seconds taken.
fn trace_embree(scene: &Scene, rays: &[Ray], coherent: bool) -> (Vec<f32>, f64) {
    let start = Instant::now();
    let ts: Vec<f32> = rays
        .par_chunks(4096)
        .flat_map_iter(|c| {
            let mut ctx = if coherent {
                IntersectContext::coherent()
            } else {
                IntersectContext::incoherent()
            };
            c.iter().map(move |r| {
                let ray = embree3::Ray::segment(r.o.to_array(), r.d.to_array(), 0.0, 1e37);
                let mut hit = RayHit::from_ray(ray);
                scene.intersect(&mut ctx, &mut hit);
                if hit.hit.is_valid() {
                    hit.ray.tfar
                } else {
                    f32::INFINITY
                }
            })
        })
        .collect();
    (ts, start.elapsed().as_secs_f64())
}

/// Rays on which the two lists of hit distances disagree: a hit against a miss, or two hits
/// more than [`T_TOLERANCE`] apart relative to the farther one.
pub fn mismatches(a: &[f32], b: &[f32]) -> u64 {
    a.iter()
        .zip(b)
        .filter(|&(&x, &y)| match (x.is_finite(), y.is_finite()) {
            (true, true) => (x - y).abs() > T_TOLERANCE * x.abs().max(y.abs()),
            (false, false) => false,
            _ => true,
        })
        .count() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mismatches_count_hit_against_miss_and_far_apart_distances() {
        let inf = f32::INFINITY;
        let a = [1.0, 2.0, inf, inf, 3.0];
        let b = [1.00005, 2.01, inf, 1.0, inf];
        assert_eq!(mismatches(&a, &b), 3);
    }

    #[test]
    fn embree_agrees_with_lancer_on_an_icosphere() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let c = pool
            .install(|| bench_trace(crate::mesh::icosphere(3, 0.1), 1))
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.embree.triangles, c.lancer.triangles);
        assert_eq!(c.embree.threads, 2);
        assert!(c.embree.build_seconds > 0.0 && c.embree.bvh_bytes > 0);
        assert!(c.lancer.hits_coherent > 100_000 && c.lancer.hits_incoherent > 500_000);
        // Embree's default (non-robust) triangle test may lose a ray through an edge or a
        // vertex that lancer's watertight test keeps: a handful in 2^20, never more.
        assert!(c.mismatches_coherent < 100, "{c:?}");
        assert!(c.mismatches_incoherent < 100, "{c:?}");
        let d = |a: u64, b: u64| a.abs_diff(b);
        assert!(d(c.lancer.hits_coherent, c.embree.hits_coherent) <= c.mismatches_coherent);
        assert!(d(c.lancer.hits_incoherent, c.embree.hits_incoherent) <= c.mismatches_incoherent);
    }
}
