//! Spec + URDF → [`Program`]: every name resolved once, limits and solver settled, the QP layout
//! decided. URDF-level findings use the codes of [`crate::codes`].

#[path = "position.rs"]
mod position;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::codes;
use crate::layout::{self, LayoutInput, LoadRows};
use crate::resolve::Resolver;
use crate::sole;
use wbc_program::model::{Frame, Model, Root};
use wbc_program::motor::MotorThermal;
use wbc_program::program::{
    self as prog, Backend, CompensationProgram, ContactModel, ContactProgram, JointMotor,
    LevelProgram, LimitsProgram, LoadTermProgram, MarginProgram, Program, SolverSettings, TaskKind,
    TaskProgram, ThermalProgram, PROGRAM_VERSION,
};
use wbc_program::spatial::{Se3, M3, V3};
use wbc_spec::{
    Contact, Diagnostic, Diagnostics, LoadTerm, Orientation, Posture, Sole, SourceMap, Span, Spec,
    Task,
};

/// A compiled program with its warnings, or every diagnostic (errors and warnings).
pub type CompileResult = Result<(Program, Diagnostics), Diagnostics>;

/// Models already read, keyed by URDF path and root; lets many specs share one URDF parse.
#[derive(Default)]
pub struct UrdfCache {
    models: HashMap<(PathBuf, bool), Result<Model, String>>,
}

impl UrdfCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The model of `path` with `root`, read on first use.
    pub fn get(&mut self, path: &Path, root: Root) -> Result<Model, String> {
        self.models
            .entry((path.to_path_buf(), root == Root::FreeFlyer))
            .or_insert_with(|| crate::urdf::load_model(path, root).map_err(|e| e.to_string()))
            .clone()
    }
}

/// Compiles a checked spec against the URDF it names (path relative to the spec file).
pub fn compile(spec: &Spec, sources: &mut SourceMap) -> CompileResult {
    compile_cached(spec, sources, &mut UrdfCache::new())
}

/// Reads, checks and compiles the spec at `path`; the result holds the spec's warnings too.
pub fn compile_file(path: impl AsRef<Path>, sources: &mut SourceMap) -> CompileResult {
    merge(
        wbc_spec::load(path, sources),
        sources,
        &mut UrdfCache::new(),
    )
}

/// Checks and compiles spec text shown as `file_name` (URDF relative to it), reusing `cache`.
pub fn compile_source(
    text: &str,
    file_name: &str,
    sources: &mut SourceMap,
    cache: &mut UrdfCache,
) -> CompileResult {
    merge(
        wbc_spec::parse_str(text, file_name, sources),
        sources,
        cache,
    )
}

fn merge(
    loaded: wbc_spec::LoadResult,
    sources: &mut SourceMap,
    cache: &mut UrdfCache,
) -> CompileResult {
    let (spec, mut warnings) = loaded?;
    let r = compile_cached(&spec, sources, cache);
    let mut out = match r {
        Ok((p, w)) => {
            warnings.append(w);
            Ok((p, warnings))
        }
        Err(e) => {
            warnings.append(e);
            Err(warnings)
        }
    };
    match &mut out {
        Ok((_, d)) | Err(d) => d.sort(),
    }
    out
}

