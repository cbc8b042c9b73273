//! What the QP formulations share: per strict priority level a QP, its backend, its solution and
//! the rows it inherits from the levels above (docs/method.md §5, strict levels).

use super::super::load::{level_rows, Loads, RowSrc};
use super::super::{Plan, StepError};
use crate::program::{Backend, Program};
use crate::qp::{
    ClarabelBackend, ClarabelOptions, ConstraintRef, DenseBackend, DenseOptions, Numerical,
    QpBackend, QpError, QpProblem, SolveInfo,
};

/// One priority level.
pub(crate) struct Level {
    /// The level's QP: over `x` (full), or over `z` with `x = x_p + Z z` (condensed).
    pub qp: QpProblem,
    backend: Box<dyn QpBackend + Send>,
    /// The level's solution `x*_k` (full variables).
    pub x: Vec<f64>,
    /// The condensed solution `z*_k` (empty on the full path).
    pub z: Vec<f64>,
    /// Equality rows inherited from higher levels.
    pub inherited: Vec<RowSrc>,
}

/// The levels of `program`, each QP built by `qp(inherited rows)`; `nz` is the size of the
/// condensed variables (0 on the full path).
pub(crate) fn build(
    program: &Program,
    plan: &Plan,
    loads: &Loads,
    nz: usize,
    qp: impl Fn(usize) -> QpProblem,
) -> Vec<Level> {
    let mut levels = Vec::new();
    let mut inherited: Vec<RowSrc> = Vec::new();
    for k in 0..program.levels.len() {
        let qp = qp(inherited.len());
        let backend: Box<dyn QpBackend + Send> = match program.solver.backend {
            Backend::Dense => Box::new(DenseBackend::for_problem(
                &qp,
                DenseOptions {
                    max_iter: program.solver.max_iterations as usize,
                    ..DenseOptions::default()
                },
            )),
            Backend::Clarabel => Box::new(ClarabelBackend::new(
                &qp,
                ClarabelOptions {
                    max_iter: program.solver.max_iterations,
                    tol_gap_abs: program.solver.tolerance,
                    tol_gap_rel: program.solver.tolerance,
                    tol_feas: program.solver.tolerance,
                    ..ClarabelOptions::default()
                },
            )),
        };
        levels.push(Level {
            qp,
            backend,
            x: vec![0.0; plan.n],
            z: vec![0.0; nz],
            inherited: inherited.clone(),
        });
        inherited.extend(level_rows(program, loads, k).map(|(src, _)| src));
    }
    levels
}

impl Level {
    /// The inequality multipliers of the last successful solve.
    pub fn y_in(&self) -> &[f64] {
        &self.backend.duals().y_in
    }

    /// Solves the level's QP into `x` (full) or `z` (condensed, `eq_offset` = the hard
    /// equalities eliminated before, for naming a culprit).
    pub fn solve(
        &mut self,
        k: usize,
        condensed: bool,
        plan: &Plan,
    ) -> Result<SolveInfo, StepError> {
        let out = if condensed { &mut self.z } else { &mut self.x };
        self.backend.solve(&self.qp, out).map_err(|error| {
            let culprit = self.backend.conflicts().first().copied().or(match error {
                QpError::Infeasible { constraint } => constraint,
                QpError::Numerical(Numerical::ResidualTooLarge { worst, .. }) => Some(worst),
                _ => None,
            });
            // Condensed levels number only their inherited equalities; their inequality rows
            // after the linear ones are the exact cones' cuts, four per cone.
            let culprit = match culprit {
                Some(ConstraintRef::Eq(i)) if condensed => {
                    Some(ConstraintRef::Eq(plan.rows.eq + i))
                }
                Some(ConstraintRef::Lower(i) | ConstraintRef::Upper(i))
                    if condensed && i >= plan.rows.ineq =>
                {
                    Some(ConstraintRef::Cone(
                        (i - plan.rows.ineq) / super::cones::ROWS,
                    ))
                }
                c => c,
            };
            StepError::Solver {
                level: k,
                error,
                culprit: culprit.map(|c| plan.rows.locate(c, &self.inherited)),
            }
        })
    }
}
