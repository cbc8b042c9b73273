//! The QP layout: variable blocks, hard-constraint row blocks and per-level objective blocks,
//! each with its exact structural sparsity from the kinematic tree, and the DoF budget.
//!
//! Structure used (base velocities in the base frame, as in [`wbc_program::model`]):
//! * a frame Jacobian's non-zero columns are the DoFs on the path from the root to its body;
//!   the base's linear columns and prismatic joints have no angular part;
//! * `M[i][j] ≠ 0` iff the bodies of `i` and `j` are on one branch (one is an ancestor of the
//!   other); the base block's linear-linear part is `m I₃` (diagonal);
//! * `J_cᵀ w` on DoF `i` touches a contact's force components iff `i` moves the contact body
//!   (its moment components only through an angular column);
//! * the CoM Jacobian is dense; the centroidal angular momentum does not depend on the base's
//!   linear velocity.

use std::ops::Range;
use wbc_program::model::{JointKind, Model, Root};
use wbc_program::program::{
    Backend, Cone, ContactModel, ContactProgram, Formulation, Layout, LevelProgram, Program,
    RowBlock, RowKind, TaskKind, TaskProgram, VarBlock,
};

/// Kind of a `v` column, for the row types (linear/angular) it can appear in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColKind {
    /// Base linear velocity (linear rows only).
    BaseLinear,
    /// Base angular velocity.
    BaseAngular,
    /// Revolute joint.
    Revolute,
    /// Prismatic joint (linear rows only).
    Prismatic,
}

impl ColKind {
    /// True if the column has an angular part in a frame Jacobian.
    pub fn angular(self) -> bool {
        matches!(self, ColKind::BaseAngular | ColKind::Revolute)
    }
}

/// The kinematic tree seen column by column.
pub struct Tree {
    /// Velocity coordinates of the base (6 or 0).
    pub base_nv: usize,
    /// `nv`.
    pub nv: usize,
    /// Kind of each `v` column.
    pub kind: Vec<ColKind>,
    /// Per body: the sorted `v` columns of the DoFs on its path from the root (base included).
    pub path: Vec<Vec<usize>>,
    /// Per body: one past the last body of its subtree (bodies are in depth-first order).
    pub subtree_end: Vec<usize>,
}

impl Tree {
    /// The tree of `model`.
    pub fn new(model: &Model) -> Self {
        let base_nv = model.base_nv();
        let nb = model.bodies.len();
        let mut kind = Vec::with_capacity(model.nv());
        if model.root == Root::FreeFlyer {
            kind.extend([ColKind::BaseLinear; 3]);
            kind.extend([ColKind::BaseAngular; 3]);
        }
        for k in 0..model.nj() {
            kind.push(match model.joint(k).kind {
                JointKind::Revolute => ColKind::Revolute,
                JointKind::Prismatic => ColKind::Prismatic,
            });
        }
        let mut path: Vec<Vec<usize>> = Vec::with_capacity(nb);
        let mut subtree_end: Vec<usize> = (0..nb).map(|b| b + 1).collect();
        for (b, body) in model.bodies.iter().enumerate() {
            let p = match body.parent {
                Some(parent) if parent < b => {
                    let mut p = path[parent].clone();
                    p.push(base_nv + b - 1);
                    p
                }
                _ => (0..base_nv).collect(),
            };
            path.push(p);
        }
        for b in (1..nb).rev() {
            if let Some(parent) = model.bodies[b].parent.filter(|&p| p < b) {
                subtree_end[parent] = subtree_end[parent].max(subtree_end[b]);
            }
        }
        Tree {
            base_nv,
            nv: model.nv(),
            kind,
            path,
            subtree_end,
        }
    }

    /// Body moved by `v` column `c` (0 for a base column).
    fn body_of(&self, c: usize) -> usize {
        if c < self.base_nv {
            0
        } else {
            c - self.base_nv + 1
        }
    }

    /// Sorted union of the paths of `bodies`.
    pub fn support(&self, bodies: &[usize]) -> Vec<usize> {
        let mut cols: Vec<usize> = bodies
            .iter()
            .flat_map(|&b| self.path[b].iter().copied())
            .collect();
        cols.sort_unstable();
        cols.dedup();
        cols
    }