/// [`compile`] with a shared [`UrdfCache`].
pub fn compile_cached(
    spec: &Spec,
    sources: &mut SourceMap,
    cache: &mut UrdfCache,
) -> CompileResult {
    let root = if spec.robot.floating_base.value {
        Root::FreeFlyer
    } else {
        Root::Fixed
    };
    let mut model = match cache.get(&spec.robot.urdf_path, root) {
        Ok(m) => m,
        Err(e) => {
            let mut d = Diagnostics::new();
            d.push(
                Diagnostic::error(
                    codes::URDF,
                    spec.robot.urdf.span,
                    format!("cannot load the robot model: {e}"),
                )
                .with_label("this URDF")
                .with_hint(format!(
                    "`urdf` is resolved relative to the spec file, here to `{}`",
                    spec.robot.urdf_path.display()
                )),
            );
            return Err(d);
        }
    };
    add_frames(&mut model, spec)?;
    let mut c = Compiler {
        r: Resolver::new(&model),
        spec,
        sources,
        synthetic: Vec::new(),
    };
    let built = c.build();
    let Compiler { r, synthetic, .. } = c;
    let mut diags = r.diags;
    let built = match built {
        Some(b) if !diags.has_errors() => b,
        _ => {
            diags.sort();
            return Err(diags);
        }
    };
    model.frames.extend(synthetic);
    let loads = layout_loads(built.thermal.as_ref(), built.levels.len());
    let layout = layout::build(&LayoutInput {
        model: &model,
        controlled: &built.controlled,
        contacts: &built.contacts,
        tasks: &built.tasks,
        levels: &built.levels,
        loads: &loads,
        joint_limits: built.limits.position || built.limits.velocity,
    });
    let budgets = layout::budget(&layout);
    for (i, b) in budgets.iter().enumerate() {
        // The lowest level may be over-determined (a posture regulariser is); it only warns
        // when nothing is left for it at all. Levels of joint-load terms alone below it still
        // have the internal wrench.
        let starves = budgets[i + 1..].iter().any(|x| x.task_rows > 0);
        if b.over() && (starves || b.left <= 0) {
            let span = spec.levels.get(i).map(|l| l.span);
            diags.push(
                Diagnostic::warning(
                    codes::DOF_BUDGET,
                    span,
                    format!(
                        "priority level {i} asks {} rows but only {} DoF are left ({}, {} rows in higher levels)",
                        b.rows,
                        b.left.max(0),
                        if b.rows > b.task_rows {
                            "accelerations and internal wrench the hard equalities leave"
                        } else {
                            "accelerations the contacts leave"
                        },
                        budgets[..i].iter().map(|x| x.rows).sum::<usize>()
                    ),
                )
                .with_label("over its DoF budget")
                .with_hint(if starves {
                    "the levels below get no DoF: mask axes, or move tasks to a lower level or into one weighted level"
                } else {
                    "this level has no effect: move its tasks up or free DoF in higher levels"
                }),
            );
        }
    }
    let program = Program {
        version: PROGRAM_VERSION,
        model,
        dt: spec.controller.dt.value,
        formulation: match spec.controller.formulation.value {
            wbc_spec::Formulation::InverseDynamics => prog::Formulation::InverseDynamics,
            wbc_spec::Formulation::Nullspace => prog::Formulation::Nullspace,
            wbc_spec::Formulation::Position => prog::Formulation::Position,
        },
        solver: built.solver,
        controlled: built.controlled,
        contacts: built.contacts,
        tasks: built.tasks,
        levels: built.levels,
        limits: built.limits,
        layout,
        thermal: built.thermal,
        walking: walking(spec),
        compensation: built.compensation,
    };
    // The program at rest: exact checks that it can stand still at its initial posture.
    let rest = crate::rest::check(spec, &program, limits_span(spec, sources));
    let failed = rest.has_errors();
    diags.append(rest);
    diags.sort();
    if failed {
        return Err(diags);
    }
    Ok((program, diags))
}

/// Adds the spec's `[[frame]]`s to the model, in file order (a frame may hang from an earlier
/// one). Unknown parents and names that the URDF already has are errors.
fn add_frames(model: &mut Model, spec: &Spec) -> Result<(), Diagnostics> {
    let mut diags = Diagnostics::new();
    for f in &spec.frames {
        if model.frame_index(&f.name.value).is_some() {
            diags.push(
                Diagnostic::error(
                    codes::FRAME_EXISTS,
                    f.name.span,
                    format!(
                        "[[frame]] `{}` is already a frame of the URDF",
                        f.name.value
                    ),
                )
                .with_label("name taken")
                .with_hint("give the new frame another name, or use the URDF's link directly"),
            );
            continue;
        }
        let Some(parent) = model.frame_index(&f.parent.value) else {
            let names: Vec<String> = model.frames.iter().map(|x| x.name.clone()).collect();
            let hint = match wbc_spec::did_you_mean(&f.parent.value, &names) {
                Some(s) => format!("did you mean `{s}`?"),
                None => "`parent` is a URDF link or an earlier [[frame]]".to_string(),
            };
            diags.push(
                Diagnostic::error(
                    codes::UNKNOWN_FRAME,
                    f.parent.span,
                    format!(
                        "[[frame]] `{}`: `{}` is not a link of the URDF",
                        f.name.value, f.parent.value
                    ),
                )
                .with_label("unknown frame")
                .with_hint(hint),
            );
            continue;
        };
        let p = &model.frames[parent];
        let offset = Se3::from_rpy_xyz(f.rpy.value, f.position.value);
        let frame = Frame {
            name: f.name.value.clone(),
            body: p.body,
            placement: p.placement.compose(&offset),
        };
        model.frames.push(frame);
    }
    if diags.has_errors() {
        Err(diags)
    } else {
        Ok(())
    }
}

