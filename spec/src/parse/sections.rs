//! The walk of each section of the spec into the typed model, with per-section checks.

use super::{
    array, frame_name, glob, globs, levels, number, numbers, string, string_content_start, Check,
    Cx, Tab, Val,
};
use crate::codes;
use crate::diagnostic::Diagnostic;
use crate::model::*;
use crate::span::{Span, Spanned};
use crate::suggest::did_you_mean;
use std::path::Path;
use toml::de::{DeTable, DeValue};

/// Extra advice for a failed number check on `path`.
pub(super) fn hint_for(path: &str) -> Option<String> {
    let h = match path {
        "contact.mu" => {
            "rubber soles on floors have mu ≈ 0.5–1.0; a conservative value such as 0.3–0.5 \
             keeps a margin"
        }
        "contact.half_size" => "half the sole's length and width in metres, e.g. [0.1, 0.065]",
        "contact.fmax" => "the largest normal force the contact may carry, in newtons",
        "contact.fmin" => "a unilateral contact can only push: fmin ≥ 0 N",
        "controller.dt" => "the control period in seconds, e.g. 0.001 for 1 kHz",
        "controller.solver.tolerance" => "a small positive residual tolerance, e.g. 1e-8",
        "task.weight" | "task.kp" | "task.kd" => {
            "weights and gains are non-negative; make a task less important with a smaller \
             weight or a lower priority level"
        }
        "limits.horizon" => "look-ahead time in seconds, typically 10–50 control periods",
        "limits.torque" => "a torque limit is a positive bound in N m, or [lower, upper]",
        "thermal.motor.c1" | "thermal.motor.c2" | "thermal.motor.r1" | "thermal.motor.r2"
        | "thermal.motor.re" | "thermal.motor.k" => {
            "take it from the motor data sheet: capacities in J/K, thermal resistances in K/W, \
             winding resistance in Ω, torque constant (times gear ratio) in N m/A; all are > 0"
        }
        "thermal.margin.threshold" => "the temperature margin in kelvin, e.g. 20.0",
        "task.integral.gain" | "task.integral.limit" => {
            "the integral gain (1/s³) and its clamp (m/s²) are non-negative, e.g. \
             `integral = { gain = 5.0, limit = 0.5 }`"
        }
        "task.disturbance.time_constant" => {
            "the estimate's filter time constant in seconds, > 0, e.g. 0.05 (tens of control periods)"
        }
        "task.disturbance.limit" => "the largest acceleration it may cancel, m/s², ≥ 0",
        "task.servo.gain" => "the fraction of the joint correction added, ≥ 0, e.g. 1.0",
        "task.servo.limit" => "the largest offset per joint in rad, ≥ 0, e.g. 0.2",
        "compensation.damping.gain" => "a joint damping in N m s/rad, e.g. 2.0",
        "compensation.friction.coulomb" | "compensation.friction.viscous" => {
            "friction coefficients are non-negative: Coulomb in N m, viscous in N m s/rad"
        }
        "compensation.friction.smoothing" => {
            "the velocity (rad/s) over which the Coulomb term changes sign, e.g. 0.01"
        }
        p if p.starts_with("contact.regularization") => {
            "regularisation weights are small non-negative numbers, e.g. 1e-4"
        }
        p if p.starts_with("limits.regularization") => {
            "regularisation weights are small non-negative numbers, e.g. 1e-6"
        }
        _ => return None,
    };
    Some(h.to_string())
}

/// `"a com"`, `"an orientation"`: the word with its indefinite article.
fn art(word: impl std::fmt::Display) -> String {
    let w = word.to_string();
    let article = if w.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    };
    format!("{article} {w}")
}

/// A placeholder name used when the real one is missing or invalid.
fn placeholder(span: Span) -> Spanned<String> {
    Spanned::new(String::new(), span)
}

/// True for `[A-Za-z_][A-Za-z0-9_-]*`.
fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
}

/// A required task/contact `name`.
fn name_key(cx: &mut Cx<'_>, t: &Tab<'_, '_>, example: &str) -> Option<Spanned<String>> {
    let Some(v) = t.get("name") else {
        t.missing(cx, "name", format!("add `name = \"{example}\"`"));
        return None;
    };
    let path = t.key_path("name");
    let s = string(cx, v, &path)?;
    if !is_identifier(&s.value) {
        cx.emit(
            Diagnostic::error(
                codes::BAD_NAME,
                s.span,
                format!("`{path}` \"{}\" is not a valid name", s.value),
            )
            .with_label("invalid name")
            .with_hint(
                "names start with a letter or `_` and contain only letters, digits, `_` and `-`",
            ),
        );
        return None;
    }
    Some(s)
}

/// The sub-table `key` of `parent`, or an empty table spanned at `parent` when absent.
fn sub<'a, 'i>(
    cx: &mut Cx<'_>,
    parent: &Tab<'a, 'i>,
    key: &str,
    path: &'static str,
    empty: &'a DeTable<'i>,
) -> Tab<'a, 'i> {
    parent
        .table(cx, key, path)
        .unwrap_or_else(|| Tab::new(empty, parent.span, path))
}

/// The whole spec.
pub(super) fn spec(cx: &mut Cx<'_>, top: &Tab<'_, '_>, path: &Path) -> Spec {
    let stack = top.get("stack").and_then(|v| string(cx, v, "stack"));
    let robot = robot(cx, top, path);
    let controller = controller(cx, top);
    let contacts: Vec<Contact> = top
        .tables(cx, "contact", "contact")
        .iter()
        .map(|t| contact(cx, t))
        .collect();
    let tasks: Vec<Task> = top
        .tables(cx, "task", "task")
        .iter()
        .map(|t| task(cx, t))
        .collect();
    let limits = limits(cx, top);
    let thermal = thermal(cx, top);
    let frames: Vec<FrameDef> = top
        .tables(cx, "frame", "frame")
        .iter()
        .map(|t| frame_def(cx, t))
        .collect();
    let walking = walking(cx, top);
    let compensation = compensation(cx, top);
    top.finish(cx);

    duplicates(
        cx,
        frames.iter().map(|f| &f.name),
        codes::DUPLICATE_FRAME,
        "frame",
    );
    if let Some(w) = &walking {
        check_walking(cx, w, &tasks, &contacts);
    }

    duplicates(
        cx,
        tasks.iter().map(|t| &t.name),
        codes::DUPLICATE_TASK,
        "task",
    );
    duplicates(
        cx,
        contacts.iter().map(|c| &c.name),
        codes::DUPLICATE_CONTACT,
        "contact",
    );
    contact_frames(cx, &contacts);

    if tasks.is_empty() {
        cx.emit(
            Diagnostic::warning(codes::NO_TASK, top.span, "the spec defines no task")
                .with_hint("add [[task]] tables, e.g. a `com` task and a `posture` task"),
        );
    }
    let contacts_malformed = top.get("contact").is_some() && contacts.is_empty();
    if robot.floating_base.value && !contacts_malformed && !contacts.iter().any(|c| c.active.value)
    {
        cx.emit(
            Diagnostic::warning(
                codes::NO_CONTACT,
                robot.floating_base.span,
                "floating-base robot without any active contact: nothing supports it",
            )
            .with_hint("add [[contact]] tables for the feet, or set `floating_base = false`"),
        );
    }
    if limits.horizon.value < controller.dt.value
        && (limits.position.value || limits.velocity.value)
    {
        cx.emit(
            Diagnostic::warning(
                codes::SHORT_HORIZON,
                limits.horizon.span,
                format!(
                    "`limits.horizon` ({} s) is shorter than the control period `controller.dt` ({} s)",
                    limits.horizon.value, controller.dt.value
                ),
            )
            .with_hint("use a horizon of several control periods, e.g. 10·dt"),
        );
    }

    let levels = levels::resolve(cx, stack.as_ref(), &tasks, thermal.as_ref());
    Spec {
        file: cx.file,
        path: path.to_path_buf(),
        robot,
        controller,
        contacts,
        tasks,
        stack,
        levels,
        limits,
        thermal,
        frames,
        walking,
        compensation,
    }
}

