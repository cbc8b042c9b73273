//! A counting global allocator, to check that a control loop allocates nothing: the system
//! allocator with a per-thread count of allocations (`alloc`, `alloc_zeroed`, `realloc`).
//!
//! The binary that embeds wbc installs it once (a library cannot):
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: wbc_runtime::alloc_count::Counting = wbc_runtime::alloc_count::Counting;
//! ```
//!
//! and reads [`allocations`] before and after the loop. Our zero-allocation tests, the C ABI's
//! `wbc_allocations()` and Python's `wbc.allocations()` read it. The count is per thread: the
//! loop runs on its caller's thread (the runtime starts none), and other threads (a test
//! harness's, an interpreter's) must not count against it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

/// The counting allocator (see the module's documentation).
pub struct Counting;

thread_local! {
    // Const-initialised and without destructor: reading or bumping it never allocates.
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}
static TRACE: AtomicBool = AtomicBool::new(false);

fn count() {
    // `try_with`: during thread teardown the slot may be gone; those allocations are no loop's.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
    // A plain load first: no shared write on every allocation of the embedding program.
    if TRACE.load(Ordering::Relaxed) && TRACE.swap(false, Ordering::SeqCst) {
        // The capture allocates too; `TRACE` is already off, so it prints once.
        eprintln!("{}", std::backtrace::Backtrace::force_capture());
    }
}

// SAFETY: every call defers to the system allocator with the same arguments.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

/// Allocations of the calling thread so far (0 where [`Counting`] is not the global allocator).
pub fn allocations() -> u64 {
    ALLOCS.with(|c| c.get())
}

/// Prints the backtrace of the next allocation of any thread, to find one that should not be.
pub fn trace_next() {
    TRACE.store(true, Ordering::SeqCst);
}