/// `[walking]` as indices (the spec layer has checked every name and role).
fn walking(spec: &Spec) -> Option<prog::WalkingProgram> {
    let w = spec.walking.as_ref()?;
    let task = |n: &wbc_spec::Spanned<String>| spec.task_index(&n.value);
    let contact =
        |n: &wbc_spec::Spanned<String>| spec.contacts.iter().position(|c| c.name.value == n.value);
    let foot = |f: &wbc_spec::WalkingFoot| {
        Some(prog::WalkingFoot {
            contact: contact(&f.contact)?,
            task: task(&f.task)?,
        })
    };
    Some(prog::WalkingProgram {
        com: task(&w.com)?,
        torso: match &w.torso {
            Some(t) => Some(task(t)?),
            None => None,
        },
        feet: [foot(&w.left)?, foot(&w.right)?],
    })
}

/// Where to point a diagnostic about limits: `[limits]` if written, else `[robot]`.
pub fn limits_span(spec: &Spec, sources: &SourceMap) -> Span {
    let s = spec.limits.span;
    if sources.snippet(s).trim_start().starts_with("[limits") {
        s
    } else {
        spec.robot.span
    }
}

struct Built {
    controlled: Vec<usize>,
    contacts: Vec<ContactProgram>,
    tasks: Vec<TaskProgram>,
    levels: Vec<LevelProgram>,
    limits: LimitsProgram,
    solver: SolverSettings,
    thermal: Option<ThermalProgram>,
    compensation: Option<CompensationProgram>,
}

/// The layout's load rows per level, from the program's thermal terms (minimax first).
fn layout_loads(thermal: Option<&ThermalProgram>, levels: usize) -> Vec<Vec<LoadRows>> {
    (0..levels)
        .map(|li| {
            thermal
                .into_iter()
                .flat_map(|th| {
                    th.terms_in_level(li).map(|(kind, _)| LoadRows {
                        minimax: kind == prog::LoadKind::Minimax,
                        joints: th.load_joints.clone(),
                    })
                })
                .collect()
        })
        .collect()
}

struct Compiler<'a, 'm> {
    r: Resolver<'m>,
    spec: &'a Spec,
    sources: &'a SourceMap,
    /// Frames added for wrench-cone soles not centred on their frame.
    synthetic: Vec<Frame>,
}

fn v3(a: [f64; 3]) -> V3 {
    V3::new(a[0], a[1], a[2])
}

impl Compiler<'_, '_> {
    fn build(&mut self) -> Option<Built> {
        let spec = self.spec;
        let nj = self.r.model.nj();
        let controlled = match &spec.robot.controlled_joints {
            Some(globs) => self.r.globs(globs, "controlled_joints"),
            None => (0..nj).collect(),
        };
        let contacts: Vec<Option<ContactProgram>> =
            spec.contacts.iter().map(|c| self.contact(c)).collect();
        let tasks: Vec<Option<TaskProgram>> = spec
            .tasks
            .iter()
            .map(|t| self.task(t, &controlled))
            .collect();
        let limits = self.limits(&controlled);
        let thermal = self.thermal(&controlled);
        let compensation = self.compensation();
        let solver = self.solver();
        self.runtime_contract(&controlled);
        self.position_checks();
        let levels = spec
            .levels
            .iter()
            .map(|l| LevelProgram {
                tasks: l.tasks.clone(),
            })
            .collect();
        Some(Built {
            controlled,
            contacts: contacts.into_iter().collect::<Option<Vec<_>>>()?,
            tasks: tasks.into_iter().collect::<Option<Vec<_>>>()?,
            levels,
            limits,
            solver,
            thermal,
            compensation,
        })
    }

