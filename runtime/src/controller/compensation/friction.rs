//! Compensation of known joint friction (docs/method.md eq. (7.3)): the friction the joint
//! will oppose to its motion, added to the command so the QP's torque reaches the link.

/// `f_c tanh(q̇/ε) + f_v q̇`: the friction torque of Coulomb level `fc` (N m), viscous
/// coefficient `fv` (N m s/rad) and smoothing velocity `eps > 0` (rad/s) at joint rate `qd`.
/// `tanh` replaces `sign(q̇)`, whose jump at rest would make the command chatter.
#[inline]
pub(super) fn torque(fc: f64, fv: f64, eps: f64, qd: f64) -> f64 {
    let coulomb = if fc == 0.0 {
        0.0
    } else {
        fc * (qd / eps).tanh()
    };
    coulomb + fv * qd
}

#[cfg(test)]
mod tests {
    use super::torque;

    #[test]
    fn coulomb_saturates_and_viscous_grows() {
        assert_eq!(torque(1.5, 0.0, 0.01, 0.0), 0.0);
        assert!((torque(1.5, 0.0, 0.01, 1.0) - 1.5).abs() < 1e-12);
        assert!((torque(1.5, 0.0, 0.01, -1.0) + 1.5).abs() < 1e-12);
        assert!((torque(0.0, 0.2, 0.01, 2.0) - 0.4).abs() < 1e-15);
        // Smooth through zero: half the Coulomb level at q̇ = ε atanh(1/2).
        let e = 0.02;
        assert!((torque(2.0, 0.0, e, e * 0.5f64.atanh()) - 1.0).abs() < 1e-12);
    }
}
