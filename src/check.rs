//! The full check of a task spec: compile it (every spec and URDF check, the runtime contract
//! and the exact rest checks of [`wbc_compiler::rest`]), then prove that the program runs — a
//! dry first tick of the real controller, and a static-equilibrium QP — so that impossible
//! bounds are located errors before the robot is switched on. `wbc-compile` runs this.
//!
//! The compiler library stays solver-free; this module is where the compiler and the runtime's
//! solvers meet.
//!
//! - **Dry first tick** (`E123`): `Controller::new`, then one `step` at the initial state of
//!   [`wbc_compiler::rest::initial_state`] (the spec's initial posture and references, zero
//!   velocity, the lowest active contact on `z = 0`). A failing level is reported at the key
//!   behind the constraint block the runtime names (a contact's `fmin`, a `[limits.torque]`
//!   entry, a posture reference…), with the level's tasks and the active contacts.
//! - **Standing still** (`E121`): with `v̇ = 0` the hard rows of that tick leave a QP over the
//!   contact forces alone — the floating-base rows, the cones and force bounds, the torque
//!   limits `τ = g_a − K_aᵀ w`. If it is infeasible while the same QP without torque limits is
//!   feasible, the torque limits exclude standing still (the tick itself may succeed by
//!   accelerating); the solver's conflict set names the joints. If it is infeasible even
//!   without them, the initial posture is no static equilibrium on the active contacts (a
//!   single-support spec starting with the CoM between the feet): nothing is reported, since the
//!   tick, proven feasible, moves the robot first.

use std::path::Path;

use wbc_compiler::compile::{compile_cached, limits_span, CompileResult, UrdfCache};
use wbc_compiler::{codes, rest};
use wbc_program::program::{Formulation, Program, RowKind};
use wbc_runtime::controller::{Block, Controller, RowRef, StepError};
use wbc_runtime::qp::{
    ClarabelBackend, ClarabelOptions, ConstraintRef, DenseBackend, DenseOptions, QpBackend,
    QpError, QpProblem,
};
use wbc_spec::{Diagnostic, Diagnostics, SourceMap, Span, Spec};

/// Reads, compiles and dry-runs the spec at `path`; the result holds every diagnostic.
pub fn check_file(path: impl AsRef<Path>, sources: &mut SourceMap) -> CompileResult {
    check_loaded(
        wbc_spec::load(path, sources),
        sources,
        &mut UrdfCache::new(),
    )
}

/// [`check_file`] on spec text shown as `file_name`, reusing `cache`.
pub fn check_source(
    text: &str,
    file_name: &str,
    sources: &mut SourceMap,
    cache: &mut UrdfCache,
) -> CompileResult {
    check_loaded(
        wbc_spec::parse_str(text, file_name, sources),
        sources,
        cache,
    )
}

fn check_loaded(
    loaded: wbc_spec::LoadResult,
    sources: &mut SourceMap,
    cache: &mut UrdfCache,
) -> CompileResult {
    let (spec, mut diags) = loaded?;
    let compiled = compile_cached(&spec, sources, cache);
    let out = match compiled {
        Ok((program, warnings)) => {
            diags.append(warnings);
            let dry = dry_tick(&spec, &program, sources);
            let failed = dry.has_errors();
            diags.append(dry);
            if failed {
                Err(diags)
            } else {
                Ok((program, diags))
            }
        }
        Err(e) => {
            diags.append(e);
            Err(diags)
        }
    };
    match out {
        Ok((p, mut d)) => {
            d.sort();
            Ok((p, d))
        }
        Err(mut d) => {
            d.sort();
            Err(d)
        }
    }
}

/// The dry first tick and the standing-still QP of `program`, compiled from `spec`.
pub fn dry_tick(spec: &Spec, program: &Program, sources: &SourceMap) -> Diagnostics {
    let mut d = Diagnostics::new();
    let mut c = match Controller::new(program) {
        Ok(c) => c,
        Err(e) => {
            d.push(
                Diagnostic::error(
                    codes::RUNTIME_REFUSES,
                    spec.robot.span,
                    format!("the runtime refuses the compiled program: {e}"),
                )
                .with_label("this program")
                .with_hint("the compiler should have reported this: please report it as a bug"),
            );
            return d;
        }
    };
    let state = rest::initial_state(spec, program);
    let loc = Locator {
        spec,
        program,
        state: &state,
        limits: limits_span(spec, sources),
    };
    let mut cmd = c.command();
    if let Err(e) = c.step(&state.q, &state.v, &mut cmd) {
        // The whole conflict set of the failing level, from a fresh solve of its full QP.
        let conflicts = match e {
            StepError::Solver { level, .. } => level_conflicts(&c, program, level),
            _ => Vec::new(),
        };
        d.push(loc.tick_error(&e, &conflicts));
        return d;
    }
    if program.formulation == Formulation::InverseDynamics {
        if let Some(diag) = standing_still(&c, &loc) {
            d.push(diag);
        }
    }
    d
}

