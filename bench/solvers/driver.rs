//! Times our dense QP backend, ProxQP dense and eiquadprog-fast on the QPs the controller solved
//! in closed loop (files written by `wbc-sim export-qp`, format in `wbc_sim::qp_export`), in one
//! process, interleaved in blocks of ticks (bench/solvers/README.md).
//!
//! ```text
//! solver_bench --eiquadprog LIB.so --proxqp LIB.so [--rounds R] [--block B] [--eps-abs E,...]
//!              [--json OUT] EXPORT.json...
//! ```
//!
//! For every round and every file, each solver gets a fresh state (one solver per priority
//! level); the file's ticks are then taken in blocks of `B` consecutive ticks, and within a block
//! each solver in turn (the order rotates from block to block) solves every level's QP of those
//! ticks, in tick order. So the three see the same machine load, and each warm start
//! (ours: the previous tick's active set of the level, as in the controller; ProxQP: its
//! previous result) follows the controller's sequence of QPs. Only the solve call is timed; the
//! copy of a QP into a solver's own format is not.
//!
//! Printed per file and solver: median and p99 of the time per QP and per tick (all levels of
//! a tick), the median of the per-round medians with their spread, iterations (median, max),
//! failures, and the largest difference of the solution from ours (and ours from the
//! controller's, as exported), over the QPs both solved (first round). ProxQP runs once per absolute tolerance of `--eps-abs`
//! (default `1e-5,1e-7`: ProxQP's default, and a tighter one; at 1e-9 single QPs of the walk
//! took over a million iterations), each as a solver of its own.

#![allow(clippy::too_many_arguments)]

#[path = "../../tests/common/dl.rs"]
mod dl;

use dl::Library;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::time::Instant;

use serde::Deserialize;
use wbc::runtime::qp::{DenseBackend, DenseOptions, QpBackend, QpProblem};

/// One QP of an export file (fields as documented in `wbc_sim::qp_export`).
#[derive(Deserialize)]
struct Qp {
    tick: usize,
    level: usize,
    n: usize,
    m_eq: usize,
    m_in: usize,
    #[serde(rename = "H")]
    h: Vec<f64>,
    g: Vec<f64>,
    #[serde(rename = "A")]
    a: Vec<f64>,
    b: Vec<f64>,
    #[serde(rename = "C")]
    c: Vec<f64>,
    l: Vec<Option<f64>>,
    u: Vec<Option<f64>>,
    x: Vec<f64>,
    iterations: usize,
}

/// An export file.
#[derive(Deserialize)]
struct Export {
    format: String,
    scenario: String,
    source: String,
    levels: usize,
    max_iterations: usize,
    qps: Vec<Qp>,
}

/// A QP with its bounds as plain numbers (±∞ for none).
struct Problem {
    q: Qp,
    l: Vec<f64>,
    u: Vec<f64>,
}

type NewFn = unsafe extern "C" fn(c_int, c_int, c_int, f64) -> *mut c_void;
type FreeFn = unsafe extern "C" fn(*mut c_void);
type LoadFn = unsafe extern "C" fn(
    *mut c_void,
    *const f64,
    *const f64,
    *const f64,
    *const f64,
    *const f64,
    *const f64,
    *const f64,
);
type SolveFn = unsafe extern "C" fn(*mut c_void, *mut f64, *mut c_int, *mut f64) -> c_int;
type NameFn = unsafe extern "C" fn() -> *const c_char;

/// A peer solver library built from bench/solvers/solvers.cpp.
struct Peer {
    name: String,
    new: NewFn,
    free: FreeFn,
    load: LoadFn,
    solve: SolveFn,
}

impl Peer {
    fn open(path: &str) -> Peer {
        let lib = Library::open(path);
        let sym = |s: &str| lib.symbol(s);
        // SAFETY: a library built by scripts/bench_solvers.sh from solvers.cpp, whose exported
        // functions have exactly the signatures above.
        unsafe {
            let name: NameFn = std::mem::transmute(sym("peer_name"));
            Peer {
                name: CStr::from_ptr(name()).to_string_lossy().into_owned(),
                new: std::mem::transmute::<*mut c_void, NewFn>(sym("peer_new")),
                free: std::mem::transmute::<*mut c_void, FreeFn>(sym("peer_free")),
                load: std::mem::transmute::<*mut c_void, LoadFn>(sym("peer_load")),
                solve: std::mem::transmute::<*mut c_void, SolveFn>(sym("peer_solve")),
            }
        }
    }
}

/// One solver's state for one level.
enum Level<'a> {
    Ours {
        qp: Box<QpProblem>,
        backend: Box<DenseBackend>,
    },
    Peer {
        lib: &'a Peer,
        handle: *mut c_void,
    },
}

