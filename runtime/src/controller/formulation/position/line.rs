//! Line contacts, docs/method.md §6.5 (eq. 18, the fourth term of eq. 2).
//!
//! A sole whose measured centre of pressure passes `threshold · d` along one of its axes is
//! treated as touching along the edge on that side. About the other axis its moment is then no
//! longer a damping-controlled quantity: the row of eq. 3 for that moment is replaced by the
//! statics of a line contact on the edge,
//!
//! ```text
//! CoP along x on the line x = s_x θ d_x (about y):   n_y + s_x θ d_x f_z = 0
//! CoP along y on the line y = s_y θ d_y (about x):   n_x − s_y θ d_y f_z = 0
//! ```
//!
//! (by eq. (4.2), `x_cop = −n_y/f_z`, `y_cop = n_x/f_z`; `θ` the threshold), which puts the
//! commanded CoP where the measured one was found to be at least, inside the sole: on its edge
//! (`θ = 1`) the yaw rows of (5) leave the yaw moment no room and the first ticks on an edge
//! were infeasible (scenarios/position/talos_wedge.toml, 2026-12-25). The target
//! rotates the sole back toward a plane contact at the angular velocity `v_r`, in the direction
//! of the measured moment (eq. 18): `ω_y = −s_x v_r`, `ω_x = +s_y v_r`. The contact is a plane
//! contact again once the CoP is back within `release · d`.

use crate::program::LineContact;
use crate::qp::{col_slice_mut, QpProblem};

/// The line state of one sole: per axis of the CoP (`[x, y]`), 0 while flat, else the side
/// `±1` of the edge it touches.
pub(crate) type LineState = [i8; 2];

/// Updates `s` from the measured wrench `w` (contact frame) with hysteresis: a line contact is
/// entered beyond `threshold · d`, left below `release · d`. Below `min_force` the CoP is not
/// read and the sole is flat.
pub(crate) fn update(s: &mut LineState, l: &LineContact, half: [f64; 2], w: &[f64; 6]) {
    let fz = w[2];
    if fz < l.min_force {
        *s = [0, 0];
        return;
    }
    let cop = [-w[4] / fz, w[3] / fz];
    let r = [cop[0] / half[0], cop[1] / half[1]];
    for a in 0..2 {
        let r = r[a];
        if r.abs() > l.threshold {
            s[a] = if r > 0.0 { 1 } else { -1 };
        } else if r.abs() < l.release || r * f64::from(s[a]) < 0.0 {
            // Within the release band, or on the other side of the sole: not on that edge.
            s[a] = 0;
        }
    }
    // On a corner (a line state on both axes) the sole is held by a point, not a line: the
    // line is the one along the axis the CoP is further out on. Both statics rows at once pin
    // the commanded CoP on the corner, where the yaw rows of (5) leave no room (infeasible
    // ticks while the soles settle at start, measured).
    if s[0] != 0 && s[1] != 0 {
        let drop = usize::from(r[0].abs() >= r[1].abs());
        s[drop] = 0;
    }
}

/// The moment row of eq. 3 a line state drops: the moment about y (row 4) for a CoP along x,
/// about x (row 3) for a CoP along y.
pub(crate) fn keep(s: &LineState) -> [bool; 6] {
    let mut k = [true; 6];
    if s[0] != 0 {
        k[4] = false;
    }
    if s[1] != 0 {
        k[3] = false;
    }
    k
}

