//! Priority levels from either the `stack` expression or per-task `priority` numbers.

use super::stack::{self, StackError};
use super::{string_content_start, Cx};
use crate::codes;
use crate::diagnostic::Diagnostic;
use crate::model::{Keyword, Level, LoadTerm, Task, Thermal};
use crate::span::{Span, Spanned};
use crate::suggest::did_you_mean;
use std::collections::BTreeMap;

/// What a level entry refers to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Item {
    Task(usize),
    Load(LoadTerm),
}

/// Resolves the levels, reporting every problem of the stack or the priorities.
pub(super) fn resolve(
    cx: &mut Cx<'_>,
    stack: Option<&Spanned<String>>,
    tasks: &[Task],
    thermal: Option<&Thermal>,
) -> Vec<Level> {
    let loads: Vec<(LoadTerm, Option<Spanned<u32>>, Span)> = LoadTerm::VARIANTS
        .iter()
        .filter_map(|(_, t)| {
            thermal
                .and_then(|th| th.load_term(*t))
                .map(|spec| (*t, spec.priority.clone(), spec.span))
        })
        .collect();
    let first_priority = tasks
        .iter()
        .filter_map(|t| t.priority.as_ref().map(|p| p.span))
        .chain(loads.iter().filter_map(|l| l.1.as_ref().map(|p| p.span)))
        .min();

    let mut levels = match stack {
        Some(stack) => {
            if let Some(p) = first_priority {
                cx.emit(
                    Diagnostic::error(
                        codes::STACK_AND_PRIORITY,
                        stack.span,
                        "both `stack` and per-task `priority` are given",
                    )
                    .with_label("stack given here")
                    .with_hint("use one form: remove `stack`, or remove every `priority`")
                    .with_note(p, "a `priority` is given here"),
                );
            }
            from_stack(cx, stack, tasks, &loads)
        }
        None if first_priority.is_some() => from_priorities(cx, tasks, &loads),
        None => {
            let all: Vec<(usize, f64)> = (0..tasks.len()).map(|i| (i, 1.0)).collect();
            if all.is_empty() {
                Vec::new()
            } else {
                vec![Level {
                    tasks: all,
                    loads: Vec::new(),
                    span: tasks[0].span,
                }]
            }
        }
    };

    // Load terms not placed anywhere go into the lowest level.
    for (term, _, span) in &loads {
        if levels
            .iter()
            .any(|l| l.loads.iter().any(|(t, _)| t == term))
        {
            continue;
        }
        match levels.last_mut() {
            Some(l) => l.loads.push((*term, 1.0)),
            None => levels.push(Level {
                tasks: Vec::new(),
                loads: vec![(*term, 1.0)],
                span: *span,
            }),
        }
    }
    levels
}