impl Drop for Level<'_> {
    fn drop(&mut self) {
        if let Level::Peer { lib, handle } = self {
            // SAFETY: a handle of this library's peer_new, freed once.
            unsafe { (lib.free)(*handle) };
        }
    }
}

/// One solve: wall µs, the solver's own timer (µs), iterations, success.
struct Solve {
    wall: f64,
    own: f64,
    iters: usize,
    ok: bool,
    /// The solver's status code when it failed (see bench/solvers/README.md).
    status: i32,
}

impl Level<'_> {
    fn solve(&mut self, p: &Problem, x: &mut [f64]) -> Solve {
        let q = &p.q;
        match self {
            Level::Ours { qp, backend } => {
                // The controller writes its level QP in place every tick (same problem, new
                // matrix version): the same here.
                let n = q.n;
                {
                    let mut h = qp.h_mut();
                    for i in 0..n {
                        for j in 0..n {
                            h[(i, j)] = q.h[i * n + j];
                        }
                    }
                }
                qp.g_mut().copy_from_slice(&q.g);
                {
                    let mut a = qp.a_mut();
                    for i in 0..q.m_eq {
                        for j in 0..n {
                            a[(i, j)] = q.a[i * n + j];
                        }
                    }
                }
                qp.b_mut().copy_from_slice(&q.b);
                {
                    let (mut c, l, u) = qp.ineq_mut();
                    for i in 0..q.m_in {
                        for j in 0..n {
                            c[(i, j)] = q.c[i * n + j];
                        }
                    }
                    l.copy_from_slice(&p.l);
                    u.copy_from_slice(&p.u);
                }
                let t = Instant::now();
                let r = backend.solve(qp, x);
                let wall = t.elapsed().as_secs_f64() * 1e6;
                Solve {
                    wall,
                    own: wall,
                    iters: r.as_ref().map_or(0, |i| i.iterations),
                    ok: r.is_ok(),
                    status: r.is_err() as i32,
                }
            }
            Level::Peer { lib, handle } => {
                let mut iters: c_int = 0;
                let mut out = [0.0f64; 2];
                // SAFETY: arrays of the sizes the handle was created for (n, m_eq, m_in).
                let status = unsafe {
                    (lib.load)(
                        *handle,
                        q.h.as_ptr(),
                        q.g.as_ptr(),
                        q.a.as_ptr(),
                        q.b.as_ptr(),
                        q.c.as_ptr(),
                        p.l.as_ptr(),
                        p.u.as_ptr(),
                    );
                    (lib.solve)(*handle, x.as_mut_ptr(), &mut iters, out.as_mut_ptr())
                };
                Solve {
                    wall: out[0],
                    own: out[1],
                    iters: iters.max(0) as usize,
                    ok: status == 0,
                    status,
                }
            }
        }
    }
}

/// What one solver did on one file, over all rounds.
#[derive(Default)]
struct Stats {
    per_qp: Vec<f64>,
    own: Vec<f64>,
    per_tick: Vec<f64>,
    round_medians: Vec<f64>,
    iters: Vec<f64>,
    failures: usize,
    /// Per level: times (µs) and iterations.
    level_time: Vec<Vec<f64>>,
    level_iters: Vec<Vec<f64>>,
    diff_vs_ours: f64,
    diff_vs_controller: f64,
}

