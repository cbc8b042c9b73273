//! The epigraph rows of the minimax load term, docs/method.md §6.4 (eq. 2, first term): for every
//! load joint `j`, `±τ_j/τmct,j − t ≤ 0` with `τ_j = T_j x + n_a,j`, two rows touching the
//! columns of `T_j` and the column of `t`. Enforced from the term's level on, relaxed above it.
//! Over `x = x₀ + M y`: `(±T_j M/τmct,j − M_t) y ≤ −(±τ₀,j/τmct,j − x₀,t)`.

use super::{IneqRows, Param, RowMap};
use crate::controller::load::Loads;
use crate::qp::problem::Worst;
use crate::qp::ConstraintRef;

/// Writes the epigraph rows (if the program has the minimax term).
pub(crate) fn fill(rows: &RowMap, loads: &Loads, p: &Param<'_>, out: &mut IneqRows<'_>) {
    let (Some(r0), Some(tc)) = (rows.load, loads.t_col) else {
        return;
    };
    let k = out.c.ncols();
    for (i, j, inv) in loads.scaled() {
        for col in 0..k {
            let a = inv * p.tm[(j, col)];
            let e = p.m(tc, col);
            out.c[(r0 + 2 * i, col)] = a - e;
            out.c[(r0 + 2 * i + 1, col)] = -a - e;
        }
        let tx = inv * p.tau0[j];
        for (row, sign) in [(r0 + 2 * i, 1.0), (r0 + 2 * i + 1, -1.0)] {
            out.l[row] = f64::NEG_INFINITY;
            out.u[row] = -(sign * tx - p.x0(tc));
        }
    }
}

/// Above the minimax term's level the epigraph rows are not constraints yet: `t` is free there.
pub(crate) fn relax(rows: &RowMap, loads: &Loads, k: usize, l: &mut [f64], u: &mut [f64]) {
    if let Some(r0) = rows.load {
        if !loads.enforced(k) {
            let r = r0..r0 + loads.epigraph_rows();
            l[r.clone()].fill(f64::NEG_INFINITY);
            u[r].fill(f64::INFINITY);
        }
    }
}

/// The rows' violation `±τ_j/τmct,j − t` by `x` and its torques `tau`, into `worst`.
pub(crate) fn violation(rows: &RowMap, loads: &Loads, x: &[f64], tau: &[f64], worst: &mut Worst) {
    let (Some(r0), Some(tc)) = (rows.load, loads.t_col) else {
        return;
    };
    for (i, j, inv) in loads.scaled() {
        for (row, sign) in [(r0 + 2 * i, 1.0), (r0 + 2 * i + 1, -1.0)] {
            worst.see(sign * inv * tau[j] - x[tc], ConstraintRef::Upper(row));
        }
    }
}
