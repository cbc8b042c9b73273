//! The hard constraint blocks of the QP (docs/method.md §5 eq. 5), one file each: what rows it
//! has, which columns they touch and how they are filled.
//!
//! | file               | rows                                                     | kind        |
//! |--------------------|----------------------------------------------------------|-------------|
//! | `dynamics.rs`      | floating-base rows `M_b v̇ − K_bᵀ w = −n_b`               | equality    |
//! | `contact.rs`       | `J_c v̇ = −J̇_c v` (or `w = 0`), wrench cones, exact cones  | eq. / ineq. |
//! | `torque_limits.rs` | `τmin ≤ T x + n_a ≤ τmax`                                 | inequality  |
//! | `joint_limits.rs`  | acceleration bounds from position/velocity limits        | inequality  |
//! | `epigraph.rs`      | `±τ_j/τmct,j − t ≤ 0` of the minimax load term            | inequality  |
//!
//! The equality blocks are written over the full variables `x` only: the condensed formulation
//! eliminates them. Every inequality block is written **once**, through a parametrisation
//! `x = x₀ + M y` ([`Param`]): `C x ∈ [l, u]` becomes `(C M) y ∈ [l − C x₀, u − C x₀]`. With
//! `M = I`, `x₀ = 0` that is the full QP's row itself (what the conic backend solves); with
//! `M = Z`, `x₀ = x_p` (the null space of the hard equalities) it is the condensed row every
//! level of the dense formulation solves. The final hard-constraint check of the dense
//! formulation evaluates each block from its definition instead ([`inequality_violation`]).

pub(crate) mod contact;
pub(crate) mod dynamics;
pub(crate) mod epigraph;
pub(crate) mod joint_limits;
pub(crate) mod torque_limits;

use super::error::{Block, RowRef};
use super::formulation::condensed::NullSpace;
use super::load::{Loads, RowSrc};
use super::state::State;
use super::Plan;
use crate::model::{Model, Root};
use crate::program::Program;
use crate::qp::problem::Worst;
use crate::qp::ConstraintRef;
use contact::ContactRows;
use faer::{Mat, MatMut, MatRef};

/// Offsets of the hard constraint blocks in every level's QP.
#[derive(Clone, Debug, Default)]
pub(crate) struct RowMap {
    /// Floating-base dynamics equality rows (0 or 6).
    pub fb: usize,
    /// First equality row of each contact.
    pub contact_eq: Vec<usize>,
    /// Hard equality rows.
    pub eq: usize,
    /// First inequality row of each contact's cone.
    pub cone: Vec<usize>,
    /// First torque-limit row.
    pub torque: usize,
    /// First joint-limit row (rows follow the joints), if any.
    pub joint_limits: Option<usize>,
    /// First epigraph row of the minimax load term (two per load joint), if any.
    pub load: Option<usize>,
    /// Hard inequality rows.
    pub ineq: usize,
    /// First second-order cone of each contact.
    pub soc: Vec<usize>,
    /// Dimension (3) of every second-order cone, in order.
    pub cone_dims: Vec<usize>,
}

impl RowMap {
    /// Lays the blocks out: dynamics, contacts, then cones, torque limits, joint limits and the
    /// epigraph rows.
    pub fn new(model: &Model, contacts: &[ContactRows], joint_limits: bool, loads: &Loads) -> Self {
        let mut rows = RowMap {
            fb: if model.root == Root::FreeFlyer { 6 } else { 0 },
            ..RowMap::default()
        };
        let mut eq = rows.fb;
        for c in contacts {
            rows.contact_eq.push(eq);
            eq += c.motion_rows;
        }
        rows.eq = eq;
        let mut ineq = 0;
        let mut soc = 0;
        for c in contacts {
            rows.cone.push(ineq);
            ineq += c.cone_rows;
            rows.soc.push(soc);
            soc += c.soc.len();
            rows.cone_dims.extend(std::iter::repeat_n(3, c.soc.len()));
        }
        rows.torque = ineq;
        ineq += model.nj();
        if joint_limits {
            rows.joint_limits = Some(ineq);
            ineq += model.nj();
        }
        if loads.epigraph_rows() > 0 {
            rows.load = Some(ineq);
            ineq += loads.epigraph_rows();
        }
        rows.ineq = ineq;
        rows
    }

    /// Maps a QP constraint of a level to the program block it belongs to.
    pub fn locate(&self, c: ConstraintRef, inherited: &[RowSrc]) -> RowRef {
        let find = |starts: &[usize], i: usize| {
            starts
                .iter()
                .rposition(|&s| s <= i)
                .map(|k| (k, i - starts[k]))
        };
        let at = |block, row| RowRef { block, row };
        match c {
            ConstraintRef::Eq(i) if i < self.fb => at(Block::Dynamics, i),
            ConstraintRef::Eq(i) if i < self.eq => {
                let (k, r) = find(&self.contact_eq, i).unwrap_or((0, 0));
                at(Block::ContactKinematics(k), r)
            }
            ConstraintRef::Eq(i) => match inherited.get(i - self.eq) {
                Some(&RowSrc::Torque(j)) => at(Block::HigherLevelLoad, j),
                Some(RowSrc::Epigraph) => at(Block::HigherLevelLoad, usize::MAX),
                Some(&RowSrc::Task { task, row }) => at(Block::HigherLevelTask(task), row),
                Some(&RowSrc::Contact(r)) => at(Block::HigherLevelContact, r),
                None => at(Block::HigherLevelTask(0), 0),
            },
            ConstraintRef::Lower(i) | ConstraintRef::Upper(i) => {
                if i < self.torque {
                    let (k, r) = find(&self.cone, i).unwrap_or((0, 0));
                    at(Block::Cone(k), r)
                } else if let Some(r0) = self.load.filter(|&r0| i >= r0) {
                    at(Block::LoadRatio, (i - r0) / 2)
                } else if self.joint_limits.is_none_or(|j| i < j) {
                    at(Block::TorqueLimits, i - self.torque)
                } else {
                    at(Block::JointLimits, i - self.joint_limits.unwrap_or(0))
                }
            }
            ConstraintRef::Cone(k) => {
                let (ci, s) = find(&self.soc, k).unwrap_or((0, 0));
                at(Block::FrictionCone(ci), s)
            }
        }
    }
}

