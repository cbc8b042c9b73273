//! Live retuning: the numbers of a running controller changed between two ticks without
//! reallocating anything — task weights and PD gains, contact friction coefficients, joint
//! position and velocity limits, joint friction compensation — and a recompiled program of the
//! same structure swapped in whole ([`Controller::swap_program`]).
//!
//! Every value the tick reads from the program is read afresh each tick, so a setter writes into
//! the controller's copy of the program (what [`Controller::program`] shows) and the next tick
//! uses it. The only values derived from the program at construction that depend on a tunable
//! number are the linear friction-cone rows, which [`Controller::set_contact_friction`] rewrites
//! in place. Force bounds and torque limits already have their setters
//! ([`Controller::set_contact_force_bounds`], [`Controller::set_torque_limits`]).

use super::{ContactHandle, Controller, JointHandle, SetError, TaskHandle};
use crate::program::{CompensationProgram, Program};

/// Why [`Controller::swap_program`] refused a program: what differs from the running one's
/// structure (or which value is out of range). Nothing was changed.
#[derive(Clone, Debug, PartialEq)]
pub struct SwapError {
    /// The difference, naming the item (e.g. ``task `torso`: its kind or frames changed``).
    pub reason: String,
}

impl std::fmt::Display for SwapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "program not swappable: {} (instantiate a new controller instead)",
            self.reason
        )
    }
}

impl std::error::Error for SwapError {}

fn refuse(reason: impl Into<String>) -> Result<(), SwapError> {
    Err(SwapError {
        reason: reason.into(),
    })
}

/// `x ≥ 0` and finite, element-wise.
fn nonnegative(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite() && *x >= 0.0)
}

impl Controller {
    /// Sets a task's per-row weights (task dimension, ≥ 0; the level multiplier of the stack
    /// still applies) from the next tick on. Changes nothing on an error.
    #[must_use = "rejected weights leave the previous ones"]
    pub fn set_task_weight(&mut self, h: TaskHandle, weight: &[f64]) -> Result<(), SetError> {
        self.own(h.owner)?;
        let t = &mut self.program.tasks[h.index];
        SetError::check_lengths(t.weight.len(), &[weight])?;
        if !nonnegative(weight) {
            return Err(SetError::Bounds);
        }
        t.weight.copy_from_slice(weight);
        Ok(())
    }

    /// Sets a task's PD gains `kp` (1/s²) and `kd` (1/s), task dimension each, ≥ 0, from the
    /// next tick on. Changes nothing on an error.
    #[must_use = "rejected gains leave the previous ones"]
    pub fn set_task_gains(
        &mut self,
        h: TaskHandle,
        kp: &[f64],
        kd: &[f64],
    ) -> Result<(), SetError> {
        self.own(h.owner)?;
        let t = &mut self.program.tasks[h.index];
        SetError::check_lengths(t.kp.len(), &[kp, kd])?;
        if !nonnegative(kp) || !nonnegative(kd) {
            return Err(SetError::Bounds);
        }
        t.kp.copy_from_slice(kp);
        t.kd.copy_from_slice(kd);
        Ok(())
    }

    /// Sets a contact's friction coefficient `μ` (finite, > 0) from the next tick on: the
    /// pyramid and yaw rows of its linear cone, or its exact cone, are rewritten in place.
    #[must_use = "a rejected coefficient leaves the previous one"]
    pub fn set_contact_friction(&mut self, h: ContactHandle, mu: f64) -> Result<(), SetError> {
        self.own(h.owner)?;
        if !(mu.is_finite() && mu > 0.0) {
            return Err(SetError::Bounds);
        }
        let c = &mut self.program.contacts[h.index];
        c.mu = mu;
        self.plan.contacts[h.index].set_mu(c, mu);
        Ok(())
    }

