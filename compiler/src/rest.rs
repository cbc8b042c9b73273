//! The program at rest: the initial state of the first tick and the exact checks that the robot
//! can stand still there (codes `E120`–`E122`).
//!
//! The initial state is the spec's initial posture and references: every posture task's
//! reference joint angles (later tasks override earlier ones), the other joints at neutral
//! clamped into their limits, zero velocity, and for a floating base a base turned so that the
//! first active ground contact is level (upright for a standing posture) and placed so that the
//! lowest point of the active ground contacts touches `z = 0`.
//!
//! At rest (`v = 0`, `v̇ = 0`) three facts are exact and need no solver:
//! - the ground contacts carry exactly the weight `m g` between them, so their `fmin` (and
//!   `fmax`) bound what they can carry (`E120`);
//! - a joint whose subtree holds no active contact supplies exactly its generalized gravity
//!   force `g_j(q)`, so its torque limits must contain it (`E121`);
//! - the initial posture lies inside the position limits the runtime enforces (`E122`).
//!
//! Everything else (the legs' torques, which depend on how the weight is shared; the cones and
//! centres of pressure) is proven by the QP dry tick of the root package's `check` module.

use crate::codes;
use wbc_program::model::{JointKind, Model, Root};
use wbc_program::program::{ContactModel, Program};
use wbc_program::spatial::V3;
use wbc_spec::{Diagnostic, Diagnostics, Posture, Span, Spec, TaskKind};

/// The state of the first tick.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialState {
    /// Configuration (`[x y z, qx qy qz qw, joints]` for a floating base).
    pub q: Vec<f64>,
    /// Velocity (zero).
    pub v: Vec<f64>,
    /// Per joint, the span of the posture-reference value that set it (`None`: neutral).
    pub set_by: Vec<Option<Span>>,
}

/// The initial state of `program`, compiled from `spec` (see the module docs).
pub fn initial_state(spec: &Spec, program: &Program) -> InitialState {
    let model = &program.model;
    let nj = model.nj();
    let mut q = model.neutral();
    let mut set_by = vec![None; nj];
    for (t, tp) in spec.tasks.iter().zip(&program.tasks) {
        let (TaskKind::Posture, wbc_program::program::TaskKind::Posture { joints }) =
            (t.kind.value, &tp.kind)
        else {
            continue;
        };
        let Some(Posture::Joints(map)) = t.reference.posture.as_ref().map(|p| &p.value) else {
            continue;
        };
        for &k in joints {
            let name = &model.joint(k).name;
            if let Some((_, v)) = map.iter().rev().find(|(g, _)| g.matches(name)) {
                q[model.joint_q_index(k)] = v.value;
                set_by[k] = Some(v.span);
            }
        }
    }
    if model.root == Root::FreeFlyer {
        level_first_ground_contact(model, program, &mut q);
        let bodies = model.body_placements(&q);
        let lowest = program
            .contacts
            .iter()
            .filter(|c| c.active && c.other_frame.is_none())
            .flat_map(|c| {
                let f = &model.frames[c.frame];
                let x = bodies[f.body].compose(&f.placement);
                let points: Vec<V3> = match &c.model {
                    ContactModel::FourForces { corners } => corners.clone(),
                    _ => vec![V3::zeros()],
                };
                points.into_iter().map(move |p| x.act_point(&p).z)
            })
            .fold(f64::INFINITY, f64::min);
        if lowest.is_finite() {
            q[2] -= lowest;
        }
    }
    InitialState {
        q,
        v: vec![0.0; model.nv()],
        set_by,
    }
}

/// Turns the (upright) base of `q` so that the first active ground contact's frame is level,
/// keeping its heading: a posture whose soles are not parallel to the pelvis (a squat with the
/// pelvis pitched forward) then starts with its feet flat on the ground, as the robot stands
/// there. Only the base's orientation changes; standing postures, feet already level, stay as
/// they are.
fn level_first_ground_contact(model: &Model, program: &Program, q: &mut [f64]) {
    let Some(c) = program
        .contacts
        .iter()
        .find(|c| c.active && c.other_frame.is_none())
    else {
        return;
    };
    let bodies = model.body_placements(q);
    let f = &model.frames[c.frame];
    // The frame's rotation relative to the (identity-oriented) base.
    let base = bodies[0].rot;
    let rel = base.transpose() * bodies[f.body].compose(&f.placement).rot;
    let yaw = rel[(1, 0)].atan2(rel[(0, 0)]);
    let heading = *nalgebra::Rotation3::from_axis_angle(&V3::z_axis(), yaw).matrix();
    let r = nalgebra::Rotation3::from_matrix_unchecked(heading * rel.transpose());
    let u = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
    q[3..7].copy_from_slice(&[u.i, u.j, u.k, u.w]);
}

