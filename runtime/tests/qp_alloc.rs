//! Heap allocations of the QP backends, counted by a global allocator: zero for the dense
//! backend over 10,000 solves (warm, re-factorized, cold, infeasible, non-finite), and the exact
//! pinned count for clarabel.

#![allow(clippy::needless_range_loop)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use wbc_runtime::qp::clarabel::ALLOCATIONS_PER_SOLVE;
use wbc_runtime::qp::synthetic::{planted_qp, wbc_like, WBC_N};
use wbc_runtime::qp::{
    ClarabelBackend, ClarabelOptions, DenseBackend, DenseOptions, QpBackend, QpError,
};

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

fn note(bytes: usize) {
    // `try_with`: no panic if thread-local storage is being torn down.
    let _ = COUNTING.try_with(|c| {
        if c.get() {
            let _ = COUNT.try_with(|n| n.set(n.get() + 1));
            let _ = BYTES.try_with(|b| b.set(b.get() + bytes));
        }
    });
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` and returns (allocations, bytes) made by this thread meanwhile.
fn count<R>(f: impl FnOnce() -> R) -> (usize, usize, R) {
    COUNT.with(|n| n.set(0));
    BYTES.with(|b| b.set(0));
    COUNTING.with(|c| c.set(true));
    let r = f();
    COUNTING.with(|c| c.set(false));
    (COUNT.with(Cell::get), BYTES.with(Cell::get), r)
}

#[test]
fn dense_backend_never_allocates() {
    let mut qp = wbc_like(7, 5.0);
    let base = qp.clone();
    let other = planted_qp(8, WBC_N, 18, 34, 0.4);
    let mut dense = DenseBackend::for_problem(&qp, DenseOptions::default());
    let mut x = vec![0.0; WBC_N];
    let (mut ok, mut infeasible, mut nonfinite, mut reused, mut refactored) = (0, 0, 0, 0, 0);
    let (allocs, bytes, ()) = count(|| {
        for tick in 0..10_000usize {
            let phase = tick as f64 * 0.01;
            // References move every tick (vectors only).
            for j in 0..38 {
                qp.g_mut()[j] = base.g()[j] * (1.0 + 0.3 * (phase + j as f64).sin());
            }
            qp.b_mut()[0] = base.b()[0] + 5.0 * phase.cos();
            // The state moves every 10th tick: new matrices.
            if tick % 10 == 0 {
                let mut h = qp.h_mut();
                h[(0, 0)] = base.h()[(0, 0)] + 0.01 * (1.0 + phase.sin());
            }
            if tick % 100 == 50 {
                dense.reset();
            }
            let deliberately_infeasible = tick % 1000 == 999;
            if deliberately_infeasible {
                // fx − μ fz ≤ −1000 and −fx − μ fz ≤ −1000 with Σ fz ≤ 1000: impossible.
                qp.u_mut()[0] = -1000.0;
                qp.u_mut()[1] = -1000.0;
            }
            let poison = tick % 1000 == 500;
            if poison {
                qp.g_mut()[3] = f64::NAN;
            }
            let r = if tick % 250 == 125 {
                dense.solve(&other.qp, &mut x)
            } else {
                dense.solve(&qp, &mut x)
            };
            match r {
                Ok(info) => {
                    ok += 1;
                    if info.factorization_reused {
                        reused += 1;
                    } else {
                        refactored += 1;
                    }
                }
                Err(QpError::Infeasible {
                    constraint: Some(_),
                }) => infeasible += 1,
                Err(QpError::NonFinite(_)) => nonfinite += 1,
                Err(e) => panic!("tick {tick}: {e}"),
            }
            if deliberately_infeasible {
                qp.u_mut()[0] = 0.0;
                qp.u_mut()[1] = 0.0;
            }
            if poison {
                qp.g_mut()[3] = base.g()[3];
            }
        }
    });
    println!(
        "dense: {ok} ok ({reused} reused, {refactored} refactored), {infeasible} infeasible, \
         {nonfinite} non-finite; {allocs} allocations ({bytes} B)"
    );
    assert_eq!(infeasible, 10);
    assert_eq!(nonfinite, 10);
    assert!(reused > 5000 && refactored > 1000);
    assert_eq!(allocs, 0, "{bytes} bytes allocated");
}

#[test]
fn clarabel_allocation_count_is_pinned() {
    let mut qp = wbc_like(9, 5.0);
    let mut cl = ClarabelBackend::new(&qp, ClarabelOptions::default());
    let mut x = vec![0.0; WBC_N];
    cl.solve(&qp, &mut x).unwrap();
    let solves = 20;
    let (allocs, bytes, ()) = count(|| {
        for k in 0..solves {
            qp.g_mut()[0] += 0.01 * k as f64;
            cl.solve(&qp, &mut x).unwrap();
        }
    });
    println!(
        "clarabel: {allocs} allocations over {solves} solves ({} B per solve)",
        bytes / solves
    );
    assert_eq!(cl.rebuilds(), 0);
    assert_eq!(allocs, solves * ALLOCATIONS_PER_SOLVE);
}
