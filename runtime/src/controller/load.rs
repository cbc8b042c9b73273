//! Joint-load terms (docs/method.md §6, eqs. 2 and 17) and the objective rows a level is made of.
//!
//! A level's objective is a weighted sum of squared rows `a x − b`. Besides the task rows there
//! are two kinds of joint-load rows, both functions of the torques `τ_j = T_j x + n_a,j`:
//!
//! * minimax (eq. 2, first term): an epigraph variable `t` after the contact forces, the hard
//!   inequality rows `±τ_j/τmct,j − t ≤ 0` for every load joint (enforced from the term's level
//!   on; relaxed above it), and the objective row `t` with weight `W_l`. At a level's optimum
//!   `t = max_j |τ_j|/τmct,j` (a larger `t` costs more and satisfies every row);
//! * weighted (eq. 17): one objective row `τ_j` per load joint with weight
//!   `W_τ,j = base / τmct,j²`.
//!
//! Both weights grow as a motor's temperature margin shrinks ([`crate::program::MarginProgram`]);
//! the margins come from the controller's own [`ThermalModel`] (in its settable state), stepped
//! with every command it sends (the caller may overwrite it with measured temperatures).

use super::task::TaskRows;
use crate::program::{LoadKind, Program};
use crate::thermal::ThermalModel;

/// Where an objective row comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RowSrc {
    /// Row `row` of task `task`.
    Task {
        /// Task index.
        task: usize,
        /// Row inside the task (full dimension, before the mask).
        row: usize,
    },
    /// The torque of joint `joint` (weighted load term).
    Torque(usize),
    /// The epigraph variable `t` (minimax load term).
    Epigraph,
    /// Row `i` of the position formulation's contact rows ([`ContactObjective`]: line-contact
    /// recovery, approach), level 0.
    Contact(usize),
}

/// One objective row of the position formulation over `Δq` about a contact frame
/// (docs/method.md §6.8): the line-contact recovery (eq. 18, fourth term of eq. 2) or the
/// approach rule (eq. 23, sixth term). Sized once; zero while the contact is flat or in touch.
pub(crate) struct ContactObjective {
    /// The contact (program order).
    pub contact: usize,
    /// Row of the contact's local Jacobian (0–2 linear, 3–5 angular).
    pub jac_row: usize,
    /// Columns the row may touch (the contact frame's ancestors).
    pub support: Vec<usize>,
    /// Coefficients over `Δq` (`nv`; zero off the support).
    pub coef: Vec<f64>,
    /// Target increment.
    pub b: f64,
    /// Weight in level 0.
    pub weight: f64,
}

/// The position formulation's contact objective rows of `program` (none for the others): two
/// per contact with `[contact.line]` (about x and y), three per contact with
/// `[contact.approach]`.
pub(crate) fn contact_objectives(program: &Program) -> Vec<ContactObjective> {
    if program.formulation != crate::program::Formulation::Position {
        return Vec::new();
    }
    let model = &program.model;
    let mut out = Vec::new();
    for (ci, c) in program.contacts.iter().enumerate() {
        let support = super::task::frame_support(model, c.frame);
        let mut add = |jac_row: usize, weight: f64| {
            out.push(ContactObjective {
                contact: ci,
                jac_row,
                support: support.clone(),
                coef: vec![0.0; model.nv()],
                b: 0.0,
                weight,
            })
        };
        if let Some(l) = &c.position.line {
            add(3, l.weight);
            add(4, l.weight);
        }
        if let Some(a) = &c.position.approach {
            for r in 0..3 {
                add(r, a.weight);
            }
        }
    }
    out
}

