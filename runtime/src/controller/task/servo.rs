//! Servo feedback of a task's error (docs/method.md eq. (7.5)), for robots whose joints are PD
//! servos: the joints that move the task's frame get their servo targets offset by the joint
//! increment that removes the task error to first order,
//!
//! ```text
//! Δq_j = clamp(g · J_j⁺ e, ±limit),   Δq̇_j = g · J_j⁺ (v_ref − J v),   J_j⁺ = J_jᵀ (J_j J_jᵀ + λ² I)⁻¹   (7.5)
//! ```
//!
//! `J_j` the task Jacobian's joint columns (its support without the floating base), `e` the
//! task error `p_ref − p` and `v_ref − J v` its velocity error (masked axes free), `λ` a fixed
//! damping of the least squares. The servo's own stiffness and damping then act on the task
//! error at the servo's rate, which the torque the QP computes for the model cannot do when the
//! model lacks the joint's friction and rotor inertia: a swing foot's torque is set by the
//! foot's small link inertia, so its task gain, through an ankle with ten times that inertia and
//! 1 N m of friction, moves it far too little.
//! Off while a contact on the frame's body is active: the contact holds the frame there, and
//! its servo targets stay those of the solution.

use super::Rows;
use crate::model::Model;
use crate::program::{Program, ServoProgram};
use nalgebra::{Matrix6, Vector6};

/// Damping `λ²` of the least squares (m², rad²): the offset stays bounded near a singular
/// chain (a straight knee) and is the exact inverse elsewhere, to 1e-4 of the error.
const DAMPING: f64 = 1e-4;

/// One task's servo feedback: which joints it offsets, and which contacts switch it off.
pub(crate) struct ServoFeedback {
    /// `(joint index, v column)` of every joint column of the task's support.
    joints: Vec<(usize, usize)>,
    /// Contacts on the frame's body (either side of a self-contact).
    holders: Vec<usize>,
}

impl ServoFeedback {
    /// The joints of `support` (the task's `v̇` columns) and the contacts on `frame`'s body.
    pub fn new(program: &Program, frame: usize, support: &[usize]) -> ServoFeedback {
        let model: &Model = &program.model;
        let joints = (0..model.nj())
            .map(|k| (k, model.joint_v_index(k)))
            .filter(|(_, c)| support.contains(c))
            .collect();
        let body = model.frames[frame].body;
        let on_body = |f: usize| model.frames.get(f).is_some_and(|fr| fr.body == body);
        let holders = program
            .contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| on_body(c.frame) || c.other_frame.is_some_and(on_body))
            .map(|(i, _)| i)
            .collect();
        ServoFeedback { joints, holders }
    }

    /// Whether a contact holds the frame now (`active` per contact).
    pub fn held(&self, active: impl Fn(usize) -> bool) -> bool {
        self.holders.iter().any(|&c| active(c))
    }

    /// Adds eq. (7.5)'s offsets for `rows` (the tick's Jacobian, error and task velocity; `mask`
    /// the task's selected rows, `vel_ref` the reference velocity) to `offset` (positions) and
    /// `vel_offset` (velocities), one entry per joint each. Allocates nothing; a singular system
    /// (impossible with `λ > 0`) or a non-finite error adds nothing.
    pub fn add(
        &self,
        p: &ServoProgram,
        rows: &Rows,
        mask: &[bool],
        vel_ref: &[f64],
        offset: &mut [f64],
        vel_offset: &mut [f64],
    ) {
        let dim = rows.dim;
        // A = J_j J_jᵀ + λ² I over the task's selected rows, padded with the identity to 6 × 6
        // (an unselected axis then gets y = 0: it is left free, not held).
        let mut a = Matrix6::<f64>::identity();
        let mut e = Vector6::<f64>::zeros();
        let mut ev = Vector6::<f64>::zeros();
        for r in (0..dim).filter(|&r| mask[r]) {
            e[r] = rows.error[r];
            ev[r] = vel_ref[r] - rows.velocity[r];
            for s in (0..dim).filter(|&s| mask[s]) {
                let dot: f64 = self
                    .joints
                    .iter()
                    .map(|&(_, c)| rows.jac[c * dim + r] * rows.jac[c * dim + s])
                    .sum();
                a[(r, s)] = dot + if r == s { DAMPING } else { 0.0 };
            }
        }
        if !e.iter().chain(ev.iter()).all(|x| x.is_finite()) {
            return;
        }
        let Some(chol) = a.cholesky() else {
            return;
        };
        let (y, yv) = (chol.solve(&e), chol.solve(&ev));
        for &(k, c) in &self.joints {
            let dq: f64 = (0..dim).map(|r| rows.jac[c * dim + r] * y[r]).sum();
            let dv: f64 = (0..dim).map(|r| rows.jac[c * dim + r] * yv[r]).sum();
            let dq = (p.gain * dq).clamp(-p.limit, p.limit);
            if dq.is_finite() && dv.is_finite() {
                offset[k] += dq;
                vel_offset[k] += p.gain * dv;
            }
        }
    }
}
