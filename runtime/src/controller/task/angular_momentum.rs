//! Centroidal angular momentum task (docs/method.md §2, "In wbc"): 3 rows, the angular part of the
//! centroidal momentum matrix over every `v̇` column. It acts on `k` itself, first order:
//! `A_k v̇ = k̇_ref + kp (k_ref − k) − Ȧ_k v` (no `kd`).

use super::{Rows, TaskInput, TaskKindRows};
use crate::dynamics::Data;
use crate::model::Model;

pub(super) struct AngularMomentum;

impl TaskKindRows for AngularMomentum {
    fn support(&self, model: &Model) -> Vec<usize> {
        (0..model.nv()).collect()
    }

    fn capture(&self, _: &Model, _: &Data, _: &[f64], pos: &mut [f64]) {
        pos.fill(0.0);
    }

    fn update(&self, input: &TaskInput<'_>, rows: &mut Rows) {
        let (data, dim) = (input.data, rows.dim);
        for &c in &rows.support {
            for k in 0..3 {
                rows.jac[c * dim + k] = data.centroidal_matrix[6 * c + 3 + k];
            }
        }
        let k = data.centroidal_momentum.ang;
        let (t, re) = (input.task, input.reference);
        for i in 0..3 {
            rows.error[i] = re.pos[i] - k[i];
            rows.rhs[i] = re.acc[i] + t.kp[i] * rows.error[i] - data.centroidal_drift.ang[i];
        }
    }
}
