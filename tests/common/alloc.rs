//! A counting global allocator for the zero-allocation tests. A test binary installs it with
//! `#[global_allocator] static GLOBAL: Counting = Counting;` and reads [`allocations`] around the
//! code under test; [`trace_next`] prints the backtrace of the next allocation (to find one).
//!
//! Allocations are counted per thread: the control loop under test runs on the test's thread,
//! and the test harness's own threads (its "has been running for over 60 seconds" notices on a
//! loaded machine, other tests of the binary) must not count against it. The runtime starts no
//! threads, so nothing of the loop is missed.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

/// Counts every `alloc` and `realloc` of the calling thread, then defers to the system
/// allocator.
pub struct Counting;

thread_local! {
    // Const-initialised and without destructor: reading it never allocates.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}
static TRACE: AtomicBool = AtomicBool::new(false);

fn count() {
    // `try_with`: during thread teardown the slot may be gone; such allocations are not the
    // loop's.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        if TRACE.swap(false, Ordering::SeqCst) {
            eprintln!("{}", std::backtrace::Backtrace::force_capture());
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

/// Allocations of the calling thread so far.
pub fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}

/// Prints the backtrace of the next allocation.
pub fn trace_next() {
    TRACE.store(true, Ordering::SeqCst);
}