/// The variables an inequality block is written over.
#[derive(Clone, Copy)]
pub(crate) enum Basis<'a> {
    /// `x` itself (`M = I`, `x₀ = 0`). The rows of a block touch the same columns every tick,
    /// so only those entries are written; the others stay at the zero set at construction.
    Identity,
    /// `x = x_p + Z z` (the null space of the hard equalities).
    Null(&'a NullSpace),
}

/// A parametrisation `x = x₀ + M y` with the torque map over it.
pub(crate) struct Param<'a> {
    /// `M` and `x₀`.
    pub basis: Basis<'a>,
    /// `T M` (`nj × k`): the torques' dependence on `y` (`T` itself for the identity).
    pub tm: MatRef<'a, f64>,
    /// `T x₀ + n_a`: the torques at `y = 0`.
    pub tau0: &'a [f64],
}

impl Param<'_> {
    /// `x₀[i]`.
    #[inline]
    pub fn x0(&self, i: usize) -> f64 {
        match self.basis {
            Basis::Identity => 0.0,
            Basis::Null(ns) => ns.xp()[i],
        }
    }

    /// Entry `j` of row `i` of `M`.
    #[inline]
    pub fn m(&self, i: usize, j: usize) -> f64 {
        match self.basis {
            Basis::Identity => f64::from(u8::from(i == j)),
            Basis::Null(ns) => ns.z_row(i)[j],
        }
    }
}

/// Where a block writes its inequality rows: `C` (`m_in × k`) and the bounds.
pub(crate) struct IneqRows<'a> {
    /// The rows over `y`.
    pub c: MatMut<'a, f64>,
    /// Lower bounds.
    pub l: &'a mut [f64],
    /// Upper bounds.
    pub u: &'a mut [f64],
}

/// Every hard inequality block over `p`, in row order: the contacts' cones, the torque limits,
/// the joint limits (their bounds `joint_bounds` from [`joint_limits::all_bounds`]) and the
/// epigraph rows. `scratch` (`k × max cone rows`) serves the cone products in the null space
/// (unused for the identity).
#[allow(clippy::too_many_arguments)]
pub(crate) fn fill_inequalities(
    program: &Program,
    plan: &Plan,
    state: &State,
    loads: &Loads,
    joint_bounds: &[(f64, f64)],
    p: &Param<'_>,
    out: &mut IneqRows<'_>,
    scratch: &mut Mat<f64>,
) {
    let rows = &plan.rows;
    for (ci, c) in plan.contacts.iter().enumerate() {
        c.fill_cone(&state.contacts[ci], rows.cone[ci], p, out, scratch);
    }
    let position = program.formulation == crate::program::Formulation::Position;
    torque_limits::fill(
        rows.torque,
        &state.torque_lower,
        &state.torque_upper,
        position,
        p,
        out,
    );
    if let Some(r0) = rows.joint_limits {
        joint_limits::fill(r0, &program.model, joint_bounds, p, out);
    }
    epigraph::fill(rows, loads, p, out);
}

/// The largest violation by `x` of every hard inequality block, each evaluated from its own
/// definition instead of through `C` (the final hard-constraint check, docs/method.md §5), in
/// the row numbering of [`RowMap`]; `tau = T x + n_a` with `T = tm`. The same rows as
/// [`fill_inequalities`] over the identity, at the cost of the blocks' non-zeros only.
#[allow(clippy::too_many_arguments)]
pub(crate) fn inequality_violation(
    program: &Program,
    plan: &Plan,
    state: &State,
    loads: &Loads,
    joint_bounds: &[(f64, f64)],
    x: &[f64],
    (tm, tau): (MatRef<'_, f64>, &[f64]),
    worst: &mut Worst,
) {
    let rows = &plan.rows;
    for (ci, c) in plan.contacts.iter().enumerate() {
        c.cone_violation(&state.contacts[ci], rows.cone[ci], x, worst);
    }
    let position = program.formulation == crate::program::Formulation::Position;
    torque_limits::violation(
        rows.torque,
        &state.torque_lower,
        &state.torque_upper,
        tau,
        position.then_some(tm),
        worst,
    );
    if let Some(r0) = rows.joint_limits {
        joint_limits::violation(r0, &program.model, joint_bounds, x, worst);
    }
    epigraph::violation(rows, loads, x, tau, worst);
}
