//! The full radiosity system, B = E + ρ·(H_direct + F·B), every form factor computed
//! (with visibility) and stored, solved by Gauss–Seidel sweeps (Goral, Torrance, Greenberg
//! & Battaile 1984; Cohen & Greenberg 1985). Memory and time grow as N²: for small scenes
//! and as the reference the other methods are tested against.

use super::formfactor::{element_pair, element_visibility};
use super::problem::{Problem, Sides, SolveStats};
use rayon::prelude::*;

/// Most patches the matrix method takes by default (its form factors then need up to a few GiB);
/// `--limit matrix_patches=N` ([`crate::scene::Limit::MatrixPatches`]) raises it.
pub const MAX_MATRIX_PATCHES: usize = 20_000;

/// One non-zero form factor of a row: source patch, F·V, receiver side, source side.
#[derive(Clone, Copy, Debug)]
struct Entry {
    j: u32,
    k: f32,
    rs: u8,
    ss: u8,
}

/// Solves the full system; returns each patch's irradiance.
pub fn solve(pb: &Problem) -> (Vec<Sides>, SolveStats) {
    let p = pb.patches;
    let n = p.elements.len();
    (pb.progress)("form factors", 0.0);
    let rows: Vec<Vec<Entry>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let r = &p.elements[i];
            if r.rho.max_element() <= 0.0 {
                return Vec::new();
            }
            (0..n)
                .filter(|&j| j != i)
                .filter_map(|j| {
                    let (f, rs, ss) = element_pair(p, r, &p.elements[j])?;
                    let v = element_visibility(p, pb.vis, i as u32, j as u32, pb.visibility_rays, pb.seed);
                    (v > 0.0).then_some(Entry {
                        j: j as u32,
                        k: f * v,
                        rs,
                        ss,
                    })
                })
                .collect()
        })
        .collect();
    let links: usize = rows.iter().map(Vec::len).sum();
    let reference = pb.reference_power().max(1e-30);
    let mut h: Vec<Sides> = pb.direct.to_vec();
    let mut b: Vec<Sides> = (0..n).map(|i| pb.radiosity(i, &h[i])).collect();
    let mut stats = SolveStats {
        patches: n as u64,
        links: links as u64,
        memory_bytes: (links * std::mem::size_of::<Entry>()
            + n * 2 * std::mem::size_of::<Sides>()
            + pb.vis.memory_bytes()) as u64,
        ..Default::default()
    };
    while stats.iterations < pb.max_iterations {
        let mut change = 0.0;
        for i in 0..n {
            let mut hi = pb.direct[i];
            for e in &rows[i] {
                hi[e.rs as usize] += b[e.j as usize][e.ss as usize] * e.k;
            }
            let nb = pb.radiosity(i, &hi);
            change += pb.power(i, &[nb[0] - b[i][0], nb[1] - b[i][1]]);
            b[i] = nb;
            h[i] = hi;
        }
        stats.iterations += 1;
        stats.residual = change / reference;
        (pb.progress)(
            &format!("sweep {}, change {:.2e}", stats.iterations, stats.residual),
            (pb.tolerance as f64 / stats.residual.max(1e-30)).min(1.0) as f32,
        );
        // A system that does not converge (no shadows in a closed scene) stops here.
        if stats.residual <= pb.tolerance as f64 || !stats.residual.is_finite() {
            break;
        }
    }
    (h, stats)
}