/// `[[frame]]`.
fn frame_def(cx: &mut Cx<'_>, t: &Tab<'_, '_>) -> FrameDef {
    let name = match t.get("name") {
        Some(v) => frame_name(cx, v, "frame.name"),
        None => {
            t.missing(
                cx,
                "name",
                "add `name = \"left_sole\"`, the new frame's name",
            );
            None
        }
    };
    let parent = match t.get("parent") {
        Some(v) => frame_name(cx, v, "frame.parent"),
        None => {
            t.missing(
                cx,
                "parent",
                "add `parent = \"left_ankle_roll_link\"`, the link the frame is fixed to",
            );
            None
        }
    };
    let triple = |cx: &mut Cx<'_>, key: &str, path: &str| match t.get(key) {
        Some(v) => numbers::<3>(cx, v, path, Check::Finite)
            .map(|x| Spanned::new(x, cx.vspan(v)))
            .unwrap_or(Spanned::new([0.0; 3], t.span)),
        None => Spanned::new([0.0; 3], t.span),
    };
    let position = triple(cx, "position", "frame.position");
    let rpy = triple(cx, "rpy", "frame.rpy");
    t.finish(cx);
    FrameDef {
        name: name.unwrap_or_else(|| placeholder(t.span)),
        parent: parent.unwrap_or_else(|| placeholder(t.span)),
        position,
        rpy,
        span: t.span,
    }
}

/// `[walking]`, if present.
fn walking(cx: &mut Cx<'_>, top: &Tab<'_, '_>) -> Option<Walking> {
    top.get("walking")?;
    let t = top.table(cx, "walking", "walking")?;
    let name = |cx: &mut Cx<'_>, t: &Tab<'_, '_>, key: &str, hint: &str| match t.get(key) {
        Some(v) => string(cx, v, &t.key_path(key)),
        None => {
            t.missing(cx, key, hint);
            None
        }
    };
    let com = name(
        cx,
        &t,
        "com",
        "add `com = \"com\"`, the CoM task the gait drives",
    );
    let torso = t.get("torso").and_then(|v| string(cx, v, "walking.torso"));
    let foot = |cx: &mut Cx<'_>, side: &str, path: &'static str| {
        let hint =
            format!("add `{side} = {{ contact = \"{side}_foot\", task = \"{side}_foot_pose\" }}`");
        let Some(f) = t.table(cx, side, path) else {
            if t.get(side).is_none() {
                t.missing(cx, side, hint);
            }
            return None;
        };
        let contact = name(
            cx,
            &f,
            "contact",
            "add `contact = \"...\"`, the foot's contact",
        );
        let task = name(
            cx,
            &f,
            "task",
            "add `task = \"...\"`, the foot's frame task",
        );
        f.finish(cx);
        Some(WalkingFoot {
            contact: contact?,
            task: task?,
        })
    };
    let left = foot(cx, "left", "walking.left");
    let right = foot(cx, "right", "walking.right");
    t.finish(cx);
    Some(Walking {
        com: com?,
        torso,
        left: left?,
        right: right?,
        span: t.span,
    })
}

/// `[walking]` names tasks and contacts of this spec that can play their roles: a `com` task,
/// an `orientation` torso, and per foot a sole contact and a `frame` task on the same frame.
fn check_walking(cx: &mut Cx<'_>, w: &Walking, tasks: &[Task], contacts: &[Contact]) {
    let bad = |cx: &mut Cx<'_>, at: &Spanned<String>, msg: String, hint: String| {
        cx.emit(
            Diagnostic::error(codes::BAD_WALKING, at.span, msg)
                .with_label("cannot play this role")
                .with_hint(hint),
        );
    };
    let task_of = |name: &Spanned<String>| tasks.iter().find(|t| t.name.value == name.value);
    let names = |kind: Option<TaskKind>| {
        let v: Vec<String> = tasks
            .iter()
            .filter(|t| kind.is_none_or(|k| t.kind.value == k))
            .map(|t| format!("`{}`", t.name.value))
            .collect();
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let role = |cx: &mut Cx<'_>, at: &Spanned<String>, kind: TaskKind, what: &str| match task_of(at)
    {
        None => {
            let all: Vec<String> = tasks.iter().map(|t| t.name.value.clone()).collect();
            let hint = match did_you_mean(&at.value, &all) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("`{kind}` tasks of this spec: {}", names(Some(kind))),
            };
            bad(
                cx,
                at,
                format!("[walking] {what}: no task is named \"{}\"", at.value),
                hint,
            )
        }
        Some(t) if t.kind.value != kind => bad(
            cx,
            at,
            format!(
                "[walking] {what}: task \"{}\" is {}, the role needs {}",
                at.value,
                art(t.kind.value),
                art(kind)
            ),
            format!("`{kind}` tasks of this spec: {}", names(Some(kind))),
        ),
        Some(_) => {}
    };
    role(cx, &w.com, TaskKind::Com, "`com`");
    if let Some(torso) = &w.torso {
        role(cx, torso, TaskKind::Orientation, "`torso`");
    }
    for (side, f) in [("left", &w.left), ("right", &w.right)] {
        role(cx, &f.task, TaskKind::Frame, &format!("`{side}.task`"));
        let Some(c) = contacts.iter().find(|c| c.name.value == f.contact.value) else {
            let all: Vec<String> = contacts
                .iter()
                .map(|c| format!("`{}`", c.name.value))
                .collect();
            bad(
                cx,
                &f.contact,
                format!(
                    "[walking] `{side}.contact`: no contact is named \"{}\"",
                    f.contact.value
                ),
                format!(
                    "contacts of this spec: {}",
                    if all.is_empty() {
                        "none".into()
                    } else {
                        all.join(", ")
                    }
                ),
            );
            continue;
        };
        if c.between.is_some() || c.model.value == ContactModel::Point {
            bad(
                cx,
                &f.contact,
                format!(
                    "[walking] `{side}.contact`: contact \"{}\" is not a sole (a {} contact)",
                    c.name.value,
                    if c.between.is_some() { "self" } else { "point" }
                ),
                "a walking foot is a `wrench_cone` or `four_forces` contact on the foot's sole"
                    .into(),
            );
            continue;
        }
        if let Some(t) = task_of(&f.task).filter(|t| t.kind.value == TaskKind::Frame) {
            let tf = t.frame.as_ref().map(|x| x.value.as_str()).unwrap_or("");
            if tf != c.frame.value {
                bad(
                    cx,
                    &f.task,
                    format!(
                        "[walking] `{side}`: task \"{}\" moves frame `{tf}` but contact \"{}\" acts at `{}`",
                        t.name.value, c.name.value, c.frame.value
                    ),
                    "the swing task must move the frame its contact acts at".into(),
                );
            }
        }
    }
    if w.left.contact.value == w.right.contact.value {
        bad(
            cx,
            &w.right.contact,
            "[walking]: `left` and `right` name the same contact".into(),
            "each foot needs its own contact".into(),
        );
    }
}