/// The generalized gravity force of every joint at `q` (N m or N): the torque that holds the
/// joint's subtree against gravity, `g_j = −a_j · Σ_b (c_b − p_j) × m_b g` (revolute) or
/// `−a_j · Σ_b m_b g` (prismatic), over the bodies `b` the joint carries. It is the joint's
/// component of the runtime's `g(q)`.
pub fn gravity_torques(model: &Model, q: &[f64]) -> Vec<f64> {
    let bodies = model.body_placements(q);
    let nb = model.bodies.len();
    // Mass and first moment (m c, world) of every subtree, leaves first (depth-first order).
    let mut mass = vec![0.0; nb];
    let mut moment = vec![V3::zeros(); nb];
    for i in (0..nb).rev() {
        let b = &model.bodies[i];
        mass[i] += b.inertia.mass;
        moment[i] += bodies[i].act_point(&b.inertia.com) * b.inertia.mass;
        if let Some(p) = b.parent {
            let (m, mc) = (mass[i], moment[i]);
            mass[p] += m;
            moment[p] += mc;
        }
    }
    (0..model.nj())
        .map(|k| {
            let i = k + 1;
            let axis = bodies[i].rot * V3::z();
            let force = model.gravity * mass[i];
            match model.joint(k).kind {
                JointKind::Revolute => {
                    let lever = moment[i] - bodies[i].trans * mass[i];
                    -axis.dot(&lever.cross(&model.gravity))
                }
                JointKind::Prismatic => -axis.dot(&force),
            }
        })
        .collect()
}

/// The span of the `[limits.torque]` entry that sets joint `name`'s limit, if one does.
pub fn torque_limit_span(spec: &Spec, name: &str) -> Option<Span> {
    spec.limits
        .torque
        .iter()
        .rev()
        .find(|t| t.joints.matches(name))
        .map(|t| t.span)
}

/// Whether the subtree of body `i` holds body `b`.
fn carries(model: &Model, i: usize, mut b: usize) -> bool {
    loop {
        if b == i {
            return true;
        }
        match model.bodies[b].parent {
            Some(p) => b = p,
            None => return false,
        }
    }
}

fn rel_exceeds(x: f64, bound: f64) -> bool {
    x > bound + 1e-9 * bound.abs().max(1.0)
}

/// The exact rest checks of `program` at its initial state; `limits_span` locates limits that
/// come from the URDF.
pub fn check(spec: &Spec, program: &Program, limits_span: Span) -> Diagnostics {
    let mut d = Diagnostics::new();
    let state = initial_state(spec, program);
    posture_limits(spec, program, &state, &mut d);
    weight(spec, program, &state, &mut d);
    gravity(spec, program, &state, limits_span, &mut d);
    d
}

fn posture_limits(spec: &Spec, program: &Program, state: &InitialState, d: &mut Diagnostics) {
    if !program.limits.position {
        return;
    }
    let model = &program.model;
    for k in 0..model.nj() {
        let Some(span) = state.set_by[k] else {
            continue;
        };
        let (lo, hi) = (program.limits.q_lower[k], program.limits.q_upper[k]);
        let x = state.q[model.joint_q_index(k)];
        if x >= lo && x <= hi {
            continue;
        }
        let unit = match model.joint(k).kind {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        };
        d.push(
            Diagnostic::error(
                codes::POSTURE_OUTSIDE_LIMITS,
                span,
                format!(
                    "the initial posture puts `{}` at {x} {unit}, outside its position limits [{lo}, {hi}] {unit}: the first tick starts outside the limits it must keep",
                    model.joint(k).name
                ),
            )
            .with_label(format!("outside [{lo}, {hi}]"))
            .with_hint("give a reference inside the URDF limits, or set `[limits] position = false`")
            .with_note(spec.limits.position.span, "position limits enforced here (default: true)"),
        );
    }
}

