//! `wbc-compile --explain`: the layout of a program as plain-text tables.

use crate::layout::{self, run_len};
use std::fmt::Write as _;
use std::ops::Range;
use wbc_program::program::{ContactModel, Formulation, Program, RowBlock, RowKind};

fn kind(k: RowKind) -> &'static str {
    match k {
        RowKind::Equality => "equality",
        RowKind::Inequality => "inequality",
        RowKind::Objective => "objective",
    }
}

fn show_runs(r: &[Range<usize>]) -> String {
    let s: Vec<String> = r
        .iter()
        .map(|r| {
            if r.len() == 1 {
                r.start.to_string()
            } else {
                format!("{}..{}", r.start, r.end)
            }
        })
        .collect();
    let s = s.join(",");
    if s.chars().count() > 28 {
        let cut: String = s.chars().take(25).collect();
        format!("{cut}…")
    } else {
        s
    }
}

/// Renders rows of cells as a left-aligned table (numbers right-aligned), indented by 2.
fn table(out: &mut String, head: &[&str], rows: &[Vec<String>]) {
    let w: Vec<usize> = (0..head.len())
        .map(|i| {
            rows.iter()
                .map(|r| r[i].chars().count())
                .chain([head[i].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    // Right-align the columns whose every cell is a number (sizes, counts, percentages).
    let numeric = |i: usize| {
        rows.iter().all(|r| {
            let c = r[i].trim_end_matches(['%', 'B', ' ', 'K', 'i']);
            !c.is_empty() && c.parse::<f64>().is_ok()
        })
    };
    let num: Vec<bool> = (0..head.len()).map(|i| i > 0 && numeric(i)).collect();
    let line = |cells: Vec<&str>| -> String {
        let mut s = String::from(" ");
        for (i, c) in cells.iter().enumerate() {
            let pad = w[i] - c.chars().count();
            s.push(' ');
            if num[i] {
                s += &" ".repeat(pad);
                s += c;
            } else {
                s += c;
                if i + 1 < cells.len() {
                    s += &" ".repeat(pad);
                }
            }
            s.push(' ');
        }
        s.trim_end().to_string()
    };
    let _ = writeln!(out, "{}", line(head.to_vec()));
    for r in rows {
        let _ = writeln!(out, "{}", line(r.iter().map(String::as_str).collect()));
    }
}

fn block_row(b: &RowBlock, n: usize) -> Vec<String> {
    let cells = b.rows * n;
    let density = if cells == 0 {
        0.0
    } else {
        100.0 * b.nnz as f64 / cells as f64
    };
    vec![
        b.name.clone(),
        kind(b.kind).into(),
        b.rows.to_string(),
        run_len(&b.cols).to_string(),
        show_runs(&b.cols),
        b.nnz.to_string(),
        format!("{density:.1}%"),
    ]
}

/// What each level's backend actually solves, beside the full layout.
fn solved(out: &mut String, program: &Program) {
    let sizes = layout::solved_sizes(program);
    let Some(first) = sizes.first() else {
        return;
    };
    if program.formulation == Formulation::Nullspace {
        let _ = writeln!(
            out,
            "\nsolved: no QP (nullspace formulation: pseudoinverses level by level; cones and limits reported, not enforced)"
        );
        return;
    }
    let hard = layout::equality_rows(&program.layout);
    if layout::condensed(program) {
        let _ = writeln!(
            out,
            "\nsolved per level (dense backend, condensed: x = x_p + Z z eliminates the {hard} hard equality rows, n = {} → {})",
            first.full_n, first.n
        );
    } else {
        let _ = writeln!(
            out,
            "\nsolved per level ({:?} backend, full QP: n = {})",
            program.solver.backend, first.full_n
        );
    }
    let rows: Vec<Vec<String>> = sizes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            vec![
                format!("level {i}"),
                s.full_n.to_string(),
                s.full_eq.to_string(),
                s.n.to_string(),
                s.eq.to_string(),
                s.ineq.to_string(),
                s.soc.to_string(),
                s.objective.to_string(),
            ]
        })
        .collect();
    table(
        out,
        &[
            "level",
            "full n",
            "full eq",
            "solved n",
            "solved eq",
            "ineq",
            "soc",
            "objective",
        ],
        &rows,
    );
}

fn bytes(b: usize) -> String {
    if b >= 10 * 1024 {
        format!("{:.1} KiB", b as f64 / 1024.0)
    } else {
        format!("{b} B")
    }
}

/// The `--explain` text of `program`, compiled from `spec_name`.
pub fn explain(program: &Program, spec_name: &str) -> String {
    let l = &program.layout;
    let m = &program.model;
    let n = l.n;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{spec_name}: root body `{}` ({:?}), nv = {}, {} joints ({} controlled); {:?}, {:?} backend, dt = {} s",
        m.bodies.first().map_or("", |b| b.name.as_str()),
        m.root,
        m.nv(),
        m.nj(),
        program.controlled.len(),
        program.formulation,
        program.solver.backend,
        program.dt
    );
    let _ = writeln!(out, "\nvariables (n = {n})");
    let rows: Vec<Vec<String>> = l
        .variables
        .iter()
        .map(|v| {
            vec![
                v.name.clone(),
                format!("{}..{}", v.cols.start, v.cols.end),
                v.cols.len().to_string(),
            ]
        })
        .collect();
    table(&mut out, &["block", "cols", "size"], &rows);

    if !program.contacts.is_empty() {
        let _ = writeln!(out, "\ncontacts");
        let rows: Vec<Vec<String>> = program
            .contacts
            .iter()
            .map(|c| {
                let frame = m.frames.get(c.frame).map_or("?", |f| f.name.as_str());
                let model = match &c.model {
                    ContactModel::WrenchCone { half_size } => {
                        format!("wrench cone ±{}×±{} m", half_size[0], half_size[1])
                    }
                    ContactModel::FourForces { corners } => {
                        format!("{} corner forces", corners.len())
                    }
                    ContactModel::Point => "point".into(),
                };
                let other = c
                    .other_frame
                    .and_then(|o| m.frames.get(o))
                    .map_or(String::new(), |f| format!(" ↔ {}", f.name));
                vec![
                    c.name.clone(),
                    format!("{frame}{other}"),
                    model,
                    format!("{:?} μ={}", c.cone, c.mu).to_lowercase(),
                    format!("[{}, {}] N", c.fmin, c.fmax),
                    if c.active { "active" } else { "inactive" }.into(),
                ]
            })
            .collect();
        table(
            &mut out,
            &["name", "frame", "model", "cone", "f_n", "at start"],
            &rows,
        );
    }

    let head = [
        "block", "kind", "rows", "cols", "col runs", "nnz", "density",
    ];
    let _ = writeln!(out, "\nhard constraints");
    let rows: Vec<Vec<String>> = l.constraints.iter().map(|b| block_row(b, n)).collect();
    table(&mut out, &head, &rows);
    let (mut eq, mut ineq, mut obj, mut nnz) = (0, 0, 0, 0);
    for b in l.constraints.iter().chain(l.levels.iter().flatten()) {
        match b.kind {
            RowKind::Equality => eq += b.rows,
            RowKind::Inequality => ineq += b.rows,
            RowKind::Objective => obj += b.rows,
        }
        nnz += b.nnz;
    }
    let budget = layout::budget(l);
    let bytes_per = layout::preallocated_bytes(l);
    for (i, blocks) in l.levels.iter().enumerate() {
        let names: Vec<String> = program
            .levels
            .get(i)
            .map(|lv| {
                lv.tasks
                    .iter()
                    .map(|&(t, w)| {
                        let name = program.tasks.get(t).map_or("?", |t| t.name.as_str());
                        if w == 1.0 {
                            name.to_string()
                        } else {
                            format!("{w}*{name}")
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        let _ = writeln!(out, "\nlevel {i}: {}", names.join(" + "));
        let rows: Vec<Vec<String>> = blocks.iter().map(|b| block_row(b, n)).collect();
        table(&mut out, &head, &rows);
    }
    solved(&mut out, program);
    let all = eq + ineq + obj;
    let _ = writeln!(
        out,
        "\ntotals: {eq} equality + {ineq} inequality + {obj} objective rows = {all} rows over {n} columns, {nnz} structural non-zeros ({:.1}% of {all}×{n})",
        if all * n == 0 { 0.0 } else { 100.0 * nnz as f64 / (all * n) as f64 }
    );
    let total: usize = bytes_per.iter().sum();
    let per: Vec<String> = bytes_per.iter().map(|&b| bytes(b)).collect();
    let _ = writeln!(
        out,
        "preallocated (dense, f64): {} ({}); per level H n×n, g, x, frozen equalities and inequalities (n+1|n+2 per row), objective rows",
        bytes(total),
        per.join(" + ")
    );
    let _ = writeln!(
        out,
        "\nDoF budget (task rows: accelerations the {} hard equality rows leave; load rows: also the internal wrench; minus rows of higher levels)",
        layout::equality_rows(l)
    );
    let last = budget.len().saturating_sub(1);
    let rows: Vec<Vec<String>> = budget
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let note = if !b.over() {
                "ok".to_string()
            } else if i == last && b.left > 0 {
                "over-determined (least squares, lowest level)".into()
            } else {
                "OVER BUDGET".into()
            };
            vec![
                format!("level {i}"),
                b.left.to_string(),
                b.rows.to_string(),
                (b.left - b.rows as isize).to_string(),
                note,
            ]
        })
        .collect();
    table(&mut out, &["level", "DoF left", "rows", "after", ""], &rows);
    out
}
