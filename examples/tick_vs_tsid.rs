//! Our control tick and TSID 1.10's, timed in one process in alternating blocks
//! (`scripts/bench_tick.sh`): TSID's C++ tick is `bench/tsid/bench.cpp`, built by
//! `scripts/bench_tsid.sh` into `libtsid_tick.so`, loaded here with dlopen.
//!
//! ```text
//! tick_vs_tsid --lib libtsid_tick.so --cfg DIR [--rounds R] [--ticks N] [--block B]
//! ```
//!
//! Per robot (TALOS, G1) three tick loops run side by side: ours (`examples/<robot>_tick.toml`,
//! as in `examples/tick_profile.rs`: standing, the CoM reference swaying sideways), TSID with
//! torso orientation and actuation bounds (the same problem as ours) and TSID base (two 6D
//! contacts, CoM, posture), each on its own state (bench/tsid/README.md). A round runs `N`
//! timed ticks of each TSID loop in blocks of `B` ticks, taking turns with blocks of our loop
//! that last about as long (`k·B` ticks, `k` the ratio of the TSID and our medians over the
//! warm-up: ~5, so ours gets ~`k·N` ticks), the order rotating from block to block; so the three
//! see the same machine load within a few milliseconds (`B` = 20: ~4 ms blocks). Printed per
//! round: the three medians and the ratios ours / TSID; then the median and the spread (min–max)
//! of the per-round ratios, and the split of our tick (dynamics / assembly and condensing /
//! solve, medians over all rounds).

#![allow(clippy::needless_range_loop)]

#[path = "../tests/common/mod.rs"]
mod common;

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::time::Instant;

use common::dl::Library;
use common::SwayingTick;
use wbc::compiler::robots::Robot;

type CreateFn = unsafe extern "C" fn(*const c_char, c_int, c_int, c_int) -> *mut c_void;
type RunFn = unsafe extern "C" fn(*mut c_void, c_int, *mut f64) -> c_int;
type DestroyFn = unsafe extern "C" fn(*mut c_void);
type ErrorFn = unsafe extern "C" fn() -> *const c_char;

/// The C functions of `libtsid_tick.so` (bench/tsid/bench.cpp).
struct Tsid {
    create: CreateFn,
    run: RunFn,
    destroy: DestroyFn,
    error: ErrorFn,
}

impl Tsid {
    fn open(path: &str) -> Tsid {
        let lib = Library::open(path);
        let sym = |s: &str| lib.symbol(s);
        // SAFETY: the library bench_tsid.sh builds from bench/tsid/bench.cpp, whose exported
        // functions have exactly these signatures.
        unsafe {
            Tsid {
                create: std::mem::transmute::<*mut c_void, CreateFn>(sym("tsid_tick_create")),
                run: std::mem::transmute::<*mut c_void, RunFn>(sym("tsid_tick_run")),
                destroy: std::mem::transmute::<*mut c_void, DestroyFn>(sym("tsid_tick_destroy")),
                error: std::mem::transmute::<*mut c_void, ErrorFn>(sym("tsid_tick_error")),
            }
        }
    }

    /// A TSID tick loop on `cfg` (integrated state, as bench_tsid.sh's default).
    fn bench(&self, cfg: &str, torso_bounds: bool) -> *mut c_void {
        let c = CString::new(cfg).unwrap();
        let tb = torso_bounds as c_int;
        // SAFETY: a NUL-terminated path; the handle is destroyed by the caller.
        let h = unsafe { (self.create)(c.as_ptr(), tb, tb, 0) };
        if h.is_null() {
            // SAFETY: the library's last error message, NUL-terminated.
            let e = unsafe { CStr::from_ptr((self.error)()) }.to_string_lossy();
            panic!("tsid_tick_create({cfg}): {e}");
        }
        h
    }

    /// Runs `n` ticks; appends their wall times (µs) to `out`.
    fn block(&self, h: *mut c_void, n: usize, buf: &mut Vec<f64>, out: &mut Vec<f64>) {
        buf.resize(6 * n, 0.0);
        // SAFETY: `buf` holds the 6 values per tick that tsid_tick_run writes.
        let rc = unsafe { (self.run)(h, n as c_int, buf.as_mut_ptr()) };
        assert_eq!(rc, 0, "tsid_tick_run failed");
        out.extend((0..n).map(|i| buf[6 * i]));
    }
}

fn median(v: &[f64]) -> f64 {
    pct(v, 0.5)
}

fn pct(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * p).round() as usize]
}