    /// What the runtime's `Controller::new` refuses, refused here first with the key to change.
    fn runtime_contract(&mut self, controlled: &[usize]) {
        let spec = self.spec;
        let nj = self.r.model.nj();
        if let Some(globs) = &spec.robot.controlled_joints {
            if controlled.len() < nj && !controlled.is_empty() {
                let names = self.r.joint_names();
                let locked: Vec<&str> = (0..nj)
                    .filter(|k| controlled.binary_search(k).is_err())
                    .map(|k| names[k])
                    .collect();
                let listed: Vec<String> = locked.iter().take(3).map(|n| format!("`{n}`")).collect();
                let more = if locked.len() > 3 {
                    format!(" and {} more", locked.len() - 3)
                } else {
                    String::new()
                };
                let (first, last) = (globs[0].span(), globs[globs.len() - 1].span());
                self.r.diags.push(
                    Diagnostic::error(
                        codes::LOCKED_JOINTS,
                        Span::new(first.file, first.start..last.end),
                        format!(
                            "`controlled_joints` leaves {} of the {nj} joints locked ({}{more}); the runtime executes only programs that control every joint",
                            locked.len(),
                            listed.join(", ")
                        ),
                    )
                    .with_label("not every joint")
                    .with_hint("remove `controlled_joints` (all joints), or list patterns that match every joint"),
                );
            }
        }
        if spec.levels.is_empty() {
            self.r.diags.push(
                Diagnostic::error(
                    codes::NO_LEVEL,
                    spec.robot.span,
                    "the spec defines no task and no load term: the controller's tick would have no level to solve",
                )
                .with_label("nothing to control")
                .with_hint("add a `[[task]]` (e.g. a posture task with `joints = [\"*\"]`)"),
            );
        }
        if spec.controller.formulation.value != wbc_spec::Formulation::Nullspace {
            return;
        }
        let formulation = spec.controller.formulation.span;
        if let Some(th) = &spec.thermal {
            let placed: Vec<LoadTerm> = spec
                .levels
                .iter()
                .flat_map(|l| l.loads.iter().map(|&(t, _)| t))
                .collect();
            for term in [LoadTerm::Minimax, LoadTerm::Weighted] {
                let Some(t) = th.load_term(term).filter(|_| placed.contains(&term)) else {
                    continue;
                };
                self.r.diags.push(
                    Diagnostic::error(
                        codes::NULLSPACE_LOAD_TERM,
                        t.span,
                        format!(
                            "the joint-load term `{}` is a QP term, which the nullspace formulation does not solve",
                            term
                        ),
                    )
                    .with_label("needs the QP")
                    .with_hint("use `formulation = \"inverse_dynamics\"`, or remove the load term (motor data alone is fine)")
                    .with_note(formulation, "nullspace formulation chosen here"),
                );
            }
        }
        for c in &spec.contacts {
            if let Some(r) = &c.regularization {
                self.r.diags.push(
                    Diagnostic::error(
                        codes::NULLSPACE_CONTACT_REGULARIZATION,
                        r.span,
                        format!(
                            "contact \"{}\": a wrench regularisation, which the nullspace formulation's minimum-norm wrench split does not take",
                            c.name.value
                        ),
                    )
                    .with_label("needs the QP")
                    .with_hint("use `formulation = \"inverse_dynamics\"`, or remove `regularization`")
                    .with_note(formulation, "nullspace formulation chosen here"),
                );
            }
            if let Some([a, b]) = &c.between {
                self.r.diags.push(
                    Diagnostic::error(
                        codes::NULLSPACE_SELF_CONTACT,
                        Span::new(a.span.file, a.span.start..b.span.end),
                        format!(
                            "contact \"{}\": a self-contact (`between`), which the nullspace formulation does not support",
                            c.name.value
                        ),
                    )
                    .with_label("self-contact")
                    .with_hint("use `formulation = \"inverse_dynamics\"`, or remove `between`")
                    .with_note(formulation, "nullspace formulation chosen here"),
                );
            }
        }
    }

    fn warn_immobile(&mut self, frame: usize, span: Span, what: &str) {
        let model = self.r.model;
        if model.root == Root::Fixed && model.frames.get(frame).is_some_and(|f| f.body == 0) {
            self.r.diags.push(
                Diagnostic::warning(
                    codes::IMMOBILE_FRAME,
                    span,
                    format!("{what}: frame `{}` is fixed to the world (no joint moves it)", model.frames[frame].name),
                )
                .with_label("never moves")
                .with_hint("its Jacobian is zero: pick a frame below a joint, or set `floating_base = true`"),
            );
        }
    }

    /// A synthetic frame on `frame`'s body, `frame` translated by `offset` (in its axes), for
    /// contact `contact`; returns its index (after the model's frames).
    fn offset_frame(&mut self, frame: usize, offset: V3, contact: &str) -> usize {
        let n = self.r.model.frames.len();
        let base = if frame < n {
            &self.r.model.frames[frame]
        } else {
            &self.synthetic[frame - n]
        };
        let name = format!("{}@contact:{}", base.name, contact);
        let placement = base.placement.compose(&Se3::new(M3::identity(), offset));
        let body = base.body;
        self.synthetic.push(Frame {
            name,
            body,
            placement,
        });
        n + self.synthetic.len() - 1
    }

