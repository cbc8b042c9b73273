//! Posture task (docs/method.md §2): one row per listed joint, touching that joint's `v̇` column
//! only, `v̇_j = a_ref + kp (q_ref − q_j) + kd (v_ref − v_j)`.

use super::{Rows, TaskInput, TaskKindRows};
use crate::dynamics::Data;
use crate::model::Model;

pub(super) struct Posture(pub Vec<usize>);

impl TaskKindRows for Posture {
    fn support(&self, model: &Model) -> Vec<usize> {
        self.0.iter().map(|&j| model.joint_v_index(j)).collect()
    }

    fn one_per_row(&self) -> bool {
        true
    }

    fn capture(&self, model: &Model, _: &Data, q: &[f64], pos: &mut [f64]) {
        for (p, &j) in pos.iter_mut().zip(&self.0) {
            *p = q[model.joint_q_index(j)];
        }
    }

    fn update(&self, input: &TaskInput<'_>, rows: &mut Rows) {
        let (model, dim) = (input.model, rows.dim);
        let (t, re) = (input.task, input.reference);
        for (i, &j) in self.0.iter().enumerate() {
            let c = model.joint_v_index(j);
            rows.jac[c * dim + i] = 1.0;
            let e = re.pos[i] - input.q[model.joint_q_index(j)];
            rows.error[i] = e;
            rows.rhs[i] = re.acc[i] + t.kp[i] * e + t.kd[i] * (re.vel[i] - input.v[c]);
        }
    }
}
