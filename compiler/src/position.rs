//! The position formulation's settings and the combinations it cannot execute
//! (docs/method.md §6.8): `[contact.damping]`, `[contact.line]`, `[contact.approach]` and
//! `[contact.relieve]` into [`prog::PositionContact`], and the checks `E116`–`E119`, `W104`.

use super::Compiler;
use crate::codes;
use wbc_program::program as prog;
use wbc_spec::{Contact, ContactModel, Diagnostic, Formulation, TaskKind};

impl Compiler<'_, '_> {
    /// A contact's position-formulation settings (defaults where the spec gives none).
    pub(super) fn position_contact(&mut self, c: &Contact) -> prog::PositionContact {
        let mut p = prog::PositionContact::default();
        if let Some(d) = &c.damping {
            p.damping_force = d.force.value;
            p.damping_moment = d.moment.value;
            p.time_constant = d.time_constant.value;
        }
        p.line = c.line.as_ref().map(|l| prog::LineContact {
            threshold: l.threshold.value,
            release: l.release.value,
            rate: l.rate.value,
            weight: l.weight.value,
            min_force: l.min_force.value,
        });
        p.approach = c.approach.as_ref().map(|a| prog::Approach {
            threshold: a.threshold.value,
            speed: a.speed.value,
            weight: a.weight.value,
        });
        p.relieve = c.relieve.as_ref().map(|r| prog::Relieve {
            joints: r.joints.as_ref().map_or(Vec::new(), |g| {
                self.r
                    .globs(g, &format!("contact \"{}\" relieve", c.name.value))
            }),
            gain: r.gain.value,
            force: r.force.value,
        });
        p
    }

    /// What the position formulation cannot execute (errors), and position-only keys under
    /// another formulation (warnings: ignored there).
    pub(super) fn position_checks(&mut self) {
        let spec = self.spec;
        let f = &spec.controller.formulation;
        if f.value != Formulation::Position {
            for c in &spec.contacts {
                let keys = [
                    c.damping.as_ref().map(|x| ("damping", x.span)),
                    c.line.as_ref().map(|x| ("line", x.span)),
                    c.approach.as_ref().map(|x| ("approach", x.span)),
                    c.relieve.as_ref().map(|x| ("relieve", x.span)),
                ];
                for (key, span) in keys.into_iter().flatten() {
                    self.r.diags.push(
                        Diagnostic::warning(
                            codes::POSITION_ONLY,
                            span,
                            format!(
                                "contact \"{}\": `[contact.{key}]` belongs to the position formulation and is ignored by `{}`",
                                c.name.value, f.value
                            ),
                        )
                        .with_label("ignored")
                        .with_hint("keep it to run the same file with `formulation = \"position\"`; nothing else reads it"),
                    );
                }
            }
            return;
        }
        let chosen = f.span;
        let note = "position formulation chosen here";
        let solver = &spec.controller.solver;
        if solver.backend.value == wbc_spec::Backend::Clarabel {
            self.r.diags.push(
                Diagnostic::error(
                    codes::POSITION_BACKEND,
                    solver.backend.span,
                    "the position formulation solves with the condensed dense backend, not clarabel",
                )
                .with_label("clarabel")
                .with_hint("use `backend = \"dense\"` or \"auto\"")
                .with_note(chosen, note),
            );
        }
        for c in &spec.contacts {
            if c.cone.value == wbc_spec::Cone::Exact {
                self.r.diags.push(
                    Diagnostic::error(
                        codes::POSITION_BACKEND,
                        c.cone.span,
                        format!(
                            "contact \"{}\": an exact friction cone, which the position formulation does not linearise (only the inverse-dynamics QP does)",
                            c.name.value
                        ),
                    )
                    .with_label("second-order cone")
                    .with_hint("use `cone = \"pyramid\"` (inside the true cone)")
                    .with_note(chosen, note),
                );
            }
            let line_bad = match (&c.line, c.model.value, &c.between) {
                (Some(_), ContactModel::Point, _) => Some("a point contact has no moment to drop"),
                (Some(_), _, Some(_)) => {
                    Some("a self-contact has no measured centre of pressure on a sole")
                }
                _ => None,
            };
            if let (Some(l), Some(why)) = (&c.line, line_bad) {
                self.r.diags.push(
                    Diagnostic::error(
                        codes::POSITION_CONTACT_KEY,
                        l.span,
                        format!(
                            "contact \"{}\": `[contact.line]` needs a sole on the environment: {why}",
                            c.name.value
                        ),
                    )
                    .with_label("no line contact here")
                    .with_hint("keep `[contact.line]` for wrench_cone or four_forces soles"),
                );
            }
            if let (Some(r), None) = (&c.relieve, &c.between) {
                self.r.diags.push(
                    Diagnostic::error(
                        codes::POSITION_CONTACT_KEY,
                        r.span,
                        format!(
                            "contact \"{}\": `[contact.relieve]` lowers the gains of joints a self-contact relieves, and this contact has no `between`",
                            c.name.value
                        ),
                    )
                    .with_label("not a self-contact")
                    .with_hint("put `[contact.relieve]` on a `between = [a, b]` contact"),
                );
            }
            if let (Some(a), Some(_)) = (&c.approach, &c.between) {
                self.r.diags.push(
                    Diagnostic::error(
                        codes::POSITION_CONTACT_KEY,
                        a.span,
                        format!(
                            "contact \"{}\": `[contact.approach]` moves an end-effector toward the environment, and a self-contact has none",
                            c.name.value
                        ),
                    )
                    .with_label("self-contact")
                    .with_hint("remove `[contact.approach]`, or use it on a hand or foot contact"),
                );
            }
        }
        for t in &spec.tasks {
            let why = if t.kind.value == TaskKind::AngularMomentum {
                Some((t.kind.span, "an angular momentum task is a rate of momentum, which a joint-angle increment does not command"))
            } else if let Some(i) = &t.integral {
                Some((i.span, "integral action is added to a desired acceleration, which the position formulation does not have"))
            } else if let Some(d) = &t.disturbance {
                Some((d.span, "a disturbance estimate corrects a desired acceleration, which the position formulation does not have"))
            } else {
                t.servo.as_ref().map(|s| {
                    (s.span, "servo feedback offsets the targets the torque formulations give PD servos; the position formulation commands the angles itself")
                })
            };
            if let Some((span, why)) = why {
                self.r.diags.push(
                    Diagnostic::error(
                        codes::POSITION_TASK,
                        span,
                        format!("task \"{}\": {why}", t.name.value),
                    )
                    .with_label("not in position mode")
                    .with_hint("remove it for `formulation = \"position\"`; the position servos integrate the error through the CoM target of eq. 21")
                    .with_note(chosen, note),
                );
            }
        }
        if let Some(c) = &spec.compensation {
            self.r.diags.push(
                Diagnostic::error(
                    codes::POSITION_COMPENSATION,
                    c.span,
                    "`[compensation]` adds torques to a torque command; the position formulation commands joint angles",
                )
                .with_label("torque compensation")
                .with_hint("remove `[compensation]` for `formulation = \"position\"` (the servos hold the angles)")
                .with_note(chosen, note),
            );
        }
    }
}