    /// Columns of the relative Jacobian `J_a − J_b` of a self-contact between bodies `a` and `b`:
    /// the DoFs on one path but not the other (the shared ones cancel).
    pub fn relative_support(&self, a: usize, b: usize) -> Vec<usize> {
        let (pa, pb) = (&self.path[a], &self.path[b]);
        let mut cols: Vec<usize> = pa
            .iter()
            .filter(|c| !pb.contains(c))
            .chain(pb.iter().filter(|c| !pa.contains(c)))
            .copied()
            .collect();
        cols.sort_unstable();
        cols
    }

    /// Columns and non-zeros of a Jacobian of `bodies` with `lin` linear and `ang` angular rows.
    pub fn jacobian(&self, bodies: &[usize], lin: usize, ang: usize) -> (Vec<usize>, usize) {
        let mut cols = Vec::new();
        let mut nnz = 0;
        for c in self.support(bodies) {
            let n = lin + if self.kind[c].angular() { ang } else { 0 };
            if n > 0 {
                cols.push(c);
                nnz += n;
            }
        }
        (cols, nnz)
    }

    /// Columns of row `r` of the mass matrix (a joint row: base, ancestors, subtree).
    fn mass_row(&self, r: usize) -> Vec<usize> {
        if r < self.base_nv {
            return (0..self.nv).collect();
        }
        let b = self.body_of(r);
        let mut cols = self.path[b].clone();
        cols.extend((b + 1..self.subtree_end[b]).map(|d| self.base_nv + d - 1));
        cols
    }
}

/// Force components of a contact touched by a Jacobian column with or without angular part.
fn force_components(c: &ContactProgram, angular: bool) -> Range<usize> {
    match c.model {
        ContactModel::WrenchCone { .. } if !angular => 0..3,
        _ => 0..c.force_dim(),
    }
}

/// Accumulates one row block: its rows, the union of its columns and its non-zeros.
struct Acc {
    name: String,
    kind: RowKind,
    rows: usize,
    cols: Vec<bool>,
    nnz: usize,
}

impl Acc {
    fn new(name: impl Into<String>, kind: RowKind, n: usize) -> Self {
        Acc {
            name: name.into(),
            kind,
            rows: 0,
            cols: vec![false; n],
            nnz: 0,
        }
    }

    /// Adds `rows` rows each touching `cols`.
    fn rows(&mut self, rows: usize, cols: impl IntoIterator<Item = usize>) {
        let mut k = 0;
        for c in cols {
            self.cols[c] = true;
            k += 1;
        }
        self.rows += rows;
        self.nnz += rows * k;
    }

    fn done(self) -> RowBlock {
        RowBlock {
            name: self.name,
            kind: self.kind,
            rows: self.rows,
            cols: runs(&self.cols),
            nnz: self.nnz,
        }
    }
}

/// Contiguous runs of the `true` entries of `mask`.
pub fn runs(mask: &[bool]) -> Vec<Range<usize>> {
    let mut out: Vec<Range<usize>> = Vec::new();
    for (i, &m) in mask.iter().enumerate() {
        if !m {
            continue;
        }
        match out.last_mut() {
            Some(r) if r.end == i => r.end = i + 1,
            _ => out.push(i..i + 1),
        }
    }
    out
}

/// Number of columns in `runs`.
pub fn run_len(runs: &[Range<usize>]) -> usize {
    runs.iter().map(|r| r.len()).sum()
}

/// A thermal load term placed in a level, over the controlled joints with motor data.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadRows {
    /// True for the minimax term (epigraph variable), false for the weighted torque term.
    pub minimax: bool,
    /// Joint indices the term covers.
    pub joints: Vec<usize>,
}

/// Name of the epigraph variable block of the minimax load term.
pub const MINIMAX_VAR: &str = "t:thermal.minimax";

/// Everything the layout depends on.
pub struct LayoutInput<'a> {
    /// The model.
    pub model: &'a Model,
    /// Controlled joints (indices, sorted).
    pub controlled: &'a [usize],
    /// Contacts.
    pub contacts: &'a [ContactProgram],
    /// Tasks.
    pub tasks: &'a [TaskProgram],
    /// Levels.
    pub levels: &'a [LevelProgram],
    /// Thermal load terms per level.
    pub loads: &'a [Vec<LoadRows>],
    /// Joint position or velocity limits enforced.
    pub joint_limits: bool,
}

