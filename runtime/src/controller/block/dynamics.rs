//! The floating-base rows of the dynamics, docs/method.md §1 eq. (1.2):
//! `M_fb v̇ − Σ_c K_c,fbᵀ w_c = −n_fb` with `K_c = Gᵀ J_c` (rows `0..6`, a free-flyer root only).
//! They touch every `v̇` column and every force column; nothing else (not `t`).

use super::contact::ContactRows;
use crate::dynamics::Data;
use crate::qp::{col_slice_mut, QpProblem};

/// Writes the `fb` floating-base rows of the hard equalities over the full `x`; `kmat[c]` is
/// `K_c` (`d × nv`, column-major).
pub(crate) fn fill(
    fb: usize,
    data: &Data,
    contacts: &[ContactRows],
    kmat: &[Vec<f64>],
    qp: &mut QpProblem,
) {
    if fb == 0 {
        return;
    }
    let nv = data.nv();
    {
        let mut a = qp.a_mut();
        for col in 0..a.ncols() {
            let ac = &mut col_slice_mut(a.as_mut(), col)[..fb];
            if col < nv {
                ac.copy_from_slice(&data.mass_matrix[col * nv..col * nv + fb]);
                continue;
            }
            ac.fill(0.0);
            for (c, k) in contacts.iter().zip(kmat) {
                if (c.offset..c.offset + c.d).contains(&col) {
                    let f = col - c.offset;
                    for r in 0..fb {
                        ac[r] = -k[r * c.d + f];
                    }
                }
            }
        }
    }
    for r in 0..fb {
        qp.b_mut()[r] = -data.nonlinear[r];
    }
}