fn pct(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * p).round() as usize]
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut eiq, mut prox, mut json) = (None, None, None);
    let (mut rounds, mut block) = (5usize, 20usize);
    let mut eps = vec![1e-5, 1e-7];
    let mut files = Vec::new();
    while let Some(a) = args.next() {
        let mut val = || args.next().unwrap_or_else(|| panic!("{a} needs a value"));
        match a.as_str() {
            "--eiquadprog" => eiq = Some(val()),
            "--proxqp" => prox = Some(val()),
            "--json" => json = Some(val()),
            "--rounds" => rounds = val().parse().expect("--rounds N"),
            "--block" => block = val().parse().expect("--block B"),
            "--eps-abs" => {
                eps = val()
                    .split(',')
                    .map(|e| e.parse().expect("--eps-abs E[,E...]"))
                    .collect()
            }
            _ => files.push(a),
        }
    }
    let libs = [
        Peer::open(&eiq.expect("--eiquadprog LIB")),
        Peer::open(&prox.expect("--proxqp LIB")),
    ];
    // Solvers: ours, eiquadprog, then ProxQP once per tolerance.
    let mut names = vec!["wbc dense".to_string(), libs[0].name.clone()];
    let mut peer_of = vec![None, Some((0usize, 0.0f64))];
    for &e in &eps {
        names.push(format!("{} (eps_abs {e:e})", libs[1].name));
        peer_of.push(Some((1, e)));
    }
    let ns = names.len();
    let load0 = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let mut summary = Vec::new();
    let mut per_level_lines = Vec::new();
    println!(
        "| scene | solver | QP median µs | QP p99 µs | tick median µs | tick p99 µs | round medians µs (min–max) | own timer median µs | iterations median (max) | failures | max abs Δx vs wbc | wbc vs controller |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let ex: Export = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        drop(text);
        assert_eq!(ex.format, "wbc-qp-export/1", "{file}: unknown format");
        let probs: Vec<Problem> = ex
            .qps
            .into_iter()
            .map(|q| Problem {
                l: q.l.iter().map(|v| v.unwrap_or(f64::NEG_INFINITY)).collect(),
                u: q.u.iter().map(|v| v.unwrap_or(f64::INFINITY)).collect(),
                q,
            })
            .collect();
        // Ticks as index ranges of `probs` (levels of a tick are consecutive).
        let mut ticks: Vec<(usize, usize)> = Vec::new();
        for (i, p) in probs.iter().enumerate() {
            match ticks.last_mut() {
                Some((_, e)) if probs[*e - 1].q.tick == p.q.tick => *e = i + 1,
                _ => ticks.push((i, i + 1)),
            }
        }
        let nmax = probs.iter().map(|p| p.q.n).max().unwrap_or(0);
        let mut stats: Vec<Stats> = (0..ns).map(|_| Stats::default()).collect();
        let mut x = vec![0.0; nmax];
        let mut ours_x: Vec<Vec<f64>> = probs.iter().map(|p| vec![0.0; p.q.n]).collect();
        // Round 0: which solver solved which QP (agreement is taken over those only).
        let mut solved = vec![vec![false; probs.len()]; ns];
        let mut peer_x: Vec<Vec<Vec<f64>>> = (1..ns)
            .map(|_| probs.iter().map(|p| vec![0.0; p.q.n]).collect())
            .collect();
        for round in 0..rounds {
            // Fresh solvers, one per level, sized by the level's first QP.
            let mut solvers: Vec<Vec<Level>> = (0..ns)
                .map(|s| {
                    (0..ex.levels)
                        .map(|k| {
                            let p = &probs.iter().find(|p| p.q.level == k).expect("a level").q;
                            if let Some((lib, e)) = peer_of[s] {
                                let lib = &libs[lib];
                                // SAFETY: the library's constructor; freed in Drop.
                                let handle = unsafe {
                                    (lib.new)(p.n as c_int, p.m_eq as c_int, p.m_in as c_int, e)
                                };
                                Level::Peer { lib, handle }
                            } else {
                                let opts = DenseOptions {
                                    max_iter: ex.max_iterations,
                                    ..DenseOptions::default()
                                };
                                Level::Ours {
                                    qp: Box::new(QpProblem::new(p.n, p.m_eq, p.m_in)),
                                    backend: Box::new(DenseBackend::new(p.n, p.m_eq, p.m_in, opts)),
                                }
                            }
                        })
                        .collect()
                })
                .collect();
            let mut round_qp: Vec<Vec<f64>> = vec![Vec::new(); ns];
            for (b, chunk) in ticks.chunks(block).enumerate() {
                for o in 0..ns {
                    let s = (o + b + round) % ns;
                    for &(i0, i1) in chunk {
                        let mut tick_time = 0.0;
                        for i in i0..i1 {
                            let p = &probs[i];
                            let xs = &mut x[..p.q.n];
                            let r = solvers[s][p.q.level].solve(p, xs);
                            tick_time += r.wall;
                            let st = &mut stats[s];
                            st.per_qp.push(r.wall);
                            st.own.push(r.own);
                            st.iters.push(r.iters as f64);
                            let k = p.q.level;
                            if st.level_time.len() <= k {
                                st.level_time.resize(k + 1, Vec::new());
                                st.level_iters.resize(k + 1, Vec::new());
                            }
                            st.level_time[k].push(r.wall);
                            st.level_iters[k].push(r.iters as f64);
                            round_qp[s].push(r.wall);
                            if !r.ok {
                                st.failures += 1;
                                if round == 0 {
                                    eprintln!(
                                        "# {}: {} failed on tick {} level {} (status {}, {} iterations)",
                                        ex.scenario, names[s], p.q.tick, p.q.level, r.status, r.iters
                                    );
                                }
                            }
                            if round == 0 {
                                solved[s][i] = r.ok;
                                if s == 0 {
                                    ours_x[i].copy_from_slice(xs);
                                } else {
                                    peer_x[s - 1][i].copy_from_slice(xs);
                                }
                            }
                        }
                        stats[s].per_tick.push(tick_time);
                    }
                }
            }
            for s in 0..ns {
                let m = pct(&round_qp[s], 0.5);
                stats[s].round_medians.push(m);
            }
        }
        for (i, p) in probs.iter().enumerate() {
            if !solved[0][i] {
                continue;
            }
            stats[0].diff_vs_controller = stats[0]
                .diff_vs_controller
                .max(max_diff(&ours_x[i], &p.q.x));
            for s in (1..ns).filter(|&s| solved[s][i]) {
                let d = max_diff(&peer_x[s - 1][i], &ours_x[i]);
                stats[s].diff_vs_ours = stats[s].diff_vs_ours.max(d);
                let d = max_diff(&peer_x[s - 1][i], &p.q.x);
                stats[s].diff_vs_controller = stats[s].diff_vs_controller.max(d);
            }
        }
        for (s, st) in stats.iter().enumerate() {
            let per_level: Vec<String> = (0..st.level_time.len())
                .map(|k| {
                    format!(
                        "level {k}: median {:.1} µs, p99 {:.1} µs, iterations median {:.0} (max {:.0})",
                        pct(&st.level_time[k], 0.5),
                        pct(&st.level_time[k], 0.99),
                        pct(&st.level_iters[k], 0.5),
                        pct(&st.level_iters[k], 1.0)
                    )
                })
                .collect();
            per_level_lines.push(format!(
                "# {} {}: {}",
                ex.scenario,
                names[s],
                per_level.join("; ")
            ));
        }
        let exported_iters: Vec<f64> = probs.iter().map(|p| p.q.iterations as f64).collect();
        for (s, st) in stats.iter().enumerate() {
            let rm = &st.round_medians;
            let (lo, hi) = rm
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            println!(
                "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} ({:.1}–{:.1}) | {} | {:.0} ({:.0}) | {} | {} | {:.1e} |",
                ex.scenario,
                names[s],
                pct(&st.per_qp, 0.5),
                pct(&st.per_qp, 0.99),
                pct(&st.per_tick, 0.5),
                pct(&st.per_tick, 0.99),
                pct(rm, 0.5),
                lo,
                hi,
                if s >= 2 { format!("{:.1}", pct(&st.own, 0.5)) } else { "–".into() },
                pct(&st.iters, 0.5),
                pct(&st.iters, 1.0),
                st.failures,
                if s == 0 { "–".to_string() } else { format!("{:.1e}", st.diff_vs_ours) },
                st.diff_vs_controller,
            );
            summary.push(serde_json::json!({
                "scene": ex.scenario,
                "source": ex.source,
                "solver": names[s],
                "qps": probs.len(),
                "ticks": ticks.len(),
                "rounds": rounds,
                "qp_median_us": pct(&st.per_qp, 0.5),
                "qp_p99_us": pct(&st.per_qp, 0.99),
                "tick_median_us": pct(&st.per_tick, 0.5),
                "tick_p99_us": pct(&st.per_tick, 0.99),
                "round_medians_us": rm,
                "own_timer_median_us": pct(&st.own, 0.5),
                "iterations_median": pct(&st.iters, 0.5),
                "iterations_max": pct(&st.iters, 1.0),
                "failures": st.failures,
                "max_abs_diff_vs_wbc": st.diff_vs_ours,
                "max_abs_diff_vs_controller": st.diff_vs_controller,
            }));
        }
        eprintln!(
            "# {}: {} QPs ({} ticks × {} levels), sizes {}; exported controller iterations median {:.0} (max {:.0})",
            ex.scenario,
            probs.len(),
            ticks.len(),
            ex.levels,
            (0..ex.levels)
                .map(|k| {
                    let q = &probs.iter().find(|p| p.q.level == k).unwrap().q;
                    format!("level {k}: {}×{}eq×{}in", q.n, q.m_eq, q.m_in)
                })
                .collect::<Vec<_>>()
                .join(", "),
            pct(&exported_iters, 0.5),
            pct(&exported_iters, 1.0),
        );
    }
    for l in &per_level_lines {
        eprintln!("{l}");
    }
    let load1 = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    eprintln!(
        "# {rounds} rounds, blocks of {block} ticks, ProxQP eps_abs {eps:?}; load average before: {} after: {}",
        load0.split_whitespace().take(3).collect::<Vec<_>>().join(" "),
        load1.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    if let Some(path) = json {
        let doc = serde_json::json!({
            "rounds": rounds, "block": block, "proxqp_eps_abs": eps,
            "load_before": load0.trim(), "load_after": load1.trim(),
            "results": summary,
        });
        std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap())
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        eprintln!("# wrote {path}");
    }
}