/// Rows of the friction cone of one contact: `(linear rows, nnz, SOC groups)`; the SOC groups
/// (3 rows each) replace the 4 pyramid rows of each force.
fn cone_rows(c: &ContactProgram) -> (usize, usize, usize) {
    let tilted = c.normal.is_some_and(|n| n.x != 0.0 || n.y != 0.0);
    let exact = c.cone == Cone::Exact;
    match &c.model {
        ContactModel::WrenchCone { .. } => {
            // 4 friction rows (f_t, f_n), 4 CoP rows (n_x|n_y, f_n), 8 yaw rows (all 6), 1 f_n
            // bound row. A tilted normal makes every row touch every component.
            let (fric, cop, yaw, bound) = if tilted { (6, 6, 6, 3) } else { (2, 2, 6, 1) };
            if exact {
                (13, 4 * cop + 8 * yaw + bound, 1)
            } else {
                (17, 4 * fric + 4 * cop + 8 * yaw + bound, 0)
            }
        }
        m => {
            let k = match m {
                ContactModel::FourForces { corners } => corners.len(),
                _ => 1,
            };
            let (fric, bound) = if tilted { (3, 3) } else { (2, 1) };
            if exact {
                (1, k * bound, k)
            } else {
                (4 * k + 1, 4 * k * fric + k * bound, 0)
            }
        }
    }
}

/// Non-zeros of one SOC group `(μ f_n, f_t1, f_t2)`.
fn soc_nnz(c: &ContactProgram) -> usize {
    if c.normal.is_some_and(|n| n.x != 0.0 || n.y != 0.0) {
        9
    } else {
        3
    }
}

