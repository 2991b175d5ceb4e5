//! A kd-tree over photons (Jensen 2001, §6): the photon array itself, reordered so that every
//! range `[lo, hi)` has its median element at `lo + (hi − lo)/2`, split along the axis of the
//! range's largest extent, down to leaves of at most [`LEAF`] photons that queries scan. No
//! pointers: besides the photons the tree holds one byte per photon for the split axes and a
//! copy of the positions (12 bytes each, packed, so traversal touches less memory). Built by parallel median selection (rayon), deterministically: the same photons
//! give the same tree whatever the thread count.

use super::Photon;
use crate::math::Vec3A;
use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Ranges at least this long build their two halves in parallel.
const PARALLEL_BELOW: usize = 8192;
/// Ranges this short are leaves, scanned by queries.
pub const LEAF: usize = 8;

/// The photons, in kd-tree order.
#[derive(Clone, Debug, Default)]
pub struct KdTree {
    photons: Vec<Photon>,
    positions: Vec<[f32; 3]>,
    axes: Vec<u8>,
}

/// A photon found by a query: its squared distance and index in [`KdTree::photons`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// Squared distance to the query point.
    pub d2: f32,
    /// Index into [`KdTree::photons`].
    pub index: u32,
}

impl Eq for Neighbour {}
impl PartialOrd for Neighbour {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Neighbour {
    fn cmp(&self, o: &Self) -> Ordering {
        self.d2.total_cmp(&o.d2).then(self.index.cmp(&o.index))
    }
}

thread_local! {
    /// Per-thread heap storage for k-nearest queries, reused so queries do not allocate.
    static HEAP: RefCell<Vec<Neighbour>> = const { RefCell::new(Vec::new()) };
}

impl KdTree {
    /// Builds the tree (in the current rayon pool).
    pub fn build(mut photons: Vec<Photon>) -> Self {
        let mut axes = vec![0u8; photons.len()];
        build(&mut photons, &mut axes);
        let positions = photons.iter().map(|p| p.p).collect();
        Self {
            photons,
            positions,
            axes,
        }
    }

    /// The photons in tree order.
    pub fn photons(&self) -> &[Photon] {
        &self.photons
    }

    /// Number of photons.
    pub fn len(&self) -> usize {
        self.photons.len()
    }

    /// True when the tree holds no photon.
    pub fn is_empty(&self) -> bool {
        self.photons.is_empty()
    }

    /// Bytes of memory held (photons and split axes).
    pub fn memory_bytes(&self) -> usize {
        self.photons.capacity() * std::mem::size_of::<Photon>() + self.positions.capacity() * 12 + self.axes.capacity()
    }

    /// The (at most) `k` photons nearest to `p` closer than √`max_r2`, passed to `f` (in no
    /// particular order) together with the squared radius of the search: the distance of the
    /// k-th photon when `k` were found, else `max_r2`.
    pub fn knn(&self, p: Vec3A, k: usize, max_r2: f32, mut f: impl FnMut(&[Neighbour], f32)) {
        HEAP.with(|cell| {
            let mut storage = cell.take();
            storage.clear();
            let mut heap = BinaryHeap::from(storage);
            let mut r2 = max_r2;
            self.knn_in(0, self.photons.len(), p, k.max(1), &mut heap, &mut r2);
            let found = heap.into_vec();
            let r2 = if found.len() >= k { r2 } else { max_r2 };
            f(&found, r2);
            cell.replace(found);
        });
    }