fn duplicates<'a>(
    cx: &mut Cx<'_>,
    names: impl Iterator<Item = &'a Spanned<String>>,
    code: &str,
    what: &str,
) {
    let mut seen: Vec<&Spanned<String>> = Vec::new();
    for n in names {
        if n.value.is_empty() {
            continue;
        }
        if let Some(first) = seen.iter().find(|s| s.value == n.value) {
            cx.emit(
                Diagnostic::error(
                    code,
                    n.span,
                    format!("duplicate {what} name \"{}\"", n.value),
                )
                .with_label("defined again here")
                .with_hint(format!("give each {what} a unique `name`"))
                .with_note(first.span, "first defined here"),
            );
        } else {
            seen.push(n);
        }
    }
}

fn contact_frames(cx: &mut Cx<'_>, contacts: &[Contact]) {
    let mut seen: Vec<&Contact> = Vec::new();
    for c in contacts {
        if c.frame.value.is_empty() {
            continue;
        }
        if let Some(first) = seen.iter().find(|s| s.frame.value == c.frame.value) {
            cx.emit(
                Diagnostic::error(
                    codes::DUPLICATE_CONTACT_FRAME,
                    c.frame.span,
                    format!(
                        "contacts \"{}\" and \"{}\" are both on frame `{}`",
                        first.name.value, c.name.value, c.frame.value
                    ),
                )
                .with_label("second contact on this frame")
                .with_hint(
                    "merge them into one contact (e.g. with `corners`), or use another frame",
                )
                .with_note(first.frame.span, "first contact on this frame"),
            );
        } else {
            seen.push(c);
        }
    }
}

fn robot(cx: &mut Cx<'_>, top: &Tab<'_, '_>, spec_path: &Path) -> Robot {
    let empty = DeTable::new();
    let present = top.get("robot").is_some();
    let t = sub(cx, top, "robot", "robot", &empty);
    if !present {
        top.missing(
            cx,
            "robot",
            "add a [robot] table with `urdf = \"path/to/robot.urdf\"` (relative to this file)",
        );
    }
    let urdf = match t.get("urdf") {
        Some(v) => string(cx, v, "robot.urdf").and_then(|s| {
            if s.value.trim().is_empty() {
                cx.emit(
                    Diagnostic::error(codes::BAD_NAME, s.span, "`robot.urdf` is empty")
                        .with_label("empty path")
                        .with_hint("give the URDF path relative to this spec file"),
                );
                None
            } else {
                Some(s)
            }
        }),
        None => {
            if present {
                t.missing(
                    cx,
                    "urdf",
                    "add `urdf = \"path/to/robot.urdf\"` (relative to this file)",
                );
            }
            None
        }
    };
    let urdf = urdf.unwrap_or_else(|| placeholder(t.span));
    let dir = spec_path.parent().unwrap_or(Path::new(""));
    let urdf_path = dir.join(&urdf.value);
    let floating_base = t.bool_or(cx, "floating_base", true);
    let controlled_joints = t
        .get("controlled_joints")
        .and_then(|v| globs(cx, v, "robot.controlled_joints"));
    t.finish(cx);
    Robot {
        urdf,
        urdf_path,
        floating_base,
        controlled_joints,
        span: t.span,
    }
}

fn controller(cx: &mut Cx<'_>, top: &Tab<'_, '_>) -> Controller {
    let empty = DeTable::new();
    let t = sub(cx, top, "controller", "controller", &empty);
    let formulation = t
        .keyword_opt(cx, "formulation")
        .unwrap_or(Spanned::new(Formulation::InverseDynamics, t.span));
    let dt = t.f64_or(cx, "dt", 0.001, Check::Positive);
    let empty2 = DeTable::new();
    let s = sub(cx, &t, "solver", "controller.solver", &empty2);
    let backend = s
        .keyword_opt(cx, "backend")
        .unwrap_or(Spanned::new(Backend::Auto, s.span));
    let max_iterations = s
        .u32_opt(cx, "max_iterations", 1)
        .unwrap_or(Spanned::new(100, s.span));
    let tolerance = s.f64_or(cx, "tolerance", 1e-8, Check::Positive);
    s.finish(cx);
    t.finish(cx);
    Controller {
        formulation,
        dt,
        solver: Solver {
            backend,
            max_iterations,
            tolerance,
        },
    }
}

fn between(cx: &mut Cx<'_>, v: &Val<'_>) -> Option<[Spanned<String>; 2]> {
    let path = "contact.between";
    let a = array(cx, v, path)?;
    if a.len() != 2 {
        let span = cx.vspan(v);
        cx.emit(
            Diagnostic::error(
                codes::BAD_LENGTH,
                span,
                format!("`{path}` must name exactly 2 links, found {}", a.len()),
            )
            .with_label("expected [\"link_a\", \"link_b\"]"),
        );
        return None;
    }
    let x = frame_name(cx, &a[0], path);
    let y = frame_name(cx, &a[1], path);
    let (x, y) = (x?, y?);
    if x.value == y.value {
        cx.emit(
            Diagnostic::error(
                codes::DEGENERATE,
                y.span,
                format!("`{path}` names link `{}` twice", x.value),
            )
            .with_label("same link")
            .with_hint("a self-contact is between two different links of the robot"),
        );
        return None;
    }
    Some([x, y])
}