/// Builds the layout.
pub fn build(inp: &LayoutInput<'_>) -> Layout {
    let model = inp.model;
    let tree = Tree::new(model);
    let nv = tree.nv;
    let mut variables = vec![VarBlock {
        name: "v̇".into(),
        cols: 0..nv,
    }];
    let mut offset = nv;
    let mut wcols = Vec::with_capacity(inp.contacts.len());
    for c in inp.contacts {
        let r = offset..offset + c.force_dim();
        offset = r.end;
        wcols.push(r.start);
        variables.push(VarBlock {
            name: format!("w:{}", c.name),
            cols: r,
        });
    }
    let minimax = inp.loads.iter().flatten().any(|l| l.minimax);
    let tcol = offset;
    if minimax {
        variables.push(VarBlock {
            name: MINIMAX_VAR.into(),
            cols: offset..offset + 1,
        });
        offset += 1;
    }
    let n = offset;
    let bodies: Vec<Vec<usize>> = inp
        .contacts
        .iter()
        .map(|c| {
            let mut b = vec![model.frames.get(c.frame).map_or(0, |f| f.body)];
            if let Some(o) = c.other_frame {
                b.push(model.frames.get(o).map_or(0, |f| f.body));
            }
            b
        })
        .collect();
    let supports: Vec<Vec<usize>> = bodies
        .iter()
        .map(|b| match b[..] {
            [a, o] => tree.relative_support(a, o),
            _ => tree.support(b),
        })
        .collect();
    // Wrench columns touched by row `r` of `J_cᵀ` (all contacts).
    let wrench_cols = |r: usize| -> Vec<usize> {
        let mut out = Vec::new();
        for (ci, c) in inp.contacts.iter().enumerate() {
            if supports[ci].binary_search(&r).is_ok() {
                let ang = tree.kind[r].angular();
                out.extend(force_components(c, ang).map(|k| wcols[ci] + k));
            }
        }
        out
    };
    // Columns of the torque of joint `k` (`M_a v̇ + n_a − J_aᵀ w`).
    let torque_cols = |k: usize| -> Vec<usize> {
        let r = tree.base_nv + k;
        let mut cols = tree.mass_row(r);
        cols.extend(wrench_cols(r));
        cols
    };

    let mut constraints = Vec::new();
    if model.root == Root::FreeFlyer {
        let mut a = Acc::new("dynamics (floating base)", RowKind::Equality, n);
        for r in 0..6 {
            let mut cols: Vec<usize> = (0..nv).filter(|&c| r >= 3 || c >= 3 || c == r).collect();
            cols.extend(wrench_cols(r));
            a.rows(1, cols);
        }
        constraints.push(a.done());
    }
    for (ci, c) in inp.contacts.iter().enumerate() {
        let mut a = Acc::new(format!("contact:{}", c.name), RowKind::Equality, n);
        let ang = c.motion_dim() - 3;
        let (cols, nnz) = tree.jacobian(&bodies[ci], 3, ang);
        if c.other_frame.is_some() {
            // Self-contact: J_rel's columns; with fewer of them than motion rows the runtime
            // keeps one row per column, J_pathᵀ J_rel (dense over the path).
            let path = &supports[ci];
            let rows = c.motion_dim().min(path.len());
            let nnz = if rows < c.motion_dim() {
                rows * path.len()
            } else {
                path.iter()
                    .map(|&k| 3 + if tree.kind[k].angular() { ang } else { 0 })
                    .sum()
            };
            a.rows(rows, path.clone());
            a.nnz = nnz;
        } else {
            a.rows(c.motion_dim(), cols);
            a.nnz = nnz;
        }
        constraints.push(a.done());
    }
    for (ci, c) in inp.contacts.iter().enumerate() {
        let w = wcols[ci]..wcols[ci] + c.force_dim();
        let (rows, nnz, groups) = cone_rows(c);
        let tilted = c.normal.is_some_and(|n| n.x != 0.0 || n.y != 0.0);
        let point_forces = !matches!(c.model, ContactModel::WrenchCone { .. });
        let mut a = Acc::new(format!("cone:{}", c.name), RowKind::Inequality, n);
        if groups > 0 && point_forces && !tilted {
            // Only the normal-force bound stays linear: it touches the f_z components.
            a.rows(rows, w.clone().skip(2).step_by(3));
        } else {
            a.rows(rows, w.clone());
        }
        a.nnz = nnz;
        constraints.push(a.done());
        if groups > 0 {
            let mut s = Acc::new(format!("soc:{}", c.name), RowKind::Inequality, n);
            if point_forces {
                s.rows(3 * groups, w);
            } else {
                s.rows(3 * groups, w.start..w.start + 3);
            }
            s.nnz = groups * soc_nnz(c);
            constraints.push(s.done());
        }
    }
    let mut a = Acc::new("torque limits", RowKind::Inequality, n);
    for &k in inp.controlled {
        a.rows(1, torque_cols(k));
    }
    constraints.push(a.done());
    if inp.joint_limits {
        let mut a = Acc::new("joint limits", RowKind::Inequality, n);
        for &k in inp.controlled {
            a.rows(1, [tree.base_nv + k]);
        }
        constraints.push(a.done());
    }
    let locked: Vec<usize> = (0..model.nj())
        .filter(|k| inp.controlled.binary_search(k).is_err())
        .collect();
    if !locked.is_empty() {
        let mut a = Acc::new("locked joints", RowKind::Equality, n);
        for k in locked {
            a.rows(1, [tree.base_nv + k]);
        }
        constraints.push(a.done());
    }

    let mut levels = Vec::with_capacity(inp.levels.len());
    for (li, level) in inp.levels.iter().enumerate() {
        let mut blocks = Vec::new();
        for &(ti, _) in &level.tasks {
            let Some(t) = inp.tasks.get(ti) else { continue };
            let mut a = Acc::new(format!("task:{}", t.name), RowKind::Objective, n);
            let on = |r: usize| t.mask.get(r).copied().unwrap_or(false) as usize;
            let frame_body = |f: usize| model.frames.get(f).map_or(0, |f| f.body);
            match &t.kind {
                TaskKind::Com => a.rows(t.rows(), 0..nv),
                TaskKind::AngularMomentum => a.rows(
                    t.rows(),
                    (0..nv).filter(|&c| tree.kind[c] != ColKind::BaseLinear),
                ),
                TaskKind::Posture { joints } => {
                    for (r, &k) in joints.iter().enumerate() {
                        if on(r) == 1 {
                            a.rows(1, [tree.base_nv + k]);
                        }
                    }
                }
                TaskKind::Frame { frame }
                | TaskKind::Position { frame }
                | TaskKind::Orientation { frame } => {
                    let (lin, ang) = match t.kind {
                        TaskKind::Frame { .. } => (on(0) + on(1) + on(2), on(3) + on(4) + on(5)),
                        TaskKind::Position { .. } => (t.rows(), 0),
                        _ => (0, t.rows()),
                    };
                    let (cols, nnz) = tree.jacobian(&[frame_body(*frame)], lin, ang);
                    a.rows(lin + ang, cols);
                    a.nnz = nnz;
                }
                TaskKind::RelativePose { frame, relative_to } => {
                    // J_rel is zero on the DoFs both frames share; in `relative_to`'s axes a
                    // column's linear rows are all filled, its angular rows if it rotates.
                    let (lin, ang) = (on(0) + on(1) + on(2), on(3) + on(4) + on(5));
                    let cols = tree.relative_support(frame_body(*frame), frame_body(*relative_to));
                    let nnz = cols
                        .iter()
                        .map(|&c| lin + if tree.kind[c].angular() { ang } else { 0 })
                        .sum();
                    a.rows(lin + ang, cols);
                    a.nnz = nnz;
                }
            }
            blocks.push(a.done());
        }
        for load in inp.loads.get(li).into_iter().flatten() {
            if load.minimax {
                // ±τ_i / τmct,i − t ≤ 0 per joint, then the cost on t.
                let mut c = Acc::new("load:thermal.minimax", RowKind::Inequality, n);
                for &k in &load.joints {
                    let mut cols = torque_cols(k);
                    cols.push(tcol);
                    c.rows(2, cols);
                }
                blocks.push(c.done());
                let mut o = Acc::new("load:thermal.minimax", RowKind::Objective, n);
                o.rows(1, [tcol]);
                blocks.push(o.done());
            } else {
                let mut o = Acc::new("load:thermal.weighted", RowKind::Objective, n);
                for &k in &load.joints {
                    o.rows(1, torque_cols(k));
                }
                blocks.push(o.done());
            }
        }
        levels.push(blocks);
    }
    Layout {
        n,
        variables,
        constraints,
        levels,
    }
}