    fn contact(&mut self, c: &Contact) -> Option<ContactProgram> {
        let what = format!("contact \"{}\"", c.name.value);
        let frame = self.r.frame(&c.frame, &what);
        let mut other = None;
        let mut ok = frame.is_some();
        if let Some([a, b]) = &c.between {
            let fa = if a.span == c.frame.span && a.value == c.frame.value {
                frame
            } else {
                self.r.frame(a, &what)
            };
            let fb = self.r.frame(b, &what);
            ok &= fa.is_some() && fb.is_some();
            if let (Some(f), Some(fa), Some(fb)) = (frame, fa, fb) {
                let body = |i: usize| self.r.model.frames[i].body;
                let name = |i: usize| self.r.model.bodies[body(i)].name.clone();
                if body(fa) == body(fb) {
                    ok = false;
                    self.r.diags.push(
                        Diagnostic::error(
                            codes::BAD_SELF_CONTACT,
                            b.span,
                            format!(
                                "{what}: `{}` and `{}` are rigidly attached (both on body `{}` once fixed joints are merged)",
                                a.value, b.value, name(fa)
                            ),
                        )
                        .with_label("same rigid body as the first link")
                        .with_hint("a self-contact needs a joint between the two links"),
                    );
                } else if body(f) != body(fa) {
                    ok = false;
                    self.r.diags.push(
                        Diagnostic::error(
                            codes::BAD_SELF_CONTACT,
                            c.frame.span,
                            format!(
                                "{what}: frame `{}` is not on the first `between` link `{}`",
                                c.frame.value, a.value
                            ),
                        )
                        .with_label("on another body")
                        .with_hint("the wrench acts on the first link at `frame`: use a frame of that link, or omit `frame`"),
                    );
                }
                other = Some(fb);
            }
        }
        let mut frame = frame?;
        if !ok {
            return None;
        }
        self.warn_immobile(frame, c.frame.span, &what);
        if let Some(p) = &c.position {
            // The contact point off the frame origin: a frame there on the same body.
            frame = self.offset_frame(frame, v3(p.value), &c.name.value);
        }
        let model = match (c.model.value, &c.sole) {
            (wbc_spec::ContactModel::Point, _) => ContactModel::Point,
            (wbc_spec::ContactModel::FourForces, Some(s)) => ContactModel::FourForces {
                corners: s.corners().into_iter().map(v3).collect(),
            },
            (wbc_spec::ContactModel::WrenchCone, Some(Sole::HalfSize(h))) => {
                ContactModel::WrenchCone { half_size: h.value }
            }
            (wbc_spec::ContactModel::WrenchCone, Some(Sole::Corners(cs))) => {
                let Some(rect) = sole::rectangle(&cs.value) else {
                    self.r.diags.push(
                        Diagnostic::error(
                            codes::SOLE_NOT_PLANAR,
                            cs.span,
                            format!("{what}: wrench-cone corners must share one `z` (a sole parallel to the frame's x-y plane)"),
                        )
                        .with_label("corners at different heights")
                        .with_hint("give every corner the same z, or use `model = \"four_forces\"`"),
                    );
                    return None;
                };
                if rect.center.iter().any(|x| x.abs() > 1e-12) {
                    // The program's wrench cone is a rectangle centred on its frame: add a frame
                    // at the sole centre on the same body.
                    frame = self.offset_frame(frame, v3(rect.center), &c.name.value);
                }
                ContactModel::WrenchCone {
                    half_size: rect.half_size,
                }
            }
            (_, None) => ContactModel::Point,
        };
        let normal = c.normal.as_ref().map(|n| {
            let v = v3(n.value);
            let norm = v.norm();
            if norm > 0.0 && norm.is_finite() {
                v / norm
            } else {
                V3::z()
            }
        });
        Some(ContactProgram {
            name: c.name.value.clone(),
            frame,
            other_frame: other,
            normal,
            model,
            mu: c.mu.value,
            cone: match c.cone.value {
                wbc_spec::Cone::Pyramid => prog::Cone::Pyramid,
                wbc_spec::Cone::Exact => prog::Cone::Exact,
            },
            fmin: c.fmin.value,
            fmax: c.fmax.as_ref().map_or(f64::INFINITY, |f| f.value),
            active: c.active.value,
            regularization: c
                .regularization
                .as_ref()
                .map(|r| prog::ContactRegularization {
                    tangential: r.tangential.value,
                    moment: r.moment.value,
                    yaw: r.yaw.value,
                }),
            position: self.position_contact(c),
        })
    }

