//! Task targets of the position formulation: increments instead of accelerations,
//! docs/method.md §6.5 (eq. 21 and the fifth to seventh terms of eq. 2).
//!
//! Every task row keeps its Jacobian and asks for the rate
//!
//! ```text
//! J q̇^c = v^r + k (p^r − p^a),    q̇^c = Δq^c / dt,    k = k_p / k_d          (21)
//! ```
//!
//! the CoM target of eq. 21 (`Δc^t/dt = k (c^r − c^a) + Δc^r/dt`) for every kind. `k = k_p/k_d`
//! is the first-order gain the task's PD of (2.1) leaves when its acceleration is neglected
//! (`k_d ė + k_p e = 0`), the quasi-static reading eq. 21 makes: the same task file tracks with
//! the same time constant in both formulations (`k = √k_p` when `k_d = 0`).

use crate::controller::state::State;
use crate::controller::task::TaskRows;
use crate::program::{Program, TaskKind};
use crate::spatial::V3;

/// The first-order gain of a row with PD gains `kp`, `kd`.
#[inline]
pub(crate) fn gain(kp: f64, kd: f64) -> f64 {
    if kd > 0.0 {
        kp / kd
    } else {
        kp.sqrt()
    }
}

/// Overwrites every task row's right-hand side with its rate target. The rows' errors are
/// those of the commanded configuration the tick is assembled at; a CoM task's are shifted by
/// `com_offset = c(q^c) − c^a` to eq. 21's error of the measured CoM, `c^r − c^a`.
pub(crate) fn fill(program: &Program, state: &State, com_offset: V3, tasks: &mut [TaskRows]) {
    for (ti, t) in tasks.iter_mut().enumerate() {
        let (tp, r) = (&program.tasks[ti], &state.tasks[ti]);
        let shift = matches!(tp.kind, TaskKind::Com);
        for i in 0..t.dim() {
            let e = t.error()[i] + if shift { com_offset[i] } else { 0.0 };
            t.rhs_mut()[i] = r.vel[i] + gain(tp.kp[i], tp.kd[i]) * e;
        }
    }
}