/// The DoF budget of one level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Objective rows the level asks (task rows and joint-load rows).
    pub rows: usize,
    /// Of these, task rows (they act on `v̇` only).
    pub task_rows: usize,
    /// DoF left for it. Task rows act on the motion DoF (`v̇` minus the contact and locked-joint
    /// rows); joint-load rows act on the torques, so they also have the internal wrench (force
    /// variables and `t` minus the floating-base rows). Higher levels' rows are subtracted.
    pub left: isize,
}

impl Budget {
    /// True if the level asks more rows than it has DoF left.
    pub fn over(&self) -> bool {
        self.rows as isize > self.left
    }
}

/// Hard equality rows of a layout.
pub fn equality_rows(layout: &Layout) -> usize {
    layout
        .constraints
        .iter()
        .filter(|b| b.kind == RowKind::Equality)
        .map(|b| b.rows)
        .sum()
}

/// The DoF budget of every level, highest first.
pub fn budget(layout: &Layout) -> Vec<Budget> {
    let cols = |name: &str| -> isize {
        layout
            .variables
            .iter()
            .filter(|v| v.name == name)
            .map(|v| v.cols.len() as isize)
            .sum()
    };
    let eq_rows = |pred: &dyn Fn(&str) -> bool| -> isize {
        layout
            .constraints
            .iter()
            .filter(|b| b.kind == RowKind::Equality && pred(&b.name))
            .map(|b| b.rows as isize)
            .sum()
    };
    let base = eq_rows(&|n| n.starts_with("dynamics"));
    let mut motion = cols("v̇") - (equality_rows(layout) as isize - base);
    let mut wrench = layout.n as isize - cols("v̇") - base;
    layout
        .levels
        .iter()
        .map(|blocks| {
            let objective = |load: bool| -> usize {
                blocks
                    .iter()
                    .filter(|b| b.kind == RowKind::Objective && b.name.starts_with("load:") == load)
                    .map(|b| b.rows)
                    .sum()
            };
            let (task_rows, load_rows) = (objective(false), objective(true));
            let left = if load_rows > 0 {
                motion + wrench
            } else {
                motion
            };
            // An over-determined level uses up what is left, no more.
            motion = (motion - task_rows as isize).max(0);
            wrench -= load_rows as isize;
            if wrench < 0 {
                motion += wrench;
                wrench = 0;
            }
            Budget {
                rows: task_rows + load_rows,
                task_rows,
                left,
            }
        })
        .collect()
}

