//! A counting global allocator with a cap, for the `scenario` target (and the smoke test): a
//! scenario of a few kilobytes must never make coop allocate hundreds of megabytes — the memory
//! estimate has to refuse a big team or a big recording *before* anything is allocated.
//!
//! Without sanitizers (`-s none`) libFuzzer's `-malloc_limit_mb` sees no allocation (it needs
//! the sanitizers' malloc hooks), so the cap is enforced here, in the allocator itself:
//!
//! * any single allocation (or reallocation) above [`MAX_ONE_BYTES`] aborts the process;
//! * live heap bytes above [`MAX_LIVE_BYTES`] abort the process.
//!
//! An abort is what libFuzzer reports as a crash (`deadly signal`), with the input saved in
//! `artifacts/scenario/`. An allocator must not unwind, hence abort rather than panic.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The largest single allocation a scenario may cause: 256 MiB.
pub const MAX_ONE_BYTES: usize = 256 << 20;
/// The most heap a scenario may hold at once (all threads): 1 GiB.
pub const MAX_LIVE_BYTES: usize = 1 << 30;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// `System`, counting, with the caps above.
pub struct Capped;

fn over(what: &[u8]) -> ! {
    // Unbuffered and allocation-free.
    let _ = std::io::stderr().write_all(what);
    std::process::abort()
}

fn grow(by: usize) {
    let live = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    if live > MAX_LIVE_BYTES {
        over(b"coop_fuzz::alloc: more than MAX_LIVE_BYTES live\n");
    }
    PEAK.fetch_max(live, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to `System` unchanged; the counters only observe sizes.
unsafe impl GlobalAlloc for Capped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if layout.size() > MAX_ONE_BYTES {
            over(b"coop_fuzz::alloc: one allocation above MAX_ONE_BYTES\n");
        }
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if layout.size() > MAX_ONE_BYTES {
            over(b"coop_fuzz::alloc: one allocation above MAX_ONE_BYTES\n");
        }
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > MAX_ONE_BYTES {
            over(b"coop_fuzz::alloc: one reallocation above MAX_ONE_BYTES\n");
        }
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                grow(new_size - layout.size());
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

/// Live heap bytes now (0 unless [`Capped`] is the global allocator).
#[must_use]
pub fn live() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// The most heap bytes live at once so far.
#[must_use]
pub fn peak() -> usize {
    PEAK.load(Ordering::Relaxed)
}
