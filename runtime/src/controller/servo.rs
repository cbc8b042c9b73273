//! Position-servo targets from a tick's solution, for robots whose low-level interface is a joint
//! PD servo `τ = kp (q_d − q) + kd (q̇_d − q̇) + τ_ff` rather than a torque command.
//!
//! The solution's joint accelerations `v̇` are integrated over one controller period `dt` from
//! the measured state, as the plant would if it realised `v̇` exactly:
//!
//! ```text
//! q̇_d = q̇ + v̇ dt,     q_d = q + q̇ dt + ½ v̇ dt²
//! ```
//!
//! that is, the state the solution reaches at the next tick under constant acceleration
//! (docs/method.md §5, "servo targets"). Sent with `τ_ff = τ` (the tick's torques), the PD terms
//! are then zero when the robot follows the solution and only act on the deviation from it.
//! Joint velocities are the joint coordinates of `v` (a revolute or prismatic joint has
//! `q̇ = v`), so the integration is per joint and needs no configuration-space exponential.
//!
//! Tasks with servo feedback (`[task.servo]`, eq. (7.5)) add [`Command::servo_offset`] to `q_d`
//! and [`Command::servo_velocity`] to `q̇_d`: there the servo's stiffness and damping act on the
//! task error itself.

use super::{Command, Controller, SetError};

impl Controller {
    /// Writes the servo targets of `cmd` at the measured state `(q, v)`: per joint (the `q`/`v`
    /// joint order, `nj` entries each) `v_d = v + v̇ dt` and `q_d = q + v dt + ½ v̇ dt²`, `dt`
    /// the program's period, plus [`Command::servo_offset`] and [`Command::servo_velocity`]. On a
    /// safe command (a failed tick, [`Command::is_safe`]) the targets hold the robot where it
    /// is: `q_d = q`, `v_d = 0`, so that a servo adds only damping to the safe torques.
    ///
    /// Under `formulation = "position"` the targets are the command itself: `q_d = q^c`
    /// ([`Command::q`]), `v_d = q̇^c`, and on a safe command `q_d` holds the last `q^c`,
    /// `v_d = 0`.
    ///
    /// Allocates nothing. Errors, with the buffers left untouched: a command of another
    /// controller ([`SetError::ForeignHandle`]), a state, `q_d` or `v_d` of the wrong length
    /// ([`SetError::Length`], the first wrong one), a non-finite state ([`SetError::NonFinite`]).
    pub fn servo_targets(
        &self,
        q: &[f64],
        v: &[f64],
        cmd: &Command,
        q_d: &mut [f64],
        v_d: &mut [f64],
    ) -> Result<(), SetError> {
        if cmd.owner != self.id {
            return Err(SetError::ForeignHandle);
        }
        let model = &self.program.model;
        let nj = model.nj();
        for (expected, got) in [
            (model.nq(), q.len()),
            (model.nv(), v.len()),
            (nj, q_d.len()),
            (nj, v_d.len()),
        ] {
            if expected != got {
                return Err(SetError::Length { expected, got });
            }
        }
        if !q.iter().chain(v).all(|x| x.is_finite()) {
            return Err(SetError::NonFinite);
        }
        let dt = self.program.dt;
        if self.program.formulation == crate::program::Formulation::Position {
            // The position formulation commands the angles themselves (docs/method.md §6.8):
            // q_d = q^c, q̇_d = q̇^c; a safe command holds the last q^c.
            for k in 0..nj {
                q_d[k] = cmd.q[k];
                v_d[k] = if cmd.safe {
                    0.0
                } else {
                    cmd.vdot[model.joint_v_index(k)]
                };
            }
            return Ok(());
        }
        for k in 0..nj {
            let (iq, iv) = (model.joint_q_index(k), model.joint_v_index(k));
            if cmd.safe {
                q_d[k] = q[iq];
                v_d[k] = 0.0;
            } else {
                let a = cmd.vdot[iv];
                // Plus the servo feedback of eq. (7.5) (zero without `[task.servo]`).
                v_d[k] = v[iv] + a * dt + cmd.servo_velocity[k];
                q_d[k] = q[iq] + v[iv] * dt + 0.5 * a * dt * dt + cmd.servo_offset[k];
            }
        }
        Ok(())
    }
}
