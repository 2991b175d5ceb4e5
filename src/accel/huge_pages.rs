//! Transparent huge pages for the arrays that traversal reads all over: the wide nodes and
//! the triangle blocks of a large mesh (tens of megabytes, visited in no order by incoherent
//! rays). With 4 KB pages nearly every node or block a ray reaches on a mesh of a million
//! triangles misses the TLB and costs a page walk; with 2 MB pages the whole hierarchy of
//! such a mesh fits the TLB. Linux gives 2 MB pages to anonymous memory it is asked to
//! (`madvise(MADV_HUGEPAGE)`) where the transparent-huge-page setting is `madvise`, the
//! default of Debian and Ubuntu; Intel Embree asks the same way for its BVH. Elsewhere, and
//! where the kernel declines, this does nothing: it is a hint, never an error.

/// Arrays smaller than this are left alone: they cover less than one 2 MB page.
const MIN_BYTES: usize = 2 << 20;

/// Asks for huge pages behind the whole capacity of `v`, to be called before its spare
/// capacity is first written (the kernel chooses the page size when a page is first touched;
/// pages already touched stay small). A later reallocation of `v` loses the hint.
pub(super) fn advise<T>(v: &mut Vec<T>) {
    let bytes = v.capacity() * std::mem::size_of::<T>();
    if bytes < MIN_BYTES {
        return;
    }
    #[cfg(target_os = "linux")]
    {
        // madvise takes page-aligned ranges: the capacity's whole 4 KB pages (a larger page
        // size only shrinks the range further; the kernel rounds to what it can back).
        const PAGE: usize = 4096;
        let start = v.as_mut_ptr() as usize;
        let first = start.next_multiple_of(PAGE);
        let end = (start + bytes) & !(PAGE - 1);
        if end > first {
            // SAFETY: the range lies inside `v`'s allocation, which this process owns;
            // MADV_HUGEPAGE changes no contents and no permissions, only how the kernel backs
            // pages not yet touched. A refusal (EINVAL on kernels without THP) is ignored.
            unsafe {
                libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advice_keeps_contents_and_capacity() {
        let mut v: Vec<u64> = Vec::with_capacity(3 << 20);
        let cap = v.capacity();
        advise(&mut v);
        v.extend((0..(3u64 << 20)).map(|i| i ^ 0x5555));
        assert_eq!(v.capacity(), cap);
        assert!(v.iter().enumerate().all(|(i, &x)| x == i as u64 ^ 0x5555));
        // Small and empty vectors are left alone.
        let mut small: Vec<u8> = Vec::with_capacity(16);
        advise(&mut small);
        advise(&mut Vec::<u8>::new());
    }
}