fn weight(spec: &Spec, program: &Program, state: &InitialState, d: &mut Diagnostics) {
    let model = &program.model;
    if model.root != Root::FreeFlyer {
        return;
    }
    let mg = model.mass() * model.gravity.norm();
    let bodies = model.body_placements(&state.q);
    // Per active ground contact: its index and the least and most vertical force it can give
    // (the exact cone contains the pyramid, so these bounds hold for either cone).
    let mut lo = Vec::new();
    let mut hi = Vec::new();
    for (i, c) in program.contacts.iter().enumerate() {
        if !c.active || c.other_frame.is_some() {
            continue;
        }
        let f = &model.frames[c.frame];
        let rot = bodies[f.body].compose(&f.placement).rot;
        let n = rot * c.normal.unwrap_or_else(V3::z);
        let nz = n.z / n.norm();
        let s = (1.0 - nz * nz).max(0.0).sqrt();
        let (clo, chi) = (nz - c.mu * s, nz + c.mu * s);
        let bound = |coef: f64, at_positive: f64, at_negative: f64| {
            if coef > 0.0 {
                coef * at_positive
            } else if coef < 0.0 {
                coef * at_negative
            } else {
                0.0
            }
        };
        lo.push((i, bound(clo, c.fmin, c.fmax)));
        hi.push((i, bound(chi, c.fmax, c.fmin)));
    }
    if lo.is_empty() {
        return;
    }
    let total_lo: f64 = lo.iter().map(|x| x.1).sum();
    if rel_exceeds(total_lo, mg) {
        let singles: Vec<&(usize, f64)> = lo.iter().filter(|x| rel_exceeds(x.1, mg)).collect();
        if !singles.is_empty() {
            for &&(i, f) in &singles {
                let c = &spec.contacts[i];
                d.push(
                    Diagnostic::error(
                        codes::FORCE_BOUNDS_VS_WEIGHT,
                        c.fmin.span,
                        format!(
                            "contact \"{}\": fmin = {} N alone pushes {f:.1} N up, more than the robot's weight m g = {mg:.1} N: at rest the contacts carry exactly the weight",
                            c.name.value, c.fmin.value
                        ),
                    )
                    .with_label("above m g")
                    .with_hint(format!("lower `fmin` well below {mg:.0} N (it is the least normal force the contact must push)")),
                );
            }
        } else {
            let (first, rest) = lo.split_first().expect("non-empty");
            let c = &spec.contacts[first.0];
            let mut diag = Diagnostic::error(
                codes::FORCE_BOUNDS_VS_WEIGHT,
                c.fmin.span,
                format!(
                    "the active contacts' fmin push at least {total_lo:.1} N up together, more than the robot's weight m g = {mg:.1} N: at rest the contacts carry exactly the weight"
                ),
            )
            .with_label(format!("{:.1} N of it", first.1))
            .with_hint(format!("lower the `fmin` values: they must sum to less than {mg:.0} N"));
            for &(i, f) in rest {
                let o = &spec.contacts[i];
                diag = diag.with_note(
                    o.fmin.span,
                    format!("contact \"{}\" pushes at least {f:.1} N", o.name.value),
                );
            }
            d.push(diag);
        }
        return;
    }
    let total_hi: f64 = hi.iter().map(|x| x.1).sum();
    if rel_exceeds(mg, total_hi) {
        let spans: Vec<(usize, Span)> = hi
            .iter()
            .filter_map(|&(i, _)| spec.contacts[i].fmax.as_ref().map(|f| (i, f.span)))
            .collect();
        let Some(((i0, s0), rest)) = spans.split_first() else {
            return;
        };
        let mut diag = Diagnostic::error(
            codes::FORCE_BOUNDS_VS_WEIGHT,
            *s0,
            format!(
                "the active contacts' fmax let them push at most {total_hi:.1} N up together, less than the robot's weight m g = {mg:.1} N: at rest the contacts carry exactly the weight"
            ),
        )
        .with_label(format!("contact \"{}\"", spec.contacts[*i0].name.value))
        .with_hint(format!("raise the `fmax` values: together they must allow more than {mg:.0} N"));
        for &(i, s) in rest {
            diag = diag.with_note(
                s,
                format!("fmax of contact \"{}\"", spec.contacts[i].name.value),
            );
        }
        d.push(diag);
    }
}

fn gravity(
    spec: &Spec,
    program: &Program,
    state: &InitialState,
    limits_span: Span,
    d: &mut Diagnostics,
) {
    let model = &program.model;
    let g = gravity_torques(model, &state.q);
    let contact_bodies: Vec<usize> = program
        .contacts
        .iter()
        .filter(|c| c.active)
        .flat_map(|c| [Some(c.frame), c.other_frame])
        .flatten()
        .filter_map(|f| model.frames.get(f).map(|f| f.body))
        .collect();
    // Joints that carry no contact hold exactly g_j at rest; group them by the key setting
    // their limit.
    let mut groups: Vec<(Span, bool, Vec<String>)> = Vec::new();
    for (k, &gk) in g.iter().enumerate() {
        if contact_bodies.iter().any(|&b| carries(model, k + 1, b)) {
            continue;
        }
        let (lo, hi) = (
            program.limits.torque_lower[k],
            program.limits.torque_upper[k],
        );
        if !(rel_exceeds(gk, hi) || rel_exceeds(lo, gk)) {
            continue;
        }
        let name = &model.joint(k).name;
        let (span, written) = match torque_limit_span(spec, name) {
            Some(s) => (s, true),
            None => (limits_span, false),
        };
        let unit = match model.joint(k).kind {
            JointKind::Revolute => "N m",
            JointKind::Prismatic => "N",
        };
        let text = format!("`{name}` needs {gk:.2} {unit} (limits [{lo}, {hi}])");
        match groups.iter_mut().find(|x| x.0 == span) {
            Some(x) => x.2.push(text),
            None => groups.push((span, written, vec![text])),
        }
    }
    for (span, written, joints) in groups {
        let listed = joints
            .iter()
            .take(3)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        let more = if joints.len() > 3 {
            format!(" and {} more", joints.len() - 3)
        } else {
            String::new()
        };
        d.push(
            Diagnostic::error(
                codes::TORQUE_BELOW_GRAVITY,
                span,
                format!(
                    "torque limits below the gravity torque at the initial posture: {listed}{more}; these joints carry no contact, so at rest they supply exactly that torque"
                ),
            )
            .with_label(if written { "this limit" } else { "the URDF's effort limits" })
            .with_hint("raise these torque limits above the gravity torque of the links each joint carries"),
        );
    }
}
