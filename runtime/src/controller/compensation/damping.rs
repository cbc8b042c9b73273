//! Joint damping the controller injects where the plant has none (docs/method.md eq. (7.2)).

/// `−d q̇`: the damping torque of gain `d` (N m s/rad) at joint rate `qd`.
#[inline]
pub(super) fn torque(d: f64, qd: f64) -> f64 {
    -d * qd
}

#[cfg(test)]
mod tests {
    #[test]
    fn opposes_the_motion() {
        assert_eq!(super::torque(2.0, 0.5), -1.0);
        assert_eq!(super::torque(0.0, 3.0), 0.0);
    }
}