    fn knn_in(&self, lo: usize, hi: usize, p: Vec3A, k: usize, heap: &mut BinaryHeap<Neighbour>, r2: &mut f32) {
        if hi - lo <= LEAF {
            for i in lo..hi {
                self.offer(i, p, k, heap, r2);
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let axis = self.axes[mid] as usize;
        let delta = p[axis] - self.positions[mid][axis];
        let (near, far) = if delta < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.knn_in(near.0, near.1, p, k, heap, r2);
        self.offer(mid, p, k, heap, r2);
        if delta * delta < *r2 {
            self.knn_in(far.0, far.1, p, k, heap, r2);
        }
    }

    /// Considers photon `i` for the k nearest.
    #[inline]
    fn offer(&self, i: usize, p: Vec3A, k: usize, heap: &mut BinaryHeap<Neighbour>, r2: &mut f32) {
        let d2 = (Vec3A::from_array(self.positions[i]) - p).length_squared();
        if d2 < *r2 {
            if heap.len() == k {
                heap.pop();
            }
            heap.push(Neighbour { d2, index: i as u32 });
            if heap.len() == k {
                *r2 = heap.peek().map_or(*r2, |n| n.d2);
            }
        }
    }

    /// Calls `f` with every photon closer to `p` than √`r2` and its squared distance, in a
    /// fixed order (the tree's), so sums over them are deterministic.
    pub fn within(&self, p: Vec3A, r2: f32, mut f: impl FnMut(&Photon, f32)) {
        self.within_in(0, self.photons.len(), p, r2, &mut f);
    }

    fn within_in(&self, lo: usize, hi: usize, p: Vec3A, r2: f32, f: &mut impl FnMut(&Photon, f32)) {
        if hi - lo <= LEAF {
            for i in lo..hi {
                let d2 = (Vec3A::from_array(self.positions[i]) - p).length_squared();
                if d2 < r2 {
                    f(&self.photons[i], d2);
                }
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let axis = self.axes[mid] as usize;
        let delta = p[axis] - self.positions[mid][axis];
        if delta < 0.0 || delta * delta < r2 {
            self.within_in(lo, mid, p, r2, f);
        }
        let d2 = (Vec3A::from_array(self.positions[mid]) - p).length_squared();
        if d2 < r2 {
            f(&self.photons[mid], d2);
        }
        if delta >= 0.0 || delta * delta < r2 {
            self.within_in(mid + 1, hi, p, r2, f);
        }
    }
}

fn build(photons: &mut [Photon], axes: &mut [u8]) {
    let n = photons.len();
    if n <= LEAF {
        return;
    }
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    for ph in photons.iter() {
        lo = lo.min(ph.position());
        hi = hi.max(ph.position());
    }
    let e = hi - lo;
    let axis = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let mid = n / 2;
    photons.select_nth_unstable_by(mid, |a, b| a.p[axis].total_cmp(&b.p[axis]));
    axes[mid] = axis as u8;
    let (pl, rest) = photons.split_at_mut(mid);
    let (al, arest) = axes.split_at_mut(mid);
    let (pr, ar) = (&mut rest[1..], &mut arest[1..]);
    if n >= PARALLEL_BELOW {
        rayon::join(|| build(pl, al), || build(pr, ar));
    } else {
        build(pl, al);
        build(pr, ar);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    fn random_photons(n: usize, seed: u64) -> Vec<Photon> {
        let mut rng = Rng::new(seed, 1);
        (0..n)
            .map(|i| {
                let p = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform() * 0.3);
                Photon::new(p, Vec3A::Z, crate::spectrum::Spectrum::ONE, i as u32, false)
            })
            .collect()
    }

    #[test]
    fn knn_and_radius_queries_match_brute_force() {
        let photons = random_photons(20_000, 5);
        let tree = KdTree::build(photons.clone());
        assert_eq!(tree.len(), photons.len());
        let mut rng = Rng::new(8, 2);
        for _ in 0..200 {
            let q = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform() * 0.3);
            let mut d: Vec<f32> = photons.iter().map(|p| (p.position() - q).length_squared()).collect();
            d.sort_by(f32::total_cmp);
            let k = 1 + (rng.uniform() * 60.0) as usize;
            let max_r2 = 0.01;
            tree.knn(q, k, max_r2, |found, r2| {
                let expect = d.iter().filter(|&&x| x < max_r2).take(k).count();
                assert_eq!(found.len(), expect);
                let mut got: Vec<f32> = found.iter().map(|n| n.d2).collect();
                got.sort_by(f32::total_cmp);
                assert_eq!(&got[..], &d[..expect]);
                if expect == k {
                    assert_eq!(r2, d[k - 1]);
                } else {
                    assert_eq!(r2, max_r2);
                }
            });
            let r2 = 0.002;
            let mut count = 0;
            tree.within(q, r2, |_, d2| {
                assert!(d2 < r2);
                count += 1;
            });
            assert_eq!(count, d.iter().filter(|&&x| x < r2).count());
        }
    }

    #[test]
    fn build_is_the_same_on_any_thread_count() {
        let photons = random_photons(50_000, 6);
        let build_on = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| KdTree::build(photons.clone()))
        };
        let (a, b) = (build_on(1), build_on(3));
        assert_eq!(a.photons, b.photons);
        assert_eq!(a.axes, b.axes);
    }
}