/// The joint-load state of a controller: the epigraph's place, the load joints and the weights
/// of the tick (all sized once).
pub(crate) struct Loads {
    /// Column of `t` in `x`, when the minimax term is enabled.
    pub t_col: Option<usize>,
    /// Level from which the epigraph rows are enforced.
    pub minimax_level: usize,
    /// Controlled joints with motor data, and `1/τmct` of each.
    pub joints: Vec<usize>,
    pub inv_mct: Vec<f64>,
    /// `W_l` of the tick.
    pub w_minimax: f64,
    /// `W_τ,j` of the tick, per joint (0 without motor data).
    pub w_weighted: Vec<f64>,
    /// `0..n`: the support of a torque row.
    pub all_cols: Vec<usize>,
    /// `[t_col]`: the support of the epigraph row.
    pub t_cols: [usize; 1],
    /// The position formulation's contact objective rows (level 0).
    pub contact_rows: Vec<ContactObjective>,
}

impl Loads {
    /// The load terms of `program` over `n` variables (`t` last when the minimax term is on).
    pub fn new(program: &Program, n: usize) -> Loads {
        let nj = program.model.nj();
        let th = program.thermal.as_ref();
        let minimax = th.and_then(|t| t.minimax);
        let t_col = minimax.map(|_| n - 1);
        let joints = th.map_or(Vec::new(), |t| t.load_joints.clone());
        let inv_mct = joints
            .iter()
            .map(|&j| 1.0 / th.and_then(|t| t.tau_mct(j)).unwrap_or(f64::INFINITY))
            .collect();
        Loads {
            t_col,
            minimax_level: minimax.map_or(usize::MAX, |m| m.level),
            joints,
            inv_mct,
            w_minimax: 0.0,
            w_weighted: vec![0.0; nj],
            all_cols: (0..n).collect(),
            t_cols: [t_col.unwrap_or(0)],
            contact_rows: contact_objectives(program),
        }
    }

    /// Number of epigraph inequality rows (two per load joint with the minimax term on).
    pub fn epigraph_rows(&self) -> usize {
        if self.t_col.is_some() {
            2 * self.joints.len()
        } else {
            0
        }
    }

    /// `(i, joint, 1/τmct)` of every load joint (`i` its index among them).
    pub fn scaled(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.joints
            .iter()
            .zip(&self.inv_mct)
            .enumerate()
            .map(|(i, (&j, &inv))| (i, j, inv))
    }

    /// Whether level `k` enforces the epigraph rows.
    pub fn enforced(&self, k: usize) -> bool {
        k >= self.minimax_level
    }

    /// The weights of this tick from the temperature margins.
    pub fn update_weights(&mut self, program: &Program, thermal: Option<&ThermalModel>) {
        let Some(th) = program.thermal.as_ref() else {
            return;
        };
        let margins = thermal.map(|m| m.margins());
        let margin = |j: usize| margins.map_or(f64::INFINITY, |m| m[j]);
        let min_margin = self
            .joints
            .iter()
            .map(|&j| margin(j))
            .fold(f64::INFINITY, f64::min);
        self.w_minimax = th.minimax_weight(min_margin);
        for &j in &self.joints {
            self.w_weighted[j] = th.weighted_weight(j, margin(j));
        }
    }
}

/// The rows of priority level `k` with their weights: every masked-in task row (level
/// multiplier times the row's weight), then the level's load terms.
pub(crate) fn level_rows<'a>(
    program: &'a Program,
    loads: &'a Loads,
    k: usize,
) -> impl Iterator<Item = (RowSrc, f64)> + 'a {
    let tasks = program.levels[k].tasks.iter().flat_map(move |&(t, mult)| {
        let tp = &program.tasks[t];
        (0..tp.mask.len())
            .filter(move |&r| tp.mask[r])
            .map(move |r| (RowSrc::Task { task: t, row: r }, mult * tp.weight[r]))
    });
    let terms = program
        .thermal
        .iter()
        .flat_map(move |th| th.terms_in_level(k))
        .flat_map(move |(kind, _)| {
            let (epi, torques) = match kind {
                LoadKind::Minimax => (Some((RowSrc::Epigraph, loads.w_minimax)), &[][..]),
                LoadKind::Weighted => (None, &loads.joints[..]),
            };
            epi.into_iter().chain(
                torques
                    .iter()
                    .map(move |&j| (RowSrc::Torque(j), loads.w_weighted[j])),
            )
        });
    let contact = loads
        .contact_rows
        .iter()
        .enumerate()
        .filter(move |_| k == 0)
        .map(|(i, r)| (RowSrc::Contact(i), r.weight));
    tasks.chain(terms).chain(contact)
}