    /// Sets a joint's position limits (rad or m, `lower ≤ upper`, infinite for none) from the
    /// next tick on; the program must enforce position limits (`[limits] position`).
    #[must_use = "rejected limits leave the previous ones"]
    pub fn set_joint_position_limits(
        &mut self,
        joint: JointHandle,
        lower: f64,
        upper: f64,
    ) -> Result<(), SetError> {
        self.own(joint.owner)?;
        let lim = &mut self.program.limits;
        if !lim.position {
            return Err(SetError::NotInProgram("joint position limits"));
        }
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(SetError::Bounds);
        }
        lim.q_lower[joint.index] = lower;
        lim.q_upper[joint.index] = upper;
        Ok(())
    }

    /// Sets a joint's velocity limit (rad/s or m/s, > 0, infinite for none) from the next tick
    /// on; the program must enforce velocity limits (`[limits] velocity`).
    #[must_use = "a rejected limit leaves the previous one"]
    pub fn set_joint_velocity_limit(
        &mut self,
        joint: JointHandle,
        v_max: f64,
    ) -> Result<(), SetError> {
        self.own(joint.owner)?;
        let lim = &mut self.program.limits;
        if !lim.velocity {
            return Err(SetError::NotInProgram("joint velocity limits"));
        }
        if v_max.is_nan() || v_max <= 0.0 {
            return Err(SetError::Bounds);
        }
        lim.v_max[joint.index] = v_max;
        Ok(())
    }

    /// Sets a joint's friction compensation (`[compensation]`): Coulomb torque (N m) and
    /// viscous coefficient (N m s/rad), both finite and ≥ 0, from the next tick on.
    #[must_use = "rejected coefficients leave the previous ones"]
    pub fn set_joint_friction(
        &mut self,
        joint: JointHandle,
        coulomb: f64,
        viscous: f64,
    ) -> Result<(), SetError> {
        self.own(joint.owner)?;
        let Some(c) = self.program.compensation.as_mut() else {
            return Err(SetError::NotInProgram("joint friction compensation"));
        };
        if !nonnegative(&[coulomb, viscous]) {
            return Err(SetError::Bounds);
        }
        c.coulomb[joint.index] = coulomb;
        c.viscous[joint.index] = viscous;
        Ok(())
    }

    /// Swaps in `program`, a recompilation of the running one whose structure is unchanged
    /// (same robot model, variables, constraint and task rows, levels, backend), between two
    /// ticks and without allocating: its task weights, gains and stored references, level
    /// multipliers, integral and disturbance settings, contact friction and force bounds,
    /// torque, position and velocity limits, regularisation and friction compensation replace
    /// the running ones. The new program's torque limits and contact force bounds replace those
    /// set at run time; task references, contact activity, integrals and the temperature
    /// estimate are kept. A program of another structure, or with a value out of range, is
    /// refused with the reason and changes nothing.
    pub fn swap_program(&mut self, program: &Program) -> Result<(), SwapError> {
        same_structure(&self.program, program)?;
        valid_values(program)?;
        let old = &mut self.program;
        for (t, n) in old.tasks.iter_mut().zip(&program.tasks) {
            t.weight.copy_from_slice(&n.weight);
            t.kp.copy_from_slice(&n.kp);
            t.kd.copy_from_slice(&n.kd);
            t.reference.copy_from_slice(&n.reference);
            t.integral = n.integral;
            t.disturbance = n.disturbance;
        }
        for (l, n) in old.levels.iter_mut().zip(&program.levels) {
            l.tasks.copy_from_slice(&n.tasks);
        }
        for (k, (c, n)) in old.contacts.iter_mut().zip(&program.contacts).enumerate() {
            c.mu = n.mu;
            c.fmin = n.fmin;
            c.fmax = n.fmax;
            c.active = n.active;
            self.plan.contacts[k].set_mu(c, n.mu);
            let s = &mut self.state.contacts[k];
            s.fmin = n.fmin;
            s.fmax = n.fmax;
        }
        let (l, n) = (&mut old.limits, &program.limits);
        l.torque_lower.copy_from_slice(&n.torque_lower);
        l.torque_upper.copy_from_slice(&n.torque_upper);
        l.q_lower.copy_from_slice(&n.q_lower);
        l.q_upper.copy_from_slice(&n.q_upper);
        l.v_max.copy_from_slice(&n.v_max);
        l.horizon = n.horizon;
        l.reg_acceleration = n.reg_acceleration;
        l.reg_torque = n.reg_torque;
        l.reg_wrench = n.reg_wrench;
        self.state.torque_lower.copy_from_slice(&n.torque_lower);
        self.state.torque_upper.copy_from_slice(&n.torque_upper);
        if let (Some(c), Some(n)) = (old.compensation.as_mut(), &program.compensation) {
            c.damping.copy_from_slice(&n.damping);
            c.coulomb.copy_from_slice(&n.coulomb);
            c.viscous.copy_from_slice(&n.viscous);
            c.smoothing.copy_from_slice(&n.smoothing);
        }
        Ok(())
    }
}

