//! BVH build and traversal on a generated mesh: `cargo bench --bench bvh`. CI compiles this
//! (clippy --all-targets) but does not run it; the figures in the README come from
//! `lancer bench-trace`, which traces the specified ray sets.

use divan::counter::ItemsCount;
use divan::Bencher;
use lancer::shape::MeshData;

fn main() {
    divan::main();
}

/// Icosphere subdivision levels: 5 (20,480 triangles) and 7 (327,680).
const LEVELS: [u32; 2] = [5, 7];

#[divan::bench(args = LEVELS, sample_count = 5)]
fn build(bencher: Bencher, level: u32) {
    let mesh = lancer::mesh::icosphere(level, 0.1);
    bencher
        .counter(ItemsCount::new(mesh.indices.len()))
        .bench(|| MeshData::new(mesh.clone()).bvh.node_count());
}

#[divan::bench(args = LEVELS, sample_count = 5)]
fn closest_hit_incoherent(bencher: Bencher, level: u32) {
    let mesh = lancer::mesh::icosphere(level, 0.1);
    let (lo, hi) = mesh.bounds();
    let data = MeshData::new(mesh);
    let rays: Vec<_> = lancer::bench::incoherent_rays(lo, hi)
        .into_iter()
        .take(1 << 16)
        .collect();
    bencher
        .counter(ItemsCount::new(rays.len()))
        .bench(|| rays.iter().filter(|r| data.intersect(r, 1e37).is_some()).count());
}

#[divan::bench(args = LEVELS, sample_count = 5)]
fn closest_hit_coherent(bencher: Bencher, level: u32) {
    let data = MeshData::new(lancer::mesh::icosphere(level, 0.1));
    let rays: Vec<_> = lancer::bench::coherent_rays().into_iter().step_by(16).collect();
    bencher
        .counter(ItemsCount::new(rays.len()))
        .bench(|| rays.iter().filter(|r| data.intersect(r, 1e37).is_some()).count());
}
