//! The approach rule of eq. 23, docs/method.md §6.5 (sixth term of eq. 2).
//!
//! An end-effector that should be touching (its contact active) but measures a normal force
//! below `threshold` is not a contact yet: its force variables are held at zero, and its frame
//! is sent along its own `−z` at `speed` (no tangential motion) until it measures the force:
//!
//! ```text
//! J_int Δq^c / dt = (0, 0, −v_z)        (local axes of the contact frame)
//! ```
//!
//! With hysteresis: it starts approaching below `threshold / 2` once touching, and touches at
//! `threshold`.

use crate::program::Approach;

/// Whether the contact approaches this tick, from the measured normal force `fz` and whether it
/// approached the tick before.
pub(crate) fn approaching(a: &Approach, was: bool, fz: f64) -> bool {
    if was {
        fz < a.threshold
    } else {
        fz < 0.5 * a.threshold
    }
}

/// Target rate of local linear row `r` (0..3) while approaching (m/s).
pub(crate) fn target(a: &Approach, r: usize) -> f64 {
    if r == 2 {
        -a.speed
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule of eq. 23: a hand above the table (no force) approaches at `v_z` along its −z
    /// and stops once it measures the threshold; a light touch keeps it in contact.
    #[test]
    fn approaches_until_the_force_is_measured() {
        let a = Approach {
            threshold: 10.0,
            speed: 0.05,
            weight: 1.0,
        };
        assert!(approaching(&a, true, 0.0));
        assert_eq!(target(&a, 2), -0.05);
        assert_eq!(target(&a, 0), 0.0);
        assert!(!approaching(&a, true, 12.0));
        // In contact, a force between threshold/2 and threshold keeps it there.
        assert!(!approaching(&a, false, 7.0));
        assert!(approaching(&a, false, 4.0));
    }
}