/// Number of rows of each level (tasks and load terms).
pub(crate) fn level_row_count(program: &Program, k: usize) -> usize {
    let tasks: usize = program.levels[k]
        .tasks
        .iter()
        .map(|&(t, _)| program.tasks[t].rows())
        .sum();
    let loads: usize = program.thermal.as_ref().map_or(0, |th| {
        th.terms_in_level(k)
            .map(|(kind, _)| match kind {
                LoadKind::Minimax => 1,
                LoadKind::Weighted => th.load_joints.len(),
            })
            .sum()
    });
    let contact = if k == 0 {
        program
            .contacts
            .iter()
            .filter(|_| program.formulation == crate::program::Formulation::Position)
            .map(|c| {
                2 * usize::from(c.position.line.is_some())
                    + 3 * usize::from(c.position.approach.is_some())
            })
            .sum()
    } else {
        0
    };
    tasks + loads + contact
}

/// One objective row `a x − b`, read in place: its structural support and coefficients.
pub(crate) struct RowView<'a> {
    /// Columns of `x` the row may touch.
    pub support: &'a [usize],
    kind: View<'a>,
}

enum View<'a> {
    Task(&'a TaskRows, usize),
    /// `T_j` of the column-major `nj × n` torque map, and `−n_a,j`.
    Torque {
        tmat: &'a [f64],
        nj: usize,
        j: usize,
        b: f64,
    },
    Unit,
    Contact(&'a ContactObjective),
}

impl<'a> RowView<'a> {
    /// The row of `src`; `tmat` is `T` (`nj × n`), `na` the actuated nonlinear terms.
    #[inline]
    pub fn new(
        src: RowSrc,
        tasks: &'a [TaskRows],
        loads: &'a Loads,
        tmat: &'a [f64],
        na: &'a [f64],
    ) -> RowView<'a> {
        match src {
            RowSrc::Task { task, row } => RowView {
                support: tasks[task].row_support(row),
                kind: View::Task(&tasks[task], row),
            },
            RowSrc::Torque(j) => RowView {
                support: &loads.all_cols,
                kind: View::Torque {
                    tmat,
                    nj: na.len(),
                    j,
                    b: -na[j],
                },
            },
            RowSrc::Epigraph => RowView {
                support: &loads.t_cols,
                kind: View::Unit,
            },
            RowSrc::Contact(i) => {
                let r = &loads.contact_rows[i];
                RowView {
                    support: &r.support,
                    kind: View::Contact(r),
                }
            }
        }
    }

    /// Coefficient of column `c` (in the support).
    #[inline]
    pub fn a(&self, c: usize) -> f64 {
        match self.kind {
            View::Task(t, r) => t.j(r, c),
            View::Torque { tmat, nj, j, .. } => tmat[c * nj + j],
            View::Unit => 1.0,
            View::Contact(r) => r.coef[c],
        }
    }

    /// Right-hand side `b`.
    pub fn b(&self) -> f64 {
        match self.kind {
            View::Task(t, r) => t.rhs(r),
            View::Torque { b, .. } => b,
            View::Unit => 0.0,
            View::Contact(r) => r.b,
        }
    }

    /// `a · x` over the support.
    pub fn dot(&self, x: &[f64]) -> f64 {
        self.support.iter().map(|&c| self.a(c) * x[c]).sum()
    }

    /// The joint of a torque row.
    pub fn torque_joint(&self) -> Option<usize> {
        match self.kind {
            View::Torque { j, .. } => Some(j),
            _ => None,
        }
    }
}