/// Points runtime rows at spec keys.
struct Locator<'a> {
    spec: &'a Spec,
    program: &'a Program,
    state: &'a rest::InitialState,
    limits: Span,
}

impl Locator<'_> {
    /// The key behind row `r`, and a label for it.
    fn locate(&self, r: RowRef) -> (Span, String) {
        let spec = self.spec;
        let p = self.program;
        let joint = |j: usize| p.model.joint(j).name.clone();
        match r.block {
            Block::Dynamics => (spec.robot.span, "floating-base dynamics".into()),
            Block::ContactKinematics(c) => {
                (spec.contacts[c].frame.span, "contact kinematics".into())
            }
            Block::Cone(c) => {
                let sc = &spec.contacts[c];
                let rows = cone_rows(p, c);
                if r.row + 1 == rows {
                    match &sc.fmax {
                        Some(f) if sc.fmin.value == 0.0 => (f.span, "normal-force bound".into()),
                        _ => (sc.fmin.span, "normal-force bound".into()),
                    }
                } else {
                    let span = sc.sole.as_ref().map_or(sc.mu.span, |s| s.span());
                    (span, "friction / centre-of-pressure rows".into())
                }
            }
            Block::FrictionCone(c) => (spec.contacts[c].mu.span, "friction cone".into()),
            Block::TorqueLimits => match rest::torque_limit_span(spec, &joint(r.row)) {
                Some(s) => (s, format!("torque limit of `{}`", joint(r.row))),
                None => (
                    self.limits,
                    format!("URDF torque limit of `{}`", joint(r.row)),
                ),
            },
            Block::JointLimits => match self.state.set_by.get(r.row).copied().flatten() {
                Some(s) => (s, format!("initial position of `{}`", joint(r.row))),
                None => (
                    spec.limits.position.span,
                    format!("position limits of `{}`", joint(r.row)),
                ),
            },
            Block::HigherLevelTask(t) => {
                (spec.tasks[t].name.span, "kept from a higher level".into())
            }
            Block::HigherLevelContact => (
                spec.robot.span,
                "a line-contact or approach row of level 0".into(),
            ),
            Block::LoadRatio | Block::HigherLevelLoad => (
                spec.thermal.as_ref().map_or(self.limits, |t| t.span),
                "joint-load term".into(),
            ),
        }
    }

    /// Names of level `k`'s tasks and of the active contacts.
    fn level_note(&self, k: usize) -> (Option<Span>, String) {
        let p = self.program;
        let tasks: Vec<&str> = p
            .levels
            .get(k)
            .map(|l| {
                l.tasks
                    .iter()
                    .map(|&(t, _)| p.tasks[t].name.as_str())
                    .collect()
            })
            .unwrap_or_default();
        let contacts: Vec<&str> = p
            .contacts
            .iter()
            .filter(|c| c.active)
            .map(|c| c.name.as_str())
            .collect();
        (
            self.spec.levels.get(k).map(|l| l.span),
            format!(
                "level {k}: tasks {}; active contacts {}",
                list(&tasks),
                list(&contacts)
            ),
        )
    }

    fn tick_error(&self, e: &StepError, conflicts: &[RowRef]) -> Diagnostic {
        let p = self.program;
        let (level, culprit, what) = match *e {
            StepError::Solver {
                level,
                error,
                culprit,
            } => (Some(level), culprit, error.to_string()),
            StepError::ConstraintViolated { at, violation } => (
                None,
                at,
                format!("the solution violates a hard constraint by {violation:e}"),
            ),
            _ => (None, None, e.describe(p)),
        };
        let culprit_text = culprit.map_or(String::new(), |r| {
            format!(" (the runtime names the {})", r.describe(p))
        });
        let level_text = level.map_or(String::new(), |k| format!(" in level {k}"));
        // Locate at the bound a user sets (a torque limit, a force bound) when the conflict
        // set has one, else at the row the runtime names.
        let primary = conflicts
            .iter()
            .copied()
            .find(|r| matches!(r.block, Block::TorqueLimits | Block::Cone(_)))
            .or(culprit);
        let infeasible = matches!(
            e,
            StepError::Solver {
                error: QpError::Infeasible { .. },
                ..
            }
        );
        let cap = matches!(
            e,
            StepError::Solver {
                error: QpError::IterationLimit { .. },
                ..
            }
        );
        let (span, label) = match primary {
            _ if cap => (
                self.spec.controller.solver.max_iterations.span,
                "iteration cap".into(),
            ),
            Some(r) => self.locate(r),
            None => (
                level
                    .and_then(|k| self.spec.levels.get(k).map(|l| l.span))
                    .unwrap_or(self.spec.robot.span),
                "this level".into(),
            ),
        };
        let mut d = Diagnostic::error(
            codes::DRY_TICK,
            span,
            format!(
                "the dry first tick (initial posture, zero velocity) fails{level_text}: {what}{culprit_text}"
            ),
        )
        .with_label(label)
        .with_hint(if cap {
            "raise `controller.solver.max_iterations`: the first tick, from a cold start, needs the most active-set changes"
        } else if infeasible {
            "the hard constraints cannot all hold at the initial state: relax the bound named here, or change the initial posture"
        } else {
            "the solver fails numerically at the initial state: check the scale of the weights, gains and bounds involved, or `controller.solver.tolerance`"
        });
        if let Some(k) = level {
            let (s, text) = self.level_note(k);
            d = d.with_note(s, text);
        }
        // Joint-limit rows (acceleration bounds from the position limits over the horizon)
        // join any conflict where the robot would collapse: counted, not located.
        let mut seen = vec![span];
        let mut joint_rows = 0;
        for r in conflicts {
            if r.block == Block::JointLimits {
                joint_rows += 1;
                continue;
            }
            let (s, text) = self.locate(*r);
            if !seen.contains(&s) {
                seen.push(s);
                d = d.with_note(s, format!("in the conflict: {text} ({})", r.describe(p)));
            }
        }
        if joint_rows > 0 {
            d = d.with_note(
                None::<Span>,
                format!("in the conflict too: the acceleration bounds of {joint_rows} joints (position limits over `limits.horizon`)"),
            );
        }
        d
    }
}