/// Runs `n` of our ticks (the load of examples/tick_profile.rs); appends wall times and the
/// split (µs).
fn our_block(ours: &mut SwayingTick, n: usize, t: &mut Vec<f64>, split: &mut [Vec<f64>; 3]) {
    for _ in 0..n {
        ours.sway();
        let t0 = Instant::now();
        let info = ours.step().expect("tick");
        t.push(t0.elapsed().as_secs_f64() * 1e6);
        split[0].push(info.dynamics_time * 1e6);
        split[1].push(info.assembly_time * 1e6);
        split[2].push(info.solve_time * 1e6);
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut lib, mut cfg) = (None, None);
    let (mut rounds, mut ticks, mut block) = (7usize, 2000usize, 20usize);
    while let Some(a) = args.next() {
        let mut val = || args.next().unwrap_or_else(|| panic!("{a} needs a value"));
        match a.as_str() {
            "--lib" => lib = Some(val()),
            "--cfg" => cfg = Some(val()),
            "--rounds" => rounds = val().parse().expect("--rounds R"),
            "--ticks" => ticks = val().parse().expect("--ticks N"),
            "--block" => block = val().parse().expect("--block B"),
            other => panic!("unknown argument {other}"),
        }
    }
    let tsid = Tsid::open(&lib.expect("--lib libtsid_tick.so"));
    let cfg = cfg.expect("--cfg DIR (bench_tsid.sh's cfg folder)");
    let only = std::env::var("WBC_ROBOT").ok();
    let load = || {
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "# {rounds} rounds of {ticks} timed TSID ticks per loop, blocks of {block} (ours: k·{block}); load {}",
        load()
    );
    for robot in Robot::ALL {
        if only.as_deref().is_some_and(|o| o != robot.name()) {
            continue;
        }
        let mut ours = SwayingTick::standing(robot);
        let path = format!("{cfg}/{}.cfg", robot.name());
        let tb = tsid.bench(&path, true);
        let base = tsid.bench(&path, false);
        let mut buf = Vec::new();
        // Warm-up: 500 ticks each; their medians set our block length.
        let (mut w_ours, mut w_tb, mut split) = (Vec::new(), Vec::new(), [vec![], vec![], vec![]]);
        our_block(&mut ours, 500, &mut w_ours, &mut split);
        tsid.block(tb, 500, &mut buf, &mut w_tb);
        tsid.block(base, 500, &mut buf, &mut Vec::new());
        let k = (median(&w_tb) / median(&w_ours)).round().max(1.0) as usize;
        let mut split: [Vec<f64>; 3] = [vec![], vec![], vec![]];
        let (mut r_tb, mut r_base, mut all_ours, mut all_tb) = (vec![], vec![], vec![], vec![]);
        for round in 0..rounds {
            let (mut t_ours, mut t_tb, mut t_base) = (vec![], vec![], vec![]);
            let mut b = 0;
            while t_tb.len() < ticks {
                let n = block.min(ticks - t_tb.len());
                for o in 0..3 {
                    match (o + b + round) % 3 {
                        0 => our_block(&mut ours, k * n, &mut t_ours, &mut split),
                        1 => tsid.block(tb, n, &mut buf, &mut t_tb),
                        _ => tsid.block(base, n, &mut buf, &mut t_base),
                    }
                }
                b += 1;
            }
            let (mo, mt, mb) = (median(&t_ours), median(&t_tb), median(&t_base));
            r_tb.push(mo / mt);
            r_base.push(mo / mb);
            if round == 0 {
                println!("{}: k = {k} (our block: {} ticks)", robot.name(), k * block);
            }
            println!(
                "{} round {}: wbc {:6.1} µs (p99 {:6.1}) | TSID torso+bounds {:6.1} µs (p99 {:6.1}) | TSID base {:6.1} µs | ratio {:.3} (vs base {:.3})",
                robot.name(),
                round + 1,
                mo,
                pct(&t_ours, 0.99),
                mt,
                pct(&t_tb, 0.99),
                mb,
                mo / mt,
                mo / mb
            );
            all_ours.extend(t_ours);
            all_tb.extend(t_tb);
        }
        let spread = |r: &[f64]| {
            let (lo, hi) = r
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            (median(r), lo, hi)
        };
        let (m, lo, hi) = spread(&r_tb);
        let (mb, lob, hib) = spread(&r_base);
        println!(
            "{}: ratio wbc / TSID torso+bounds median {m:.3} (rounds {lo:.3}–{hi:.3}, spread {:.1} %); vs TSID base {mb:.3} ({lob:.3}–{hib:.3}); wbc {:.1} µs (p99 {:.1}), TSID torso+bounds {:.1} µs (p99 {:.1}); wbc split dynamics {:.1} / assembly+condensing {:.1} / solve {:.1} µs (medians)",
            robot.name(),
            100.0 * (hi - lo) / m,
            median(&all_ours),
            pct(&all_ours, 0.99),
            median(&all_tb),
            pct(&all_tb, 0.99),
            median(&split[0]),
            median(&split[1]),
            median(&split[2]),
        );
        // SAFETY: handles of this library's tsid_tick_create, destroyed once.
        unsafe {
            (tsid.destroy)(tb);
            (tsid.destroy)(base);
        }
    }
    println!("# load after: {}", load());
}
