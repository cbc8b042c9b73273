//! Centre-of-mass task (docs/method.md §2 eq. (2.1)): 3 rows in world axes,
//! `J_com v̇ = a_ref + kp (c_ref − c) + kd (v_ref − ċ) − J̇_com v`, over every `v̇` column.

use super::{Rows, TaskInput, TaskKindRows};
use crate::dynamics::Data;
use crate::model::Model;
use crate::spatial::V3;

pub(super) struct Com;

impl TaskKindRows for Com {
    fn support(&self, model: &Model) -> Vec<usize> {
        (0..model.nv()).collect()
    }

    fn capture(&self, _: &Model, data: &Data, _: &[f64], pos: &mut [f64]) {
        pos.copy_from_slice(data.com.as_slice());
    }

    fn update(&self, input: &TaskInput<'_>, rows: &mut Rows) {
        let (data, dim) = (input.data, rows.dim);
        for &c in &rows.support {
            for k in 0..3 {
                rows.jac[c * dim + k] = data.com_jacobian[3 * c + k];
            }
        }
        let p = &input.reference.pos;
        let p = V3::new(p[0], p[1], p[2]);
        rows.pd(input, 0, p - data.com, data.com_velocity, data.com_drift);
    }
}