fn list(names: &[&str]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Linear cone rows of contact `c` in the layout.
fn cone_rows(p: &Program, c: usize) -> usize {
    let name = format!("cone:{}", p.contacts[c].name);
    p.layout
        .constraints
        .iter()
        .find(|b| b.name == name)
        .map_or(0, |b| b.rows)
}

/// The hard inequality blocks of the runtime, in its row order: linear cones, torque limits,
/// joint limits, minimax epigraph rows.
fn inequality_block(p: &Program, row: usize) -> Option<RowRef> {
    let mut start = 0;
    let mut contact = 0;
    for b in &p.layout.constraints {
        if b.kind != RowKind::Inequality || b.name.starts_with("soc:") {
            continue;
        }
        let block = if b.name.starts_with("cone:") {
            contact += 1;
            Block::Cone(contact - 1)
        } else if b.name == "torque limits" {
            Block::TorqueLimits
        } else {
            Block::JointLimits
        };
        if row < start + b.rows {
            return Some(RowRef {
                block,
                row: row - start,
            });
        }
        start += b.rows;
    }
    Some(RowRef {
        block: Block::LoadRatio,
        row: (row - start) / 2,
    })
}

/// The QP over the contact forces `w` at rest (`v̇ = 0`) from the hard rows of the last tick:
/// the floating-base rows, the cones and force bounds, and (with `torque`) the torque limits
/// `τ = g_a − K_aᵀ w`. `None` if a row on `v̇` alone excludes `v̇ = 0` (a joint outside its
/// position limits, which the compiler reports as `E122`).
fn rest_problem(full: &QpProblem, p: &Program, torque: bool) -> Option<QpProblem> {
    let (n, nv) = (full.n(), p.model.nv());
    let nw = n - nv;
    // Equality rows that involve the forces (floating-base rows, released contacts); the
    // active contacts' rows are 0 = 0 at rest.
    let kept: Vec<usize> = (0..full.m_eq())
        .filter(|&i| (0..nw).any(|j| full.a()[(i, nv + j)] != 0.0))
        .collect();
    let mut qp = QpProblem::with_cones(nw, kept.len(), full.m_in(), full.cone_dims());
    {
        let mut h = qp.h_mut();
        for j in 0..nw {
            h[(j, j)] = 1.0;
        }
    }
    {
        let mut a = qp.a_mut();
        for (r, &i) in kept.iter().enumerate() {
            for j in 0..nw {
                a[(r, j)] = full.a()[(i, nv + j)];
            }
        }
    }
    for (r, &i) in kept.iter().enumerate() {
        qp.b_mut()[r] = full.b()[i];
    }
    {
        let mut cm = qp.c_mut();
        for i in 0..full.m_in() {
            for j in 0..nw {
                cm[(i, j)] = full.c()[(i, nv + j)];
            }
        }
    }
    for i in 0..full.m_in() {
        let zero = (0..nw).all(|j| full.c()[(i, nv + j)] == 0.0);
        let (l, u) = (full.l()[i], full.u()[i]);
        let free = zero
            || (!torque
                && matches!(
                    inequality_block(p, i).map(|r| r.block),
                    Some(Block::TorqueLimits)
                ));
        if zero && (l > 1e-9 || u < -1e-9) {
            return None;
        }
        let (l, u) = if free {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (l, u)
        };
        qp.l_mut()[i] = l;
        qp.u_mut()[i] = u;
    }
    if qp.has_cones() {
        let rows = full.cone_k().nrows();
        let mut k = qp.cone_k_mut();
        for r in 0..rows {
            for j in 0..nw {
                k[(r, j)] = full.cone_k()[(r, nv + j)];
            }
        }
        qp.cone_d_mut().copy_from_slice(full.cone_d());
    }
    Some(qp)
}

/// Solves `qp`: `Ok` if feasible, `Err(conflicts)` if infeasible, `Ok` too when the solver
/// fails without proving infeasibility (iteration cap, numerics: no claim is made).
fn feasible(qp: &QpProblem) -> Result<(), Vec<ConstraintRef>> {
    let mut backend: Box<dyn QpBackend> = if qp.has_cones() {
        Box::new(ClarabelBackend::new(qp, ClarabelOptions::default()))
    } else {
        Box::new(DenseBackend::for_problem(qp, DenseOptions::default()))
    };
    let mut x = vec![0.0; qp.n()];
    match backend.solve(qp, &mut x) {
        Ok(_) => Ok(()),
        Err(QpError::Infeasible { constraint }) => {
            let mut refs: Vec<ConstraintRef> = backend.conflicts().to_vec();
            refs.extend(constraint.filter(|c| !refs.contains(c)));
            Err(refs)
        }
        Err(_) => Ok(()),
    }
}

/// The inequality rows in the conflict set of level `k`'s full QP (as the last tick assembled
/// it), solved afresh.
fn level_conflicts(c: &Controller, p: &Program, k: usize) -> Vec<RowRef> {
    let qp = c.full_problem(k);
    let mut out: Vec<RowRef> = Vec::new();
    if let Err(refs) = feasible(&qp) {
        for r in refs {
            if let ConstraintRef::Lower(i) | ConstraintRef::Upper(i) = r {
                if let Some(x) = inequality_block(p, i).filter(|x| !out.contains(x)) {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// Torque limits that exclude standing still: at rest (`v̇ = 0`) no contact wrench within the
/// cones and force bounds keeps the supporting joints' torques within their limits, although
/// one would without the limits. `None` if the robot can stand still, or if even without
/// torque limits it cannot (the initial posture is then no static equilibrium on the active
/// contacts — a single-support spec starting with the CoM between the feet — and the tick's
/// accelerations, proven feasible, move it first).
fn standing_still(c: &Controller, loc: &Locator<'_>) -> Option<Diagnostic> {
    let p = loc.program;
    let full = c.full_problem(0);
    let qp = rest_problem(&full, p, true)?;
    let conflicts = feasible(&qp).err()?;
    let relaxed = rest_problem(&full, p, false)?;
    feasible(&relaxed).ok()?;
    let mut joints: Vec<RowRef> = conflicts
        .iter()
        .filter_map(|&r| match r {
            ConstraintRef::Lower(i) | ConstraintRef::Upper(i) => inequality_block(p, i),
            _ => None,
        })
        .filter(|r| r.block == Block::TorqueLimits)
        .collect();
    joints.dedup();
    let names: Vec<String> = joints
        .iter()
        .map(|r| format!("`{}`", p.model.joint(r.row).name))
        .collect();
    let (span, label) = match joints.first() {
        Some(&r) => loc.locate(r),
        None => (loc.limits, "torque limits".into()),
    };
    let mut d = Diagnostic::error(
        codes::TORQUE_BELOW_GRAVITY,
        span,
        format!(
            "torque limits exclude standing still at the initial posture: no contact forces within the cones and force bounds hold the robot there within its torque limits (it could without them){}",
            if names.is_empty() {
                String::new()
            } else {
                format!("; binding: {}", names.join(", "))
            }
        ),
    )
    .with_label(label)
    .with_hint("raise these torque limits: at rest the supporting joints carry the weight");
    let mut seen = vec![span];
    for r in joints.iter().skip(1) {
        let (s, text) = loc.locate(*r);
        if !seen.contains(&s) {
            seen.push(s);
            d = d.with_note(s, text);
        }
    }
    Some(d)
}