/// Writes the line statics rows in place of the dropped moment rows of contact block `r0`
/// (force variables at `offset..offset + d`, wrench map `g(f)`), the line at `edge` (`θ d`)
/// from the sole centre: every `Δq` column zero.
pub(crate) fn fill_statics(
    s: &LineState,
    edge: [f64; 2],
    d: usize,
    offset: usize,
    g: impl Fn(usize) -> [f64; 6],
    r0: usize,
    qp: &mut QpProblem,
) {
    for (a, &side) in s.iter().enumerate() {
        if side == 0 {
            continue;
        }
        let (row, sign) = if a == 0 { (4, 1.0) } else { (3, -1.0) };
        let arm = sign * f64::from(side) * edge[a];
        let mut am = qp.a_mut();
        for col in 0..am.ncols() {
            let v = if (offset..offset + d).contains(&col) {
                let gf = g(col - offset);
                gf[row] + arm * gf[2]
            } else {
                0.0
            };
            col_slice_mut(am.as_mut(), col)[r0 + row] = v;
        }
        qp.b_mut()[r0 + row] = 0.0;
    }
}

/// The recovery target of the rotation rate about local x (`axis = 0`) or y (`axis = 1`):
/// `±v_r` (rad/s), or `None` while flat in that direction.
pub(crate) fn recovery(s: &LineState, l: &LineContact, axis: usize) -> Option<f64> {
    match axis {
        // Rotation about x restores a CoP along y: ω_x = +s_y v_r.
        0 => (s[1] != 0).then(|| f64::from(s[1]) * l.rate),
        // Rotation about y restores a CoP along x: ω_y = −s_x v_r.
        _ => (s[0] != 0).then(|| -f64::from(s[0]) * l.rate),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> LineContact {
        LineContact {
            threshold: 0.9,
            release: 0.5,
            rate: 0.2,
            weight: 10.0,
            min_force: 20.0,
        }
    }

    /// The switch and its recovery: the CoP moving to the toe enters a line contact about y,
    /// with the target rotating the sole heel-down (ω_y < 0); it stays one between `release`
    /// and `threshold` and is flat again below `release`.
    #[test]
    fn switch_hysteresis_and_recovery_direction() {
        let (l, half) = (line(), [0.1, 0.05]);
        let mut s = [0, 0];
        let fz = 400.0;
        let at = |x: f64, y: f64| [0.0, 0.0, fz, fz * y, -fz * x, 0.0];
        update(&mut s, &l, half, &at(0.08, 0.0));
        assert_eq!(s, [0, 0]);
        update(&mut s, &l, half, &at(0.095, 0.0));
        assert_eq!(s, [1, 0]);
        assert_eq!(keep(&s), [true, true, true, true, false, true]);
        assert!(recovery(&s, &l, 1).unwrap() < 0.0);
        assert_eq!(recovery(&s, &l, 0), None);
        update(&mut s, &l, half, &at(0.06, 0.0));
        assert_eq!(s, [1, 0], "hysteresis keeps the line contact above release");
        update(&mut s, &l, half, &at(0.04, 0.0));
        assert_eq!(s, [0, 0]);
        // A CoP that jumps to the other side of the sole leaves the edge it was on, even while
        // beyond the release level there.
        update(&mut s, &l, half, &at(-0.095, 0.0));
        assert_eq!(s, [-1, 0]);
        update(&mut s, &l, half, &at(0.07, 0.0));
        assert_eq!(
            s,
            [0, 0],
            "the heel's line state does not survive a CoP at the toe"
        );
        // The outer edge in y: a line about x, rotated back with ω_x < 0 for the −y edge.
        update(&mut s, &l, half, &at(0.0, -0.048));
        assert_eq!(s, [0, -1]);
        assert!(recovery(&s, &l, 0).unwrap() < 0.0);
        // On a corner the line is along the axis the CoP is further out on (here y: 0.98 of
        // the half-width against 0.95 of the half-length).
        update(&mut s, &l, half, &at(0.095, 0.049));
        assert_eq!(s, [0, 1]);
        update(&mut s, &l, half, &at(0.099, 0.046));
        assert_eq!(s, [1, 0]);
        // Unloaded: no CoP, flat.
        update(&mut s, &l, half, &[0.0, 0.0, 5.0, 0.0, 1.0, 0.0]);
        assert_eq!(s, [0, 0]);
    }
}