    fn task(&mut self, t: &Task, controlled: &[usize]) -> Option<TaskProgram> {
        use wbc_spec::TaskKind as K;
        let what = format!("task \"{}\"", t.name.value);
        let frame = match (&t.frame, t.kind.value.needs_frame()) {
            (Some(f), true) => {
                let i = self.r.frame(f, &what);
                if let Some(i) = i {
                    self.warn_immobile(i, f.span, &what);
                }
                Some(i?)
            }
            _ => None,
        };
        let kind = match t.kind.value {
            K::Com => TaskKind::Com,
            K::AngularMomentum => TaskKind::AngularMomentum,
            K::Frame => TaskKind::Frame { frame: frame? },
            K::Position => TaskKind::Position { frame: frame? },
            K::Orientation => TaskKind::Orientation { frame: frame? },
            K::RelativePose => {
                let relative_to = self.r.frame(t.relative_to.as_ref()?, &what);
                TaskKind::RelativePose {
                    frame: frame?,
                    relative_to: relative_to?,
                }
            }
            K::Posture => TaskKind::Posture {
                joints: self.posture_joints(t, controlled, &what)?,
            },
        };
        let dim = match &kind {
            TaskKind::Frame { .. } | TaskKind::RelativePose { .. } => 6,
            TaskKind::Posture { joints } => joints.len(),
            _ => 3,
        };
        let mut mask = match (&t.mask, &kind) {
            (Some(m), k) if !matches!(k, TaskKind::Posture { .. }) => m.value.clone(),
            _ => vec![true; dim],
        };
        mask.resize(dim, false);
        let reference = self.reference(t, &kind, &what)?;
        Some(TaskProgram {
            name: t.name.value.clone(),
            kind,
            mask,
            weight: t.weight.value.expand(dim),
            kp: t.kp.value.expand(dim),
            kd: t.kd.value.expand(dim),
            reference,
            integral: t.integral.as_ref().map(|i| prog::IntegralProgram {
                gain: i.gain.value,
                limit: i.limit.value,
            }),
            disturbance: t.disturbance.as_ref().map(|d| prog::DisturbanceProgram {
                time_constant: d.time_constant.value,
                limit: d.limit.value,
            }),
            servo: t.servo.as_ref().map(|s| prog::ServoProgram {
                gain: s.gain.value,
                limit: s.limit.value,
            }),
        })
    }

    fn posture_joints(&mut self, t: &Task, controlled: &[usize], what: &str) -> Option<Vec<usize>> {
        let Some(globs) = &t.joints else {
            return Some(controlled.to_vec());
        };
        let mut joints = Vec::new();
        let mut failed = false;
        for g in globs {
            let m = self.r.glob(g, what);
            failed |= m.is_empty();
            let kept: Vec<usize> = m
                .iter()
                .copied()
                .filter(|k| controlled.binary_search(k).is_ok())
                .collect();
            if !m.is_empty() && kept.is_empty() {
                self.r.diags.push(
                    Diagnostic::warning(
                        codes::LOCKED_ONLY,
                        g.span(),
                        format!(
                            "{what}: pattern `{}` matches only joints that are not controlled; it is ignored",
                            g.as_str()
                        ),
                    )
                    .with_label("only locked joints")
                    .with_hint("locked joints are held at their initial position; add them to `robot.controlled_joints` to move them"),
                );
            }
            joints.extend(kept);
        }
        joints.sort_unstable();
        joints.dedup();
        if failed {
            return None;
        }
        if joints.is_empty() {
            let span = globs.first().map(|g| g.span()).unwrap_or(t.span);
            self.r.diags.push(
                Diagnostic::error(
                    codes::NO_CONTROLLED_JOINT,
                    span,
                    format!("{what}: none of its joints is controlled"),
                )
                .with_label("no controlled joint")
                .with_hint("list controlled joints, or widen `robot.controlled_joints`"),
            );
            return None;
        }
        Some(joints)
    }

