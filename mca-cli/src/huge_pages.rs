//! The program's allocator: the system allocator, with large blocks marked for
//! transparent huge pages on Linux.
//!
//! A step reads the pair arrays through the incidence, partly out of order (the pairs an
//! automaton is side `j` of lie with lower automata). With 4 KiB pages a block of 1e5
//! automata, about 100 MB, spans some 25,000 pages, more than the processor's address
//! translation cache holds, so those reads also wait on page walks; 2 MiB pages cover
//! it with about 50. Kernels set to give huge pages only to memory that asks for them
//! (`/sys/kernel/mm/transparent_hugepage/enabled` = `madvise`, as on the machines this
//! was measured on) give them to the blocks of at least [`LARGE`] bytes this allocator
//! marks. Only where memory sits changes: no value does.

use std::alloc::{GlobalAlloc, Layout, System};

/// The system allocator, marking blocks of at least [`LARGE`] bytes for huge pages.
pub struct HugePages;

/// Smallest block marked for huge pages, bytes (two huge pages: smaller blocks would
/// rarely hold an aligned one).
pub const LARGE: usize = 4 << 20;

/// Size of a huge page, bytes.
#[cfg(target_os = "linux")]
const HUGE_PAGE: usize = 2 << 20;

/// Marks the whole huge pages inside the block `ptr..ptr + size` for huge pages.
#[inline]
fn advise(ptr: *mut u8, size: usize) {
    #[cfg(target_os = "linux")]
    if !ptr.is_null() && size >= LARGE {
        let start = (ptr as usize).next_multiple_of(HUGE_PAGE);
        let end = (ptr as usize + size) / HUGE_PAGE * HUGE_PAGE;
        if end > start {
            // SAFETY: the range lies inside the block just allocated, which this
            // program owns; the advice changes no contents, and a refusal (an error
            // return) leaves ordinary pages.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, size);
}

// SAFETY: every call is forwarded to the system allocator with the same arguments;
// `advise` only gives the kernel advice about the block returned.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract, forwarded.
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as above.
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as above.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        advise(p, new_size);
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_and_small_blocks_keep_their_contents_through_growth() {
        for size in [64, LARGE + 12_345] {
            let layout = Layout::from_size_align(size, 8).expect("layout");
            // SAFETY: a non-zero size; each block is freed with the layout it has.
            unsafe {
                let p = HugePages.alloc_zeroed(layout);
                assert!(!p.is_null(), "{size} B");
                let zeroed = std::slice::from_raw_parts(p, size);
                assert!(zeroed.iter().all(|&b| b == 0), "{size} B zeroed");
                for k in 0..size {
                    *p.add(k) = (k % 251) as u8;
                }
                let grown = HugePages.realloc(p, layout, 3 * size);
                assert!(!grown.is_null());
                let kept = std::slice::from_raw_parts(grown, size);
                assert!(kept.iter().enumerate().all(|(k, &b)| b == (k % 251) as u8));
                HugePages.dealloc(grown, Layout::from_size_align(3 * size, 8).expect("layout"));
            }
        }
    }
}
