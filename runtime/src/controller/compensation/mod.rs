//! Torques added to the QP's solution for what the model does not hold (docs/method.md §7):
//! injected joint damping (`damping.rs`, eq. (7.2)) and known joint friction (`friction.rs`,
//! eq. (7.3)).
//!
//! They are added after the QP, not inside it: a known torque inside the QP's dynamics would
//! only be planned around (the QP would cancel the damping it was asked to inject), whereas
//! added to the command it acts on the plant, which is the point. The sum is clamped to the
//! current torque limits; the state is finite when this runs (checked by the tick), so the
//! result is too.

mod damping;
mod friction;

use crate::model::Model;
use crate::program::CompensationProgram;

/// Why a program's compensation cannot be executed.
pub(crate) fn validate(c: &CompensationProgram, nj: usize) -> Result<(), &'static str> {
    let vectors = [&c.damping, &c.coulomb, &c.viscous, &c.smoothing];
    if vectors.iter().any(|v| v.len() != nj) {
        return Err("compensation vectors of another length than the joints");
    }
    let non_negative = |v: &Vec<f64>| v.iter().all(|x| x.is_finite() && *x >= 0.0);
    if !vectors[..3].iter().all(|v| non_negative(v)) {
        return Err("a negative or non-finite compensation coefficient");
    }
    if !c.smoothing.iter().all(|x| x.is_finite() && *x > 0.0) {
        return Err("a friction smoothing velocity that is not positive and finite");
    }
    Ok(())
}

/// `τ_k ← clamp(τ_k − d_k q̇_k + f_c,k tanh(q̇_k/ε_k) + f_v,k q̇_k, [τmin_k, τmax_k])` for every
/// joint `k` (eqs. (7.2), (7.3)); `v` is the full velocity vector.
pub(crate) fn apply(
    c: &CompensationProgram,
    model: &Model,
    v: &[f64],
    lower: &[f64],
    upper: &[f64],
    tau: &mut [f64],
) {
    for (k, t) in tau.iter_mut().enumerate() {
        let qd = v[model.joint_v_index(k)];
        let added = damping::torque(c.damping[k], qd)
            + friction::torque(c.coulomb[k], c.viscous[k], c.smoothing[k], qd);
        let sum = *t + added;
        // Never NaN out: a non-finite sum (impossible for a validated program) keeps the QP's.
        if sum.is_finite() {
            *t = sum.clamp(lower[k], upper[k]);
        }
    }
}