    fn reference(&mut self, t: &Task, kind: &TaskKind, what: &str) -> Option<Vec<f64>> {
        let r = &t.reference;
        let pos = r.position.as_ref().map(|p| p.value.to_vec());
        let quat = r.orientation.as_ref().map(|o| {
            let q = match &o.value {
                Orientation::Quaternion(q) => *q,
                rpy => rpy.to_quaternion_wxyz(),
            };
            let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            // The spec's `[w x y z]` into the program's `[x y z w]` (the order of `q`).
            if n > 0.0 && n.is_finite() {
                [q[1], q[2], q[3], q[0]].iter().map(|x| x / n).collect()
            } else {
                vec![0.0, 0.0, 0.0, 1.0]
            }
        });
        Some(match kind {
            TaskKind::Com | TaskKind::Position { .. } => pos.unwrap_or_default(),
            TaskKind::Orientation { .. } => quat.unwrap_or_default(),
            TaskKind::AngularMomentum => r
                .angular_momentum
                .as_ref()
                .map_or(vec![0.0; 3], |a| a.value.to_vec()),
            TaskKind::Frame { .. } | TaskKind::RelativePose { .. } => match (pos, quat) {
                (Some(mut p), Some(q)) => {
                    p.extend(q);
                    p
                }
                (None, None) => Vec::new(),
                (p, _) => {
                    let (span, given, missing) = if p.is_some() {
                        (
                            r.position.as_ref().map(|x| x.span),
                            "position",
                            "orientation",
                        )
                    } else {
                        (
                            r.orientation.as_ref().map(|x| x.span),
                            "orientation",
                            "position",
                        )
                    };
                    self.r.diags.push(
                        Diagnostic::error(
                            codes::PARTIAL_REFERENCE,
                            span,
                            format!("{what}: the reference gives the {given} but not the {missing}"),
                        )
                        .with_label(format!("{missing} missing"))
                        .with_hint(format!(
                            "a frame reference is a whole pose (program v1 cannot hold only its {missing} at the initial value): give both, or split it into position and orientation tasks"
                        )),
                    );
                    return None;
                }
            },
            TaskKind::Posture { joints } => match r.posture.as_ref().map(|p| &p.value) {
                None | Some(Posture::Initial) => Vec::new(),
                Some(Posture::Neutral) => vec![0.0; joints.len()],
                Some(Posture::Joints(map)) => {
                    let mut failed = false;
                    for (g, _) in map {
                        failed |= self.r.glob(g, &format!("{what} reference")).is_empty();
                    }
                    if failed {
                        return None;
                    }
                    let names = self.r.joint_names();
                    joints
                        .iter()
                        .map(|&k| {
                            map.iter()
                                .rev()
                                .find(|(g, _)| g.matches(names[k]))
                                .map_or(0.0, |(_, v)| v.value)
                        })
                        .collect()
                }
            },
        })
    }

    /// Where to point a diagnostic about limits: `[limits]` if written, else `[robot]`.
    fn limits_span(&self) -> Span {
        limits_span(self.spec, self.sources)
    }

    fn limits(&mut self, controlled: &[usize]) -> LimitsProgram {
        let model = self.r.model;
        let nj = model.nj();
        let lim: Vec<_> = (0..nj).map(|k| model.joint(k).limits).collect();
        let mut lower: Vec<f64> = lim
            .iter()
            .map(|l| l.effort.map_or(f64::NEG_INFINITY, |e| -e))
            .collect();
        let mut upper: Vec<f64> = lim
            .iter()
            .map(|l| l.effort.unwrap_or(f64::INFINITY))
            .collect();
        for tl in &self.spec.limits.torque {
            for k in self.r.glob(&tl.joints, "[limits.torque]") {
                lower[k] = tl.lower;
                upper[k] = tl.upper;
            }
        }
        let missing: Vec<&str> = controlled
            .iter()
            .filter(|&&k| !lower[k].is_finite() || !upper[k].is_finite())
            .map(|&k| self.r.joint_names()[k])
            .collect();
        if !missing.is_empty() {
            let listed: Vec<String> = missing.iter().take(4).map(|n| format!("`{n}`")).collect();
            let more = if missing.len() > 4 {
                format!(" and {} more", missing.len() - 4)
            } else {
                String::new()
            };
            let d = Diagnostic::error(
                codes::NO_TORQUE_LIMIT,
                self.limits_span(),
                format!(
                    "no torque limit for controlled joint{} {}{more}: the URDF gives no effort and [limits.torque] no override",
                    if missing.len() == 1 { "" } else { "s" },
                    listed.join(", ")
                ),
            )
            .with_label("torque limits needed")
            .with_hint(format!(
                "add e.g. `torque = {{ \"{}\" = 100.0 }}` under [limits] (N m), or an effort to the URDF",
                missing[0]
            ));
            self.r.diags.push(d);
        }
        let l = &self.spec.limits;
        LimitsProgram {
            torque_lower: lower,
            torque_upper: upper,
            position: l.position.value,
            velocity: l.velocity.value,
            horizon: l.horizon.value,
            q_lower: lim.iter().map(|l| l.lower).collect(),
            q_upper: lim.iter().map(|l| l.upper).collect(),
            v_max: lim.iter().map(|l| l.velocity).collect(),
            reg_acceleration: l.regularization.acceleration.value,
            reg_torque: l.regularization.torque.value,
            reg_wrench: l.regularization.wrench.value,
        }
    }