fn corners(cx: &mut Cx<'_>, v: &Val<'_>) -> Option<Spanned<Vec<[f64; 3]>>> {
    let path = "contact.corners";
    let a = match v.get_ref() {
        DeValue::Array(a) => a,
        _ => {
            cx.wrong_type(v, path, "an array of [x, y, z] points");
            return None;
        }
    };
    let mut pts = Vec::new();
    let mut ok = true;
    for e in a.iter() {
        match numbers::<3>(cx, e, path, Check::Finite) {
            Some(p) => pts.push(p),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    let span = cx.vspan(v);
    if pts.len() < 3 {
        cx.emit(
            Diagnostic::error(
                codes::DEGENERATE,
                span,
                format!("`{path}` needs at least 3 points, found {}", pts.len()),
            )
            .with_label("too few corners")
            .with_hint("list the sole's corners, e.g. 4 points of a rectangle"),
        );
        return None;
    }
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let mut area: f64 = 0.0;
    for i in 1..pts.len() {
        for j in i + 1..pts.len() {
            let (u, w) = (sub(pts[i], pts[0]), sub(pts[j], pts[0]));
            let c = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            area = area.max((c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt());
        }
    }
    if area <= 1e-12 {
        cx.emit(
            Diagnostic::error(
                codes::DEGENERATE,
                span,
                format!("`{path}` are collinear: they enclose no area"),
            )
            .with_label("degenerate sole")
            .with_hint("a surface contact needs corners that span a polygon"),
        );
        return None;
    }
    Some(Spanned::new(pts, span))
}

/// A 3-vector or quaternion that must be non-zero; normalised with a warning if needed.
fn unit<const N: usize>(
    cx: &mut Cx<'_>,
    v: &Val<'_>,
    path: &str,
    what: &str,
) -> Option<Spanned<[f64; N]>> {
    let mut x = numbers::<N>(cx, v, path, Check::Finite)?;
    let span = cx.vspan(v);
    let norm = x.iter().map(|a| a * a).sum::<f64>().sqrt();
    if norm.is_nan() || norm <= 1e-9 || norm.is_infinite() {
        cx.emit(
            Diagnostic::error(
                codes::DEGENERATE,
                span,
                format!("`{path}` has zero length: it is not a {what}"),
            )
            .with_label("zero vector"),
        );
        return None;
    }
    if (norm - 1.0).abs() > 1e-6 {
        cx.emit(
            Diagnostic::warning(
                codes::NORMALISED,
                span,
                format!("`{path}` has length {norm:.6}; it is normalised to a unit {what}"),
            )
            .with_label("not unit length"),
        );
        for a in &mut x {
            *a /= norm;
        }
    }
    Some(Spanned::new(x, span))
}

fn contact(cx: &mut Cx<'_>, t: &Tab<'_, '_>) -> Contact {
    let name = name_key(cx, t, "left_foot");
    let between = t.get("between").and_then(|v| between(cx, v));
    let frame = match t.get("frame") {
        Some(v) => frame_name(cx, v, "contact.frame"),
        None => match &between {
            Some(b) => Some(b[0].clone()),
            None if t.get("between").is_some() => None,
            None => {
                t.missing(
                    cx,
                    "frame",
                    "add `frame = \"left_sole_link\"`, the frame where the contact acts",
                );
                None
            }
        },
    };
    let model = t
        .keyword_opt(cx, "model")
        .unwrap_or(Spanned::new(ContactModel::WrenchCone, t.span));
    let mu = t.f64_req(
        cx,
        "mu",
        Check::Positive,
        "add the friction coefficient, e.g. `mu = 0.5`",
    );
    if let Some(m) = &mu {
        if m.value > 2.0 {
            cx.emit(
                Diagnostic::warning(
                    codes::HIGH_FRICTION,
                    m.span,
                    format!(
                        "`contact.mu` = {} is unusually high for a real surface",
                        m.value
                    ),
                )
                .with_hint(
                    "rubber on floors is about 0.5–1.0; an optimistic mu lets the feet slip",
                ),
            );
        }
    }
    let cone = t
        .keyword_opt(cx, "cone")
        .unwrap_or(Spanned::new(Cone::Pyramid, t.span));
    let has_half = t.get("half_size").is_some();
    let has_corners = t.get("corners").is_some();
    let sole = if model.value == ContactModel::Point {
        t.reject(
            cx,
            "half_size",
            "by point contacts (they carry a force at one point)",
        );
        t.reject(
            cx,
            "corners",
            "by point contacts (they carry a force at one point)",
        );
        None
    } else {
        let half = t.get("half_size").and_then(|v| {
            numbers::<2>(cx, v, "contact.half_size", Check::Positive)
                .map(|h| Sole::HalfSize(Spanned::new(h, cx.vspan(v))))
        });
        let corners = t
            .get("corners")
            .and_then(|v| corners(cx, v))
            .map(Sole::Corners);
        if has_half && has_corners {
            let span = t.key_span(cx, "corners").unwrap_or(t.span);
            let first = t.key_span(cx, "half_size");
            cx.emit(
                Diagnostic::error(
                    codes::CONFLICT,
                    span,
                    "`contact.half_size` and `contact.corners` are both given",
                )
                .with_label("second sole geometry")
                .with_hint("give either `half_size = [dx, dy]` or `corners = [[x, y, z], ...]`")
                .with_note(first, "`half_size` given here"),
            );
        } else if !has_half && !has_corners {
            t.missing(
                cx,
                "half_size",
                format!(
                    "a {} contact needs its sole: add `half_size = [dx, dy]` (m) or \
                     `corners = [[x, y, z], ...]`",
                    model.value
                ),
            );
        }
        half.or(corners)
    };
    let fmin = t.f64_or(cx, "fmin", 0.0, Check::NonNeg);
    let fmax = t.f64_opt(cx, "fmax", Check::Positive);
    if let Some(fmax) = &fmax {
        if fmin.value > fmax.value {
            let explicit = t.get("fmin").is_some();
            cx.emit(
                Diagnostic::error(
                    codes::BAD_BOUNDS,
                    if explicit { fmin.span } else { fmax.span },
                    format!(
                        "`contact.fmin` ({} N) is greater than `contact.fmax` ({} N)",
                        fmin.value, fmax.value
                    ),
                )
                .with_label("lower bound above upper bound")
                .with_hint("the normal force must be able to satisfy fmin ≤ fz ≤ fmax")
                .with_note(explicit.then_some(fmax.span), "`fmax` given here"),
            );
        }
    }
    let normal = t
        .get("normal")
        .and_then(|v| unit::<3>(cx, v, "contact.normal", "direction"));
    let position = t.get("position").and_then(|v| {
        numbers::<3>(cx, v, "contact.position", Check::Finite).map(|p| Spanned::new(p, cx.vspan(v)))
    });
    let active = t.bool_or(cx, "active", true);
    let regularization = t
        .table(cx, "regularization", "contact.regularization")
        .map(|r| {
            let reg = ContactRegularization {
                tangential: r.f64_or(cx, "tangential", 0.0, Check::NonNeg),
                moment: r.f64_or(cx, "moment", 0.0, Check::NonNeg),
                yaw: r.f64_or(cx, "yaw", 0.0, Check::NonNeg),
                span: r.span,
            };
            r.finish(cx);
            reg
        });
    let damping = t.table(cx, "damping", "contact.damping").map(|r| {
        let d = ContactDamping {
            force: r.f64_or(cx, "force", 1.0e4, Check::Positive),
            moment: r.f64_or(cx, "moment", 1.0e2, Check::Positive),
            time_constant: r.f64_or(cx, "time_constant", 1.0, Check::Positive),
            span: r.span,
        };
        r.finish(cx);
        d
    });
    let line = t.table(cx, "line", "contact.line").map(|r| {
        let l = ContactLine {
            threshold: r.f64_or(cx, "threshold", 0.9, Check::Positive),
            release: r.f64_or(cx, "release", 0.5, Check::NonNeg),
            rate: r.f64_or(cx, "rate", 0.1, Check::Positive),
            weight: r.f64_or(cx, "weight", 10.0, Check::Positive),
            min_force: r.f64_or(cx, "min_force", 20.0, Check::Positive),
            span: r.span,
        };
        for (v, what) in [(&l.threshold, "threshold"), (&l.release, "release")] {
            if v.value > 1.0 {
                cx.emit(
                    Diagnostic::error(
                        codes::OUT_OF_RANGE,
                        v.span,
                        format!("`contact.line.{what}` = {} is not a fraction of the sole's half-size", v.value),
                    )
                    .with_label("above 1")
                    .with_hint("a fraction in (0, 1]: 0.9 enters a line contact when the CoP is within 10 % of the edge"),
                );
            }
        }
        if l.release.value > l.threshold.value {
            cx.emit(
                Diagnostic::error(
                    codes::BAD_BOUNDS,
                    l.release.span,
                    format!(
                        "`contact.line.release` ({}) is above `contact.line.threshold` ({})",
                        l.release.value, l.threshold.value
                    ),
                )
                .with_label("release above the threshold")
                .with_hint("the contact is flat again below `release`; it must not exceed `threshold`")
                .with_note(l.threshold.span, "`threshold` given here"),
            );
        }
        r.finish(cx);
        l
    });
    let approach = t.table(cx, "approach", "contact.approach").map(|r| {
        let a = ContactApproach {
            threshold: r.f64_or(cx, "threshold", 10.0, Check::Positive),
            speed: r.f64_or(cx, "speed", 0.05, Check::Positive),
            weight: r.f64_or(cx, "weight", 1.0, Check::Positive),
            span: r.span,
        };
        r.finish(cx);
        a
    });
    let relieve = t.table(cx, "relieve", "contact.relieve").map(|r| {
        let joints = match r.get("joints") {
            Some(v) => globs(cx, v, "contact.relieve.joints"),
            None => {
                r.missing(
                    cx,
                    "joints",
                    "add the joints the contact relieves, e.g. `joints = [\"leg_*_4_joint\"]`",
                );
                None
            }
        };
        let gain = r.f64_or(cx, "gain", 0.1, Check::NonNeg);
        if gain.value > 1.0 {
            cx.emit(
                Diagnostic::error(
                    codes::OUT_OF_RANGE,
                    gain.span,
                    format!("`contact.relieve.gain` = {} is not a scale in [0, 1]", gain.value),
                )
                .with_label("above 1")
                .with_hint("the servo gains are multiplied by this scale while the contact carries load, e.g. 0.1"),
            );
        }
        let x = ContactRelieve {
            joints,
            gain,
            force: r.f64_or(cx, "force", 20.0, Check::NonNeg),
            span: r.span,
        };
        r.finish(cx);
        x
    });
    t.finish(cx);
    Contact {
        name: name.unwrap_or_else(|| placeholder(t.span)),
        frame: frame.unwrap_or_else(|| placeholder(t.span)),
        model,
        mu: mu.unwrap_or(Spanned::new(1.0, t.span)),
        cone,
        sole,
        fmin,
        fmax,
        normal,
        between,
        position,
        active,
        regularization,
        damping,
        line,
        approach,
        relieve,
        span: t.span,
    }
}

/// A scalar or per-axis value of a task.
fn axis_values(
    cx: &mut Cx<'_>,
    t: &Tab<'_, '_>,
    key: &str,
    kind: Option<TaskKind>,
    check: Check,
) -> Option<Spanned<AxisValues>> {
    let v = t.get(key)?;
    let path = t.key_path(key);
    let span = cx.vspan(v);
    match v.get_ref() {
        DeValue::Integer(_) | DeValue::Float(_) => {
            number(cx, v, &path, check).map(|x| Spanned::new(AxisValues::Uniform(x), span))
        }
        DeValue::Array(a) => {
            if kind == Some(TaskKind::Posture) {
                cx.wrong_type(
                    v,
                    &path,
                    "a number (posture tasks take one value for all joints)",
                );
                return None;
            }
            if let Some(n) = kind.and_then(TaskKind::dim) {
                if a.len() != n {
                    let k = kind.map(|k| k.as_str()).unwrap_or("");
                    cx.emit(
                        Diagnostic::error(
                            codes::BAD_LENGTH,
                            span,
                            format!(
                                "`{path}` of {} task needs {n} values (one per axis), found {}",
                                art(k),
                                a.len()
                            ),
                        )
                        .with_label(format!("expected {n} numbers"))
                        .with_hint("give one number for all axes, or one per axis"),
                    );
                    return None;
                }
            }
            let mut out = Vec::new();
            let mut ok = true;
            for e in a.iter() {
                match number(cx, e, &path, check) {
                    Some(x) => out.push(x),
                    None => ok = false,
                }
            }
            (ok && !out.is_empty()).then(|| Spanned::new(AxisValues::PerAxis(out), span))
        }
        _ => {
            cx.wrong_type(v, &path, "a number or an array of numbers");
            None
        }
    }
}

fn mask(cx: &mut Cx<'_>, v: &Val<'_>, kind: Option<TaskKind>) -> Option<Spanned<Vec<bool>>> {
    let path = "task.mask";
    let span = cx.vspan(v);
    let none_selected = |cx: &mut Cx<'_>| {
        cx.emit(
            Diagnostic::error(codes::BAD_MASK, span, "`task.mask` selects no axis")
                .with_label("empty mask")
                .with_hint("select at least one axis, or remove the task"),
        );
    };
    match v.get_ref() {
        DeValue::String(s) => {
            let kind = kind?;
            let letters = kind.mask_letters();
            let mut m = vec![false; letters.len()];
            let base = string_content_start(cx.src, span, s);
            let mut pos = 0;
            for (off, c) in s.char_indices() {
                match letters[pos..].find(c) {
                    Some(i) => {
                        m[pos + i] = true;
                        pos += i + 1;
                    }
                    None => {
                        let at = match base {
                            Some(b) => cx.span(b + off..b + off + c.len_utf8()),
                            None => span,
                        };
                        let msg = if letters.contains(c) {
                            format!("`{path}` letters must follow the order `{letters}`, each at most once")
                        } else {
                            format!("`{c}` is not an axis of {} task", art(kind))
                        };
                        cx.emit(
                            Diagnostic::error(codes::BAD_MASK, at, msg)
                                .with_label("invalid axis letter")
                                .with_hint(format!(
                                    "{} mask is a subsequence of `{letters}`, e.g. \"{}\", or an array of {} booleans",
                                    art(kind),
                                    &letters[..letters.len().min(2)],
                                    letters.len()
                                )),
                        );
                        return None;
                    }
                }
            }
            if !m.iter().any(|&b| b) {
                none_selected(cx);
                return None;
            }
            Some(Spanned::new(m, span))
        }
        DeValue::Array(a) => {
            let mut m = Vec::new();
            for e in a.iter() {
                match e.get_ref() {
                    DeValue::Boolean(b) => m.push(*b),
                    _ => {
                        cx.wrong_type(e, path, "a boolean");
                        return None;
                    }
                }
            }
            let n = kind.and_then(TaskKind::dim)?;
            if m.len() != n {
                cx.emit(
                    Diagnostic::error(
                        codes::BAD_LENGTH,
                        span,
                        format!(
                            "`{path}` of {} task needs {n} booleans, found {}",
                            art(kind?),
                            m.len()
                        ),
                    )
                    .with_label(format!("expected {n} booleans")),
                );
                return None;
            }
            if !m.iter().any(|&b| b) {
                none_selected(cx);
                return None;
            }
            Some(Spanned::new(m, span))
        }
        _ => {
            cx.wrong_type(
                v,
                path,
                "an axis string like \"xyz\" or an array of booleans",
            );
            None
        }
    }
}

fn posture(cx: &mut Cx<'_>, v: &Val<'_>) -> Option<Spanned<Posture>> {
    let path = "task.reference.posture";
    let span = cx.vspan(v);
    match v.get_ref() {
        DeValue::String(s) => match s.as_ref() {
            "neutral" => Some(Spanned::new(Posture::Neutral, span)),
            "initial" => Some(Spanned::new(Posture::Initial, span)),
            other => {
                let hint = match did_you_mean(other, &["neutral", "initial"]) {
                    Some(b) => format!("did you mean \"{b}\"?"),
                    None => {
                        "use \"neutral\", \"initial\" or a table { \"joint_*\" = angle }".into()
                    }
                };
                cx.emit(
                    Diagnostic::error(
                        codes::UNKNOWN_VALUE,
                        span,
                        format!("`{path}` cannot be \"{other}\""),
                    )
                    .with_label("unknown posture")
                    .with_hint(hint),
                );
                None
            }
        },
        DeValue::Table(map) => {
            let mut out = Vec::new();
            let mut ok = true;
            for (k, val) in map.iter() {
                let kspan = cx.span(k.span());
                let g = glob(cx, k.get_ref(), kspan, path);
                let x = number(cx, val, path, Check::Finite);
                match (g, x) {
                    (Some(g), Some(x)) => out.push((g, Spanned::new(x, cx.vspan(val)))),
                    _ => ok = false,
                }
            }
            out.sort_by_key(|(g, _)| g.span().start);
            ok.then(|| Spanned::new(Posture::Joints(out), span))
        }
        _ => {
            cx.wrong_type(
                v,
                path,
                "\"neutral\", \"initial\" or a table of joint angles",
            );
            None
        }
    }
}

fn reference(cx: &mut Cx<'_>, t: &Tab<'_, '_>, kind: Option<TaskKind>) -> Reference {
    use TaskKind::*;
    let applies = |ks: &[TaskKind]| kind.is_none_or(|k| ks.contains(&k));
    let why = kind.map(|k| format!("by {k} tasks")).unwrap_or_default();
    let mut r = Reference::default();
    if applies(&[Com, Frame, Position, RelativePose]) {
        r.position = t.get("position").and_then(|v| {
            numbers::<3>(cx, v, "task.reference.position", Check::Finite)
                .map(|p| Spanned::new(p, cx.vspan(v)))
        });
    } else {
        t.reject(cx, "position", &why);
    }
    if applies(&[Frame, Orientation, RelativePose]) {
        let rpy = t.get("rpy").and_then(|v| {
            numbers::<3>(cx, v, "task.reference.rpy", Check::Finite)
                .map(|a| Spanned::new(crate::model::Orientation::Rpy(a), cx.vspan(v)))
        });
        let quat = t.get("quaternion_wxyz").and_then(|v| {
            unit::<4>(cx, v, "task.reference.quaternion_wxyz", "quaternion")
                .map(|q| q.map(crate::model::Orientation::Quaternion))
        });
        if t.get("rpy").is_some() && t.get("quaternion_wxyz").is_some() {
            let span = t.key_span(cx, "quaternion_wxyz").unwrap_or(t.span);
            let first = t.key_span(cx, "rpy");
            cx.emit(
                Diagnostic::error(
                    codes::CONFLICT,
                    span,
                    "`task.reference.rpy` and `task.reference.quaternion_wxyz` are both given",
                )
                .with_label("second orientation")
                .with_hint("give the orientation once, as `rpy` or as `quaternion_wxyz`")
                .with_note(first, "`rpy` given here"),
            );
        }
        r.orientation = rpy.or(quat);
    } else {
        t.reject(cx, "rpy", &why);
        t.reject(cx, "quaternion_wxyz", &why);
    }
    if applies(&[Posture]) {
        r.posture = t.get("posture").and_then(|v| posture(cx, v));
    } else {
        t.reject(cx, "posture", &why);
    }
    if applies(&[AngularMomentum]) {
        r.angular_momentum = t.get("angular_momentum").and_then(|v| {
            numbers::<3>(cx, v, "task.reference.angular_momentum", Check::Finite)
                .map(|p| Spanned::new(p, cx.vspan(v)))
        });
    } else {
        t.reject(cx, "angular_momentum", &why);
    }
    t.finish(cx);
    r
}

fn task(cx: &mut Cx<'_>, t: &Tab<'_, '_>) -> Task {
    let name = name_key(cx, t, "com");
    let kinds = TaskKind::VARIANTS
        .iter()
        .map(|(n, _)| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ");
    let kind = if t.get("kind").is_some() {
        t.keyword_opt::<TaskKind>(cx, "kind")
    } else {
        t.missing(cx, "kind", format!("add `kind = …`, one of {kinds}"));
        None
    };
    let k = kind.as_ref().map(|k| k.value);
    let why = k.map(|k| format!("by {k} tasks")).unwrap_or_default();

    let weight = axis_values(cx, t, "weight", k, Check::NonNeg);
    if let Some(w) = &weight {
        if w.values().iter().all(|&x| x == 0.0) {
            cx.emit(
                Diagnostic::warning(
                    codes::ZERO_WEIGHT,
                    w.span,
                    "task weight is zero: the task has no effect",
                )
                .with_hint("remove the task, or give it a positive weight"),
            );
        }
    }
    let weight = weight.unwrap_or(Spanned::new(AxisValues::Uniform(1.0), t.span));
    let kp = if t.get("kp").is_some() {
        axis_values(cx, t, "kp", k, Check::NonNeg)
    } else {
        t.missing(
            cx,
            "kp",
            "add a proportional gain, e.g. `kp = 100.0` (1/s²)",
        );
        None
    };
    let kd = if k == Some(TaskKind::AngularMomentum) {
        t.reject(
            cx,
            "kd",
            "by angular_momentum tasks (first order: only `kp`)",
        );
        None
    } else {
        axis_values(cx, t, "kd", k, Check::NonNeg)
    };
    let kp = kp.unwrap_or(Spanned::new(AxisValues::Uniform(0.0), t.span));
    let kd = kd.unwrap_or_else(|| {
        let crit = |x: f64| 2.0 * x.max(0.0).sqrt();
        let v = match &kp.value {
            AxisValues::Uniform(x) => AxisValues::Uniform(crit(*x)),
            AxisValues::PerAxis(xs) => AxisValues::PerAxis(xs.iter().map(|&x| crit(x)).collect()),
        };
        Spanned::new(v, kp.span)
    });

    let frame = if k.is_none_or(TaskKind::needs_frame) {
        match t.get("frame") {
            Some(v) => frame_name(cx, v, "task.frame"),
            None => {
                if let Some(k) = k {
                    t.missing(
                        cx,
                        "frame",
                        format!(
                            "{} task needs the controlled frame, e.g. `frame = \"torso_2_link\"`",
                            art(k)
                        ),
                    );
                }
                None
            }
        }
    } else {
        t.reject(cx, "frame", &why);
        None
    };
    let relative_to = if k.is_none_or(|k| k == TaskKind::RelativePose) {
        match t.get("relative_to") {
            Some(v) => frame_name(cx, v, "task.relative_to"),
            None => {
                if k.is_some() {
                    t.missing(
                        cx,
                        "relative_to",
                        "a relative_pose task needs the reference frame, e.g. `relative_to = \"gripper_left_base_link\"`",
                    );
                }
                None
            }
        }
    } else {
        t.reject(cx, "relative_to", &why);
        None
    };
    let joints = if k.is_none_or(|k| k == TaskKind::Posture) {
        t.get("joints").and_then(|v| globs(cx, v, "task.joints"))
    } else {
        t.reject(cx, "joints", &why);
        None
    };
    let mask = if k != Some(TaskKind::Posture) {
        t.get("mask").and_then(|v| mask(cx, v, k))
    } else {
        t.reject(cx, "mask", "by posture tasks (select joints with `joints`)");
        None
    };
    let empty = DeTable::new();
    let rt = match t.get("reference") {
        Some(v) if !matches!(v.get_ref(), DeValue::Table(_)) => {
            let example = match k {
                Some(TaskKind::Posture) => "reference.posture = \"neutral\"",
                Some(TaskKind::Orientation) => "reference.rpy = [0.0, 0.0, 0.0]",
                Some(TaskKind::AngularMomentum) => "reference.angular_momentum = [0.0, 0.0, 0.0]",
                _ => "reference.position = [0.0, 0.0, 0.9]",
            };
            let span = cx.vspan(v);
            cx.emit(
                Diagnostic::error(
                    codes::WRONG_TYPE,
                    span,
                    format!(
                        "`task.reference` must be a table, found {}",
                        super::type_name(v.get_ref())
                    ),
                )
                .with_label("expected a table")
                .with_hint(format!("name what the value is, e.g. `{example}`")),
            );
            Tab::new(&empty, t.span, "task.reference")
        }
        _ => sub(cx, t, "reference", "task.reference", &empty),
    };
    let reference = reference(cx, &rt, k);
    let priority = t.u32_opt(cx, "priority", 0);
    let integral = if k.is_none_or(|k| k == TaskKind::Com) {
        t.table(cx, "integral", "task.integral").map(|it| {
            let i = Integral {
                gain: it.f64_or(cx, "gain", 0.0, Check::NonNeg),
                limit: it.f64_or(cx, "limit", f64::INFINITY, Check::NonNeg),
                span: it.span,
            };
            if it.get("gain").is_none() {
                it.missing(
                    cx,
                    "gain",
                    "add the integral gain, e.g. `gain = 5.0` (1/s³)",
                );
            }
            it.finish(cx);
            i
        })
    } else {
        t.reject(
            cx,
            "integral",
            &format!("{why} (integral action is for com tasks)"),
        );
        None
    };
    let disturbance = if k.is_none_or(|k| k == TaskKind::Com) {
        t.table(cx, "disturbance", "task.disturbance").map(|it| {
            let d = Disturbance {
                time_constant: it.f64_or(cx, "time_constant", 0.05, Check::Positive),
                limit: it.f64_or(cx, "limit", f64::INFINITY, Check::NonNeg),
                span: it.span,
            };
            it.finish(cx);
            d
        })
    } else {
        t.reject(
            cx,
            "disturbance",
            &format!("{why} (the disturbance estimate is for com tasks)"),
        );
        None
    };
    let servo_kinds = [TaskKind::Frame, TaskKind::Position, TaskKind::Orientation];
    let servo = if k.is_none_or(|k| servo_kinds.contains(&k)) {
        t.table(cx, "servo", "task.servo").map(|it| {
            let s = ServoFeedback {
                gain: it.f64_or(cx, "gain", 1.0, Check::NonNeg),
                limit: it.f64_or(cx, "limit", 0.2, Check::NonNeg),
                span: it.span,
            };
            it.finish(cx);
            s
        })
    } else {
        t.reject(
            cx,
            "servo",
            &format!("{why} (servo feedback is for frame, position and orientation tasks)"),
        );
        None
    };
    t.finish(cx);
    Task {
        name: name.unwrap_or_else(|| placeholder(t.span)),
        kind: kind.unwrap_or(Spanned::new(TaskKind::Posture, t.span)),
        weight,
        kp,
        kd,
        frame,
        relative_to,
        joints,
        mask,
        reference,
        priority,
        integral,
        disturbance,
        servo,
        span: t.span,
    }
}

fn limits(cx: &mut Cx<'_>, top: &Tab<'_, '_>) -> Limits {
    let empty = DeTable::new();
    let t = sub(cx, top, "limits", "limits", &empty);
    let mut torque = Vec::new();
    if let Some(v) = t.get("torque") {
        let path = "limits.torque";
        match v.get_ref() {
            DeValue::Table(map) => {
                for (k, val) in map.iter() {
                    let kspan = cx.span(k.span());
                    let g = glob(cx, k.get_ref(), kspan, path);
                    let vspan = cx.vspan(val);
                    let bounds = match val.get_ref() {
                        DeValue::Integer(_) | DeValue::Float(_) => {
                            number(cx, val, path, Check::Positive).map(|x| (-x, x))
                        }
                        DeValue::Array(_) => {
                            numbers::<2>(cx, val, path, Check::Finite).and_then(|[lo, hi]| {
                                if lo > hi {
                                    cx.emit(
                                        Diagnostic::error(
                                            codes::BAD_BOUNDS,
                                            vspan,
                                            format!(
                                                "torque limit of `{}`: lower bound {lo} N m is above upper bound {hi} N m",
                                                k.get_ref()
                                            ),
                                        )
                                        .with_label("lower > upper")
                                        .with_hint("write [lower, upper] with lower ≤ upper"),
                                    );
                                    None
                                } else {
                                    Some((lo, hi))
                                }
                            })
                        }
                        _ => {
                            cx.wrong_type(val, path, "a number (N m) or [lower, upper]");
                            None
                        }
                    };
                    if let (Some(joints), Some((lower, upper))) = (g, bounds) {
                        torque.push(TorqueLimit {
                            joints,
                            lower,
                            upper,
                            span: vspan,
                        });
                    }
                }
                torque.sort_by_key(|l: &TorqueLimit| l.joints.span().start);
            }
            _ => cx.wrong_type(
                v,
                path,
                "a table of joint patterns to N m, e.g. { \"leg_*\" = 100.0 }",
            ),
        }
    }
    let position = t.bool_or(cx, "position", true);
    let velocity = t.bool_or(cx, "velocity", true);
    let horizon = t.f64_or(cx, "horizon", 0.05, Check::Positive);
    let empty2 = DeTable::new();
    let r = sub(cx, &t, "regularization", "limits.regularization", &empty2);
    let regularization = Regularization {
        acceleration: r.f64_or(cx, "acceleration", 1e-6, Check::NonNeg),
        torque: r.f64_or(cx, "torque", 1e-8, Check::NonNeg),
        wrench: r.f64_or(cx, "wrench", 1e-8, Check::NonNeg),
    };
    r.finish(cx);
    t.finish(cx);
    Limits {
        torque,
        position,
        velocity,
        horizon,
        regularization,
        span: t.span,
    }
}

fn motor(cx: &mut Cx<'_>, t: &Tab<'_, '_>, default_t_air: Option<&Spanned<f64>>) -> Motor {
    let joints = match t.get("joints") {
        Some(v) => globs(cx, v, "thermal.motor.joints"),
        None => {
            t.missing(
                cx,
                "joints",
                "add the joints this motor drives, e.g. `joints = [\"leg_*_4_joint\"]`",
            );
            None
        }
    };
    let source = t.str_opt(cx, "source");
    if source.as_ref().is_none_or(|s| s.value.trim().is_empty()) {
        cx.emit(
            Diagnostic::warning(
                codes::NO_SOURCE,
                source.as_ref().map(|s| s.span).unwrap_or(t.span),
                "thermal motor data without a `source`",
            )
            .with_hint("cite the data sheet the numbers come from, e.g. `source = \"Maxon EC 45 flat 70 W, datasheet 2023\"`"),
        );
    }
    let sheet = "take it from the motor data sheet";
    let t_max = t.f64_req(
        cx,
        "t_max",
        Check::Finite,
        "add the maximum winding temperature, e.g. `t_max = 125.0` (°C)",
    );
    let t_air = t.f64_opt(cx, "t_air", Check::Finite).or_else(|| {
        if t.get("t_air").is_none() {
            match default_t_air {
                Some(d) => Some(d.clone()),
                None => {
                    t.missing(
                        cx,
                        "t_air",
                        "add the ambient temperature, e.g. `t_air = 25.0` (°C), here or in [thermal]",
                    );
                    None
                }
            }
        } else {
            None
        }
    });
    let c1 = t.f64_req(
        cx,
        "c1",
        Check::Positive,
        &format!("add `c1` (core heat capacity, J/K): {sheet}"),
    );
    let c2 = t.f64_req(
        cx,
        "c2",
        Check::Positive,
        &format!("add `c2` (housing heat capacity, J/K): {sheet}"),
    );
    let r1 = t.f64_req(
        cx,
        "r1",
        Check::Positive,
        &format!("add `r1` (winding-to-housing resistance, K/W): {sheet}"),
    );
    let r2 = t.f64_req(
        cx,
        "r2",
        Check::Positive,
        &format!("add `r2` (housing-to-air resistance, K/W): {sheet}"),
    );
    let re = t.f64_req(
        cx,
        "re",
        Check::Positive,
        &format!("add `re` (winding resistance, Ω): {sheet}"),
    );
    let k = t.f64_req(
        cx,
        "k",
        Check::Positive,
        &format!("add `k` (joint-side torque constant, N m/A): {sheet}"),
    );
    if let (Some(hi), Some(lo)) = (&t_max, &t_air) {
        if hi.value <= lo.value {
            cx.emit(
                Diagnostic::error(
                    codes::THERMAL_TEMPERATURES,
                    hi.span,
                    format!(
                        "`thermal.motor.t_max` ({} °C) must be above the ambient `t_air` ({} °C)",
                        hi.value, lo.value
                    ),
                )
                .with_label("not above ambient")
                .with_hint("with t_max ≤ t_air the motor could carry no continuous torque")
                .with_note(lo.span, "`t_air` given here"),
            );
        }
    }
    t.finish(cx);
    let z = |x: Option<Spanned<f64>>| x.unwrap_or(Spanned::new(1.0, t.span));
    Motor {
        joints: joints.unwrap_or_default(),
        source,
        t_max: t_max.unwrap_or(Spanned::new(1.0, t.span)),
        t_air: t_air.unwrap_or(Spanned::new(0.0, t.span)),
        c1: z(c1),
        c2: z(c2),
        r1: z(r1),
        r2: z(r2),
        re: z(re),
        k: z(k),
        span: t.span,
    }
}

fn load_term(cx: &mut Cx<'_>, t: &Tab<'_, '_>) -> LoadTermSpec {
    let weight = t.f64_or(cx, "weight", 1.0, Check::NonNeg);
    let priority = t.u32_opt(cx, "priority", 0);
    t.finish(cx);
    LoadTermSpec {
        weight,
        priority,
        span: t.span,
    }
}

fn thermal(cx: &mut Cx<'_>, top: &Tab<'_, '_>) -> Option<Thermal> {
    let t = top.table(cx, "thermal", "thermal")?;
    let t_air = t.f64_opt(cx, "t_air", Check::Finite);
    let motors: Vec<Motor> = t
        .tables(cx, "motor", "thermal.motor")
        .iter()
        .map(|m| motor(cx, m, t_air.as_ref()))
        .collect();
    let minimax = t
        .table(cx, "minimax", "thermal.minimax")
        .map(|m| load_term(cx, &m));
    let weighted = t
        .table(cx, "weighted", "thermal.weighted")
        .map(|m| load_term(cx, &m));
    let margin = t.table(cx, "margin", "thermal.margin").and_then(|m| {
        let threshold = m.f64_req(
            cx,
            "threshold",
            Check::Positive,
            "add the margin (K) below which weights grow, e.g. `threshold = 20.0`",
        );
        let max_scale = m.f64_req(
            cx,
            "max_scale",
            Check::Finite,
            "add the weight multiplier at zero margin, e.g. `max_scale = 10.0`",
        );
        if let Some(s) = &max_scale {
            if s.value < 1.0 {
                let shown = cx.text(s.span).to_string();
                cx.emit(
                    Diagnostic::error(
                        codes::OUT_OF_RANGE,
                        s.span,
                        format!("`thermal.margin.max_scale` must be at least 1, got `{shown}`"),
                    )
                    .with_label("below 1")
                    .with_hint("the weights grow as the margin shrinks: use a multiplier ≥ 1"),
                );
            }
        }
        m.finish(cx);
        Some(MarginWeight {
            threshold: threshold?,
            max_scale: max_scale?,
        })
    });
    if motors.is_empty() {
        for term in [&minimax, &weighted].into_iter().flatten() {
            cx.emit(
                Diagnostic::error(
                    codes::THERMAL_NO_MOTORS,
                    term.span,
                    "a thermal load term needs motor data, but there is no [[thermal.motor]]",
                )
                .with_label("no motor data")
                .with_hint("add [[thermal.motor]] tables with the data-sheet parameters"),
            );
        }
    }
    let mut seen: Vec<&crate::glob::Glob> = Vec::new();
    for g in motors.iter().flat_map(|m| m.joints.iter()) {
        if let Some(first) = seen.iter().find(|s| s.as_str() == g.as_str()) {
            cx.emit(
                Diagnostic::error(
                    codes::DUPLICATE_PATTERN,
                    g.span(),
                    format!("joint pattern \"{}\" has thermal data twice", g.as_str()),
                )
                .with_label("given again")
                .with_hint("each joint takes the data of one motor")
                .with_note(first.span(), "first given here"),
            );
        } else {
            seen.push(g);
        }
    }
    t.finish(cx);
    Some(Thermal {
        motors,
        minimax,
        weighted,
        margin,
        span: t.span,
    })
}

/// `[compensation]`: damping and known friction added to the QP's torques.
fn compensation(cx: &mut Cx<'_>, top: &Tab<'_, '_>) -> Option<Compensation> {
    let t = top.table(cx, "compensation", "compensation")?;
    let damping = t.table(cx, "damping", "compensation.damping").map(|d| {
        let gain = d.f64_req(
            cx,
            "gain",
            Check::NonNeg,
            "add the damping, e.g. `gain = 2.0` (N m s/rad)",
        );
        let joints = d
            .get("joints")
            .and_then(|v| globs(cx, v, "compensation.damping.joints"));
        d.finish(cx);
        Damping {
            gain: gain.unwrap_or(Spanned::new(0.0, d.span)),
            joints,
            span: d.span,
        }
    });
    let friction = t
        .tables(cx, "friction", "compensation.friction")
        .iter()
        .map(|f| {
            let joints = match f.get("joints") {
                Some(v) => globs(cx, v, "compensation.friction.joints").unwrap_or_default(),
                None => {
                    f.missing(
                        cx,
                        "joints",
                        "add the joints it describes, e.g. `joints = [\"leg_*\"]`",
                    );
                    Vec::new()
                }
            };
            let e = Friction {
                joints,
                coulomb: f.f64_or(cx, "coulomb", 0.0, Check::NonNeg),
                viscous: f.f64_or(cx, "viscous", 0.0, Check::NonNeg),
                smoothing: f.f64_or(cx, "smoothing", 0.01, Check::Positive),
                span: f.span,
            };
            f.finish(cx);
            e
        })
        .collect();
    t.finish(cx);
    Some(Compensation {
        damping,
        friction,
        span: t.span,
    })
}
