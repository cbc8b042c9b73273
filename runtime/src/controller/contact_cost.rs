//! The per-contact regularisation of the resultant wrench (docs/method.md eq. (5.2)):
//! `Σ_i ‖S_i w_i‖²` with `S_i = W_i^½ Rᵀ G_i`, where `G_i` maps contact `i`'s force variables to
//! its wrench at the frame origin in the contact frame, `R` turns the contact frame into the
//! normal frame and `W_i = diag(t, t, 0, m, m, y)`. The wrench is linear in the variables for
//! every contact model (a wrench, corner forces summed through (4.5), a point force), so one
//! constant `S_i` per contact, built once, serves every formulation. Each tick the rows are
//! scaled by `s_i = m g / max(f̂_n,i, m g / 100)`, `f̂_n,i` the contact's normal force in the
//! last solution: the cost is then that of the ratios `f_t/f_n`, `n/f_n` (friction use, centre
//! of pressure) linearised at the last tick, so a lightly loaded foot keeps its centre of
//! pressure central too (a constant weight would share a moment equally between a loaded and
//! an unloaded foot):
//!
//! The cost enters the lowest priority level only: there the rows of every higher level are
//! held at their optimum, so it chooses among the solutions they leave (the internal wrench:
//! how the load is shared between the contacts) and never trades a task of a higher level
//! against a centred centre of pressure (a push recovery needs the CoP at the edge).
//!
//! - full QP: `H_ww,i += s_i² S_iᵀ S_i`;
//! - condensed QP over `x = x_p + Z z`: `H += s_i² (S_i Z_i)ᵀ (S_i Z_i)`,
//!   `g += s_i² (S_i Z_i)ᵀ S_i x_p,i`, `Z_i` the rows of `Z` of the contact's variables.

use crate::program::ContactRegularization;
use crate::spatial::M3;

/// The cost rows of one contact: `S` without its zero-weight rows.
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactCost {
    /// Rows of `S` (row-major, `rows × d`).
    pub s: Vec<f64>,
    /// Number of rows (0 when off).
    pub rows: usize,
}

impl ContactCost {
    /// `S = W^½ blockdiag(rnᵀ, rnᵀ) G` for the contact's `G` (6 × d, column-major) and normal
    /// rotation `rn` (normal frame in contact frame); no rows when `reg` is `None`.
    pub fn new(reg: Option<&ContactRegularization>, rn: &M3, g: &[f64], d: usize) -> ContactCost {
        let Some(reg) = reg else {
            return ContactCost::default();
        };
        let w = [
            reg.tangential,
            reg.tangential,
            0.0,
            reg.moment,
            reg.moment,
            reg.yaw,
        ];
        let mut s = Vec::new();
        let mut rows = 0;
        for (r, &wr) in w.iter().enumerate() {
            if wr <= 0.0 || !wr.is_finite() {
                continue;
            }
            // Component r of the wrench in the normal frame: (rnᵀ)_(r%3, ·) of the force or
            // moment part of G's column.
            let (part, axis) = (3 * (r / 3), r % 3);
            let row: Vec<f64> = (0..d)
                .map(|col| {
                    let gc = &g[6 * col + part..6 * col + part + 3];
                    wr.sqrt() * (0..3).map(|i| rn[(i, axis)] * gc[i]).sum::<f64>()
                })
                .collect();
            if row.iter().any(|&x| x != 0.0) {
                s.extend(row);
                rows += 1;
            }
        }
        ContactCost { s, rows }
    }

    /// Row `k` of `S` (length `d`).
    #[inline]
    pub fn row(&self, k: usize) -> &[f64] {
        let d = self.s.len() / self.rows.max(1);
        &self.s[k * d..(k + 1) * d]
    }

    /// `S x_c` row `k` for the contact's variables `x_c`.
    #[inline]
    pub fn apply(&self, k: usize, xc: &[f64]) -> f64 {
        self.row(k).iter().zip(xc).map(|(a, b)| a * b).sum()
    }

    /// Adds `s² Sᵀ S` to the `d × d` block of `h` (column-major `n × n`) at `offset` (both
    /// triangles), `s` this tick's scale.
    pub fn add_gram(&self, h: &mut faer::MatMut<'_, f64>, offset: usize, s: f64) {
        for k in 0..self.rows {
            let r = self.row(k);
            for (i, &ri) in r.iter().enumerate() {
                if ri == 0.0 {
                    continue;
                }
                for (j, &rj) in r.iter().enumerate() {
                    h[(offset + i, offset + j)] += s * s * ri * rj;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_weigh_the_resultant_of_four_corner_forces() {
        // Two corners at x = ±0.1 m pushing 30 N and 10 N: p × f with f = (0, 0, f_z) gives
        // n_y = −x f_z, so the resultant's n_y = −(0.1·30 − 0.1·10) N m.
        let corners = [[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0]];
        let d = 6;
        let mut g = vec![0.0; 6 * d];
        for (k, p) in corners.iter().enumerate() {
            for i in 0..3 {
                g[6 * (3 * k + i) + i] = 1.0;
            }
            // p × e_z = (p_y, −p_x, 0).
            g[6 * (3 * k + 2) + 3] = p[1];
            g[6 * (3 * k + 2) + 4] = -p[0];
        }
        let reg = ContactRegularization {
            tangential: 0.0,
            moment: 4.0,
            yaw: 0.0,
        };
        let c = ContactCost::new(Some(&reg), &M3::identity(), &g, d);
        assert_eq!(c.rows, 1); // only the n_y row has non-zeros in this G
        let x = [0.0, 0.0, 30.0, 0.0, 0.0, 10.0];
        let ny = -(0.1 * 30.0 - 0.1 * 10.0);
        assert!((c.apply(0, &x) - 2.0 * ny).abs() < 1e-12);
    }
}
