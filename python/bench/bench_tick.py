"""Per-tick cost of the Python call: `Controller.step` from a Python loop against the same ticks
timed inside Rust (`Controller.time_steps`), interleaved in blocks, on examples/talos_tick.toml
(the problem of bench/tsid's "torso_bounds" variant) at the standing state.

    python python/bench/bench_tick.py [--ticks N] [--block B] [--json out.json]
"""
import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

import wbc

ROOT = Path(__file__).resolve().parents[2]
ap = argparse.ArgumentParser()
ap.add_argument("--ticks", type=int, default=20000)
ap.add_argument("--block", type=int, default=200)
ap.add_argument("--task", default=str(ROOT / "examples/talos_tick.toml"))
ap.add_argument("--json")
a = ap.parse_args()

program = wbc.compile(a.task)
ctl = wbc.Controller(program)
q, v = program.initial_q.copy(), np.zeros(ctl.nv)
out = np.empty(ctl.nj)
assert ctl.step(q, v), ctl.error
ctl.time_steps(q, v, 1000)  # warm-up
clock = time.perf_counter_ns
rust, py, py_out = [], [], []
for _ in range(a.ticks // a.block):
    rust.append(ctl.time_steps(q, v, a.block))
    block = np.empty(a.block)
    for i in range(a.block):
        t0 = clock()
        ctl.step(q, v)
        block[i] = clock() - t0
    py.append(block)
    block = np.empty(a.block)
    for i in range(a.block):
        t0 = clock()
        ctl.step(q, v, out)
        block[i] = clock() - t0
    py_out.append(block)
# The timer itself: two perf_counter_ns calls back to back.
timer = np.empty(10000)
for i in range(timer.size):
    t0 = clock()
    timer[i] = clock() - t0
# Paired estimate, robust to the machine's load drifting between blocks: per block, the median
# Python tick minus the median Rust tick of the block just before it; then the median of those.
paired = np.median([np.median(p) - np.median(r) for r, p in zip(rust, py)]) / 1e3
rust, py, py_out = (np.concatenate(x) / 1e3 for x in (rust, py, py_out))
stats = lambda x: {"median_us": float(np.median(x)), "p99_us": float(np.percentile(x, 99))}
res = {
    "task": os.path.relpath(a.task, ROOT),
    "ticks": int(rust.size),
    "rust": stats(rust),
    "python_step": stats(py),
    "python_step_tau_out": stats(py_out),
    "timer_us": float(np.median(timer) / 1e3),
    "load": os.getloadavg(),
}
res["overhead_median_us"] = res["python_step"]["median_us"] - res["rust"]["median_us"]
res["overhead_p99_us"] = res["python_step"]["p99_us"] - res["rust"]["p99_us"]
res["overhead_paired_median_us"] = float(paired)
for k in ("rust", "python_step", "python_step_tau_out"):
    print(f"{k:22s} median {res[k]['median_us']:7.2f} us   p99 {res[k]['p99_us']:7.2f} us")
print(f"python overhead: median {res['overhead_median_us']:.2f} us, p99 {res['overhead_p99_us']:.2f} us, "
      f"paired per block {res['overhead_paired_median_us']:.2f} us "
      f"(timer pair {res['timer_us']:.3f} us; load {res['load'][0]:.1f})")
if a.json:
    Path(a.json).write_text(json.dumps(res, indent=1))