/// Whether `new` has the structure of `old`: everything the controller sized or derived at
/// construction is equal, and every swapped vector has the same length.
fn same_structure(old: &Program, new: &Program) -> Result<(), SwapError> {
    if new.version != old.version {
        return refuse("the program format version differs");
    }
    if new.model != old.model {
        return refuse("the robot model differs (URDF, root joint or frames changed)");
    }
    if new.controlled != old.controlled {
        return refuse("the controlled joints differ");
    }
    if new.formulation != old.formulation || new.solver != old.solver {
        return refuse("the formulation or the solver settings differ");
    }
    if new.dt != old.dt {
        return refuse(format!("dt changed from {} to {} s", old.dt, new.dt));
    }
    if new.layout != old.layout {
        return refuse("the QP layout differs (variables or rows changed)");
    }
    if new.contacts.len() != old.contacts.len() {
        return refuse(format!(
            "{} contacts instead of {}",
            new.contacts.len(),
            old.contacts.len()
        ));
    }
    for (o, n) in old.contacts.iter().zip(&new.contacts) {
        let same = o.name == n.name
            && o.frame == n.frame
            && o.other_frame == n.other_frame
            && o.normal == n.normal
            && o.model == n.model
            && o.cone == n.cone
            && o.regularization == n.regularization;
        if !same {
            return refuse(format!(
                "contact `{}`: its frame, model, cone or regularisation changed",
                o.name
            ));
        }
    }
    if new.tasks.len() != old.tasks.len() {
        return refuse(format!(
            "{} tasks instead of {}",
            new.tasks.len(),
            old.tasks.len()
        ));
    }
    for (o, n) in old.tasks.iter().zip(&new.tasks) {
        let same = o.name == n.name
            && o.kind == n.kind
            && o.mask == n.mask
            && o.weight.len() == n.weight.len()
            && o.kp.len() == n.kp.len()
            && o.kd.len() == n.kd.len()
            && o.reference.len() == n.reference.len()
            && o.integral.is_some() == n.integral.is_some()
            && o.disturbance.is_some() == n.disturbance.is_some();
        if !same {
            return refuse(format!(
                "task `{}`: its kind, frames, mask, reference or integral/disturbance terms changed",
                o.name
            ));
        }
    }
    let levels = old.levels.len() == new.levels.len()
        && old.levels.iter().zip(&new.levels).all(|(o, n)| {
            o.tasks.len() == n.tasks.len() && o.tasks.iter().zip(&n.tasks).all(|(a, b)| a.0 == b.0)
        });
    if !levels {
        return refuse("the stack's levels or their tasks changed");
    }
    let (o, n) = (&old.limits, &new.limits);
    let zero = |x: f64| x == 0.0;
    let same_limits = o.position == n.position
        && o.velocity == n.velocity
        && o.torque_lower.len() == n.torque_lower.len()
        && o.torque_upper.len() == n.torque_upper.len()
        && o.q_lower.len() == n.q_lower.len()
        && o.q_upper.len() == n.q_upper.len()
        && o.v_max.len() == n.v_max.len()
        // A regularisation switched on or off adds or removes Hessian terms.
        && zero(o.reg_acceleration) == zero(n.reg_acceleration)
        && zero(o.reg_torque) == zero(n.reg_torque)
        && zero(o.reg_wrench) == zero(n.reg_wrench);
    if !same_limits {
        return refuse("the limits switched on, or a regularisation switched on or off, changed");
    }
    if new.thermal != old.thermal {
        return refuse("the [thermal] section differs");
    }
    if new.walking != old.walking {
        return refuse("the [walking] section differs");
    }
    let comp = match (&old.compensation, &new.compensation) {
        (None, None) => true,
        (Some(o), Some(n)) => same_lengths(o, n),
        _ => false,
    };
    if !comp {
        return refuse("the [compensation] section was added, removed or resized");
    }
    Ok(())
}

fn same_lengths(o: &CompensationProgram, n: &CompensationProgram) -> bool {
    o.damping.len() == n.damping.len()
        && o.coulomb.len() == n.coulomb.len()
        && o.viscous.len() == n.viscous.len()
        && o.smoothing.len() == n.smoothing.len()
}

/// The swapped values are in range (a hand-edited `program.json` may hold anything).
fn valid_values(p: &Program) -> Result<(), SwapError> {
    for t in &p.tasks {
        if !nonnegative(&t.weight) || !nonnegative(&t.kp) || !nonnegative(&t.kd) {
            return refuse(format!(
                "task `{}`: a weight or gain is negative or not finite",
                t.name
            ));
        }
        if !t.reference.iter().all(|x| x.is_finite()) {
            return refuse(format!("task `{}`: a reference is not finite", t.name));
        }
    }
    let mut multipliers = p.levels.iter().flat_map(|l| &l.tasks).map(|&(_, m)| m);
    if !multipliers.all(|m| m.is_finite() && m >= 0.0) {
        return refuse("a level multiplier of the stack is negative or not finite");
    }
    for c in &p.contacts {
        if !(c.mu.is_finite() && c.mu > 0.0 && c.fmin.is_finite() && c.fmin >= 0.0)
            || c.fmax.is_nan()
            || c.fmax < c.fmin
        {
            return refuse(format!(
                "contact `{}`: μ ≤ 0 or force bounds out of order",
                c.name
            ));
        }
    }
    let l = &p.limits;
    let ordered = |lo: &[f64], hi: &[f64]| {
        lo.iter()
            .zip(hi)
            .all(|(a, b)| !a.is_nan() && !b.is_nan() && a <= b)
    };
    if !ordered(&l.torque_lower, &l.torque_upper)
        || !ordered(&l.q_lower, &l.q_upper)
        || l.v_max.iter().any(|v| v.is_nan() || *v <= 0.0)
        || ((l.position || l.velocity) && !(l.horizon.is_finite() && l.horizon > 0.0))
        || !nonnegative(&[l.reg_acceleration, l.reg_torque, l.reg_wrench])
    {
        return refuse("a limit is out of order or a regularisation is negative");
    }
    if let Some(c) = &p.compensation {
        if let Err(e) = super::compensation::validate(c, p.model.nj()) {
            return refuse(e);
        }
    }
    Ok(())
}
