//! The zero-allocation tests' counting allocator: the runtime's ([`wbc_runtime::alloc_count`]).
//! A test binary installs it with `#[global_allocator] static GLOBAL: Counting = Counting;` and
//! reads [`allocations`] around the code under test; [`trace_next`] prints the backtrace of the
//! next allocation (to find one).
#![allow(unused_imports)]

pub use wbc_runtime::alloc_count::{allocations, trace_next, Counting};
