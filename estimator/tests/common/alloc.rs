//! A counting global allocator: a test binary installs it with
//! `#[global_allocator] static GLOBAL: Counting = Counting;` and compares [`allocations`] before
//! and after the code under test. Counts are per thread, so the test harness's own threads do not
//! count against the loop under test.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts every `alloc` and `realloc` of the calling thread, then defers to the system allocator.
pub struct Counting;

thread_local! {
    // Const-initialised, no destructor: reading it never allocates.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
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