fn from_stack(
    cx: &mut Cx<'_>,
    stack: &Spanned<String>,
    tasks: &[Task],
    loads: &[(LoadTerm, Option<Spanned<u32>>, Span)],
) -> Vec<Level> {
    let base = string_content_start(cx.src, stack.span, &stack.value);
    let at = |cx: &Cx<'_>, r: std::ops::Range<usize>| match base {
        Some(b) => cx.span(b + r.start..b + r.end),
        None => stack.span,
    };
    let parsed = match stack::parse(&stack.value) {
        Ok(p) => p,
        Err(errors) => {
            for StackError {
                range,
                message,
                hint,
            } in errors
            {
                let span = at(cx, range);
                cx.emit(
                    Diagnostic::error(codes::STACK_SYNTAX, span, message)
                        .with_label("in this stack expression")
                        .with_hint_opt(hint),
                );
            }
            return Vec::new();
        }
    };
    let mut candidates: Vec<&str> = tasks
        .iter()
        .map(|t| t.name.value.as_str())
        .filter(|n| !n.is_empty())
        .collect();
    candidates.extend(loads.iter().map(|l| l.0.as_str()));
    let mut seen: Vec<(Item, Span)> = Vec::new();
    let mut levels = Vec::new();
    for pl in parsed {
        let mut level = Level {
            tasks: Vec::new(),
            loads: Vec::new(),
            span: at(cx, pl.range.clone()),
        };
        for term in pl.terms {
            let name_span = at(cx, term.name_range.clone());
            let item = match tasks.iter().position(|t| t.name.value == term.name) {
                Some(i) => Some(Item::Task(i)),
                None => match LoadTerm::from_keyword(&term.name) {
                    Some(lt) if loads.iter().any(|l| l.0 == lt) => Some(Item::Load(lt)),
                    Some(lt) => {
                        let table = lt.as_str();
                        cx.emit(
                            Diagnostic::error(
                                codes::STACK_UNKNOWN,
                                name_span,
                                format!("load term `{table}` is used in the stack but not enabled"),
                            )
                            .with_label("not enabled")
                            .with_hint(format!(
                                "add a [{table}] table (with [[thermal.motor]] data)"
                            )),
                        );
                        None
                    }
                    None => {
                        let hint = match did_you_mean(&term.name, &candidates) {
                            Some(best) => format!("did you mean `{best}`?"),
                            None if candidates.is_empty() => "no task is defined".to_string(),
                            None => format!("defined tasks: {}", candidates.join(", ")),
                        };
                        cx.emit(
                            Diagnostic::error(
                                codes::STACK_UNKNOWN,
                                name_span,
                                format!("the stack names `{}`, which is not a task", term.name),
                            )
                            .with_label("unknown task")
                            .with_hint(hint),
                        );
                        None
                    }
                },
            };
            let mult_ok = match &term.multiplier_range {
                Some(r) if !(term.multiplier.is_finite() && term.multiplier > 0.0) => {
                    let span = at(cx, r.clone());
                    let shown = cx.text(span).to_string();
                    cx.emit(
                        Diagnostic::error(
                            codes::NOT_POSITIVE,
                            span,
                            format!("stack weight multiplier must be positive and finite, got `{shown}`"),
                        )
                        .with_label("invalid multiplier")
                        .with_hint("remove the task from the stack instead of weighting it by 0"),
                    );
                    false
                }
                _ => true,
            };
            let Some(item) = item else { continue };
            if let Some((_, first)) = seen.iter().find(|(i, _)| *i == item) {
                cx.emit(
                    Diagnostic::error(
                        codes::STACK_REPEAT,
                        name_span,
                        format!("`{}` appears more than once in the stack", term.name),
                    )
                    .with_label("repeated")
                    .with_hint("a task belongs to exactly one level; sum weights with a multiplier")
                    .with_note(*first, "first used here"),
                );
                continue;
            }
            seen.push((item, name_span));
            if !mult_ok {
                continue;
            }
            match item {
                Item::Task(i) => level.tasks.push((i, term.multiplier)),
                Item::Load(t) => level.loads.push((t, term.multiplier)),
            }
        }
        levels.push(level);
    }
    for (i, t) in tasks.iter().enumerate() {
        if !t.name.value.is_empty() && !seen.iter().any(|(it, _)| *it == Item::Task(i)) {
            cx.emit(
                Diagnostic::warning(
                    codes::UNUSED_TASK,
                    t.name.span,
                    format!(
                        "task `{}` is not in the stack and will not be controlled",
                        t.name.value
                    ),
                )
                .with_label("unused task")
                .with_hint("add it to `stack`, or remove the task"),
            );
        }
    }
    levels
}

fn from_priorities(
    cx: &mut Cx<'_>,
    tasks: &[Task],
    loads: &[(LoadTerm, Option<Spanned<u32>>, Span)],
) -> Vec<Level> {
    let mut by_priority: BTreeMap<u32, Level> = BTreeMap::new();
    for (i, t) in tasks.iter().enumerate() {
        match &t.priority {
            Some(p) => by_priority
                .entry(p.value)
                .or_insert_with(|| Level {
                    tasks: Vec::new(),
                    loads: Vec::new(),
                    span: p.span,
                })
                .tasks
                .push((i, 1.0)),
            None => cx.emit(
                Diagnostic::error(
                    codes::PRIORITY_MISSING,
                    t.span,
                    if t.name.value.is_empty() {
                        "this task has no `priority`, but other tasks do".to_string()
                    } else {
                        format!(
                            "task `{}` has no `priority`, but other tasks do",
                            t.name.value
                        )
                    },
                )
                .with_label("no priority")
                .with_hint("give every task a `priority` (0 is the highest), or use `stack`"),
            ),
        }
    }
    for (term, p, _) in loads {
        if let Some(p) = p {
            by_priority
                .entry(p.value)
                .or_insert_with(|| Level {
                    tasks: Vec::new(),
                    loads: Vec::new(),
                    span: p.span,
                })
                .loads
                .push((*term, 1.0));
        }
    }
    by_priority.into_values().collect()
}