/// Estimated bytes of dense QP storage over all levels: per level `H` (n×n), `g`, `x` (n),
/// equality rows (hard + higher levels' objective rows, frozen) `× (n + 1)`, inequality rows
/// `× (n + 2)` (`C`, `l`, `u`), objective rows `× (n + 1)`; 8 bytes per entry.
pub fn preallocated_bytes(layout: &Layout) -> Vec<usize> {
    let n = layout.n;
    let eq = equality_rows(layout);
    let ineq: usize = layout
        .constraints
        .iter()
        .filter(|b| b.kind == RowKind::Inequality)
        .map(|b| b.rows)
        .sum();
    let mut frozen = 0;
    layout
        .levels
        .iter()
        .map(|blocks| {
            let rows = |k: RowKind| -> usize {
                blocks.iter().filter(|b| b.kind == k).map(|b| b.rows).sum()
            };
            let obj = rows(RowKind::Objective);
            let lin = rows(RowKind::Inequality);
            let entries =
                n * n + 2 * n + (eq + frozen) * (n + 1) + (ineq + lin) * (n + 2) + obj * (n + 1);
            frozen += obj;
            8 * entries
        })
        .collect()
}

/// The size of one level's QP as the runtime builds it (`runtime/src/controller/mod.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SolvedSize {
    /// Variables of the full QP (`x = [v̇; w(; t)]`).
    pub full_n: usize,
    /// Equality rows of the full QP: the hard equalities plus the rows inherited from the
    /// levels above.
    pub full_eq: usize,
    /// Variables of the QP the backend solves: `full_n` minus the hard equality rows when
    /// they are condensed (dense backend), else `full_n`.
    pub n: usize,
    /// Equality rows of the solved QP (only the inherited ones when condensed).
    pub eq: usize,
    /// Linear inequality rows (linear cones, limits and the minimax epigraph rows, in every
    /// level; condensed, also four rows per exact cone).
    pub ineq: usize,
    /// Rows of second-order friction cones (3 per exact cone; 0 when condensed).
    pub soc: usize,
    /// Objective rows of the level (task rows and load-term rows).
    pub objective: usize,
}

/// Whether the runtime condenses the hard equalities of `program`: the dense backend
/// (`Controller::new`), with a QP formulation (the nullspace baseline solves no QP). Its exact
/// cones become four linear rows each (docs/method.md §5.1).
pub fn condensed(program: &Program) -> bool {
    program.formulation != Formulation::Nullspace && program.solver.backend == Backend::Dense
}

/// Every level's QP size as the runtime allocates it, highest level first.
pub fn solved_sizes(program: &Program) -> Vec<SolvedSize> {
    let l = &program.layout;
    let hard_eq = equality_rows(l);
    let is_soc = |b: &RowBlock| b.name.starts_with("soc:");
    let rows = |blocks: &[RowBlock], kind: RowKind| -> usize {
        blocks
            .iter()
            .filter(|b| b.kind == kind && !is_soc(b))
            .map(|b| b.rows)
            .sum()
    };
    let soc = l
        .constraints
        .iter()
        .filter(|b| is_soc(b))
        .map(|b| b.rows)
        .sum();
    // The runtime keeps the minimax epigraph rows among the hard inequalities of every level.
    let ineq = rows(&l.constraints, RowKind::Inequality)
        + l.levels
            .iter()
            .map(|b| rows(b, RowKind::Inequality))
            .sum::<usize>();
    let cond = condensed(program);
    // Condensed, each 3-row second-order cone is four linear rows: its cut and the square around
    // it (runtime/src/controller/formulation/cones.rs).
    let (ineq, soc) = if cond {
        (ineq + 4 * (soc / 3), 0)
    } else {
        (ineq, soc)
    };
    let mut inherited = 0;
    l.levels
        .iter()
        .map(|blocks| {
            let objective = rows(blocks, RowKind::Objective);
            let s = SolvedSize {
                full_n: l.n,
                full_eq: hard_eq + inherited,
                n: if cond { l.n - hard_eq } else { l.n },
                eq: if cond { inherited } else { hard_eq + inherited },
                ineq,
                soc,
                objective,
            };
            inherited += objective;
            s
        })
        .collect()
}