    /// `[compensation]` per joint (docs/method.md §7); a pattern matching no joint is `E102`.
    fn compensation(&mut self) -> Option<CompensationProgram> {
        let c = self.spec.compensation.as_ref()?;
        let nj = self.r.model.nj();
        let mut out = CompensationProgram {
            damping: vec![0.0; nj],
            coulomb: vec![0.0; nj],
            viscous: vec![0.0; nj],
            smoothing: vec![1.0; nj],
        };
        if let Some(d) = &c.damping {
            let joints = match &d.joints {
                Some(g) => self.r.globs(g, "[compensation.damping]"),
                None => (0..nj).collect(),
            };
            for k in joints {
                out.damping[k] = d.gain.value;
            }
        }
        // File order: a later entry overrides an earlier one on a joint both match.
        for f in &c.friction {
            for k in self.r.globs(&f.joints, "[[compensation.friction]]") {
                out.coulomb[k] = f.coulomb.value;
                out.viscous[k] = f.viscous.value;
                out.smoothing[k] = f.smoothing.value;
            }
        }
        Some(out)
    }

    fn thermal(&mut self, controlled: &[usize]) -> Option<ThermalProgram> {
        let th = self.spec.thermal.as_ref()?;
        for m in &th.motors {
            self.r.globs(&m.joints, "[[thermal.motor]]");
        }
        let names = self.r.joint_names();
        let motors: Vec<Option<JointMotor>> = names
            .iter()
            .map(|name| {
                th.motor_for(name).map(|m| {
                    let motor = MotorThermal {
                        c1: m.c1.value,
                        c2: m.c2.value,
                        r1: m.r1.value,
                        r2: m.r2.value,
                        re: m.re.value,
                        k: m.k.value,
                        t_max: m.t_max.value,
                        t_air: m.t_air.value,
                    };
                    JointMotor {
                        motor,
                        tau_mct: motor.tau_mct(),
                        source: m.source.as_ref().map_or(String::new(), |s| s.value.clone()),
                    }
                })
            })
            .collect();
        let load_joints: Vec<usize> = controlled
            .iter()
            .copied()
            .filter(|&k| motors[k].is_some())
            .collect();
        let mut terms = [None, None];
        let mut reported = false;
        for (li, level) in self.spec.levels.iter().enumerate() {
            if !level.loads.is_empty() && load_joints.is_empty() && !reported {
                reported = true;
                self.r.diags.push(
                    Diagnostic::error(
                        codes::NO_THERMAL_JOINT,
                        level.span,
                        "thermal load terms are placed, but no controlled joint has motor data",
                    )
                    .with_label("load term over no joint")
                    .with_hint("make `[[thermal.motor]] joints` match controlled joints"),
                );
            }
            for &(term, multiplier) in &level.loads {
                let slot = match term {
                    LoadTerm::Minimax => 0,
                    LoadTerm::Weighted => 1,
                };
                let weight = th.load_term(term).map_or(1.0, |t| t.weight.value);
                terms[slot] = Some(LoadTermProgram {
                    level: li,
                    weight,
                    multiplier,
                });
            }
        }
        Some(ThermalProgram {
            motors,
            load_joints,
            minimax: terms[0],
            weighted: terms[1],
            margin: th.margin.as_ref().map(|m| MarginProgram {
                threshold: m.threshold.value,
                max_scale: m.max_scale.value,
            }),
        })
    }

    fn solver(&mut self) -> SolverSettings {
        let s = &self.spec.controller.solver;
        // The dense backend solves exact cones too (by sequential linearisation, docs/method.md
        // §5.4), faster than clarabel: "auto" always picks it; clarabel stays the oracle.
        let backend = match s.backend.value {
            wbc_spec::Backend::Auto | wbc_spec::Backend::Dense => Backend::Dense,
            wbc_spec::Backend::Clarabel => Backend::Clarabel,
        };
        SolverSettings {
            backend,
            max_iterations: s.max_iterations.value,
            tolerance: s.tolerance.value,
        }
    }
}
