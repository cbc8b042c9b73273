#!/usr/bin/env python3
"""TSID 1.10 whole-body inverse-dynamics tick, timed in C++ and in Python in one process.

Sub-commands (run by scripts/bench_tsid.sh):

  setup DIR            write DIR/<robot>.cfg (URDF, frames, sole corners, standing q0) for bench.cpp
  run --lib SO --cfg DIR [options]
                       build every (robot, variant) twice, in C++ (bench.cpp as libtsid_tick.so,
                       through ctypes) and in Python (the tsid bindings), run them in interleaved
                       blocks, print one line per (robot, variant, language), write the JSON

Problem (same for both languages, see README.md): free-flyer robot standing on two Contact6d feet
(4 sole corners each, normal +z, mu 0.3, fmin 5 N, fmax 1000 N, force regularisation weight 1e-5,
contact motion as equality constraints), CoM task (kp 10, kd 2 sqrt(kp), weight 1), posture task
(kp 5, weight 1e-3), optional torso orientation task (TaskSE3Equality, angular mask, kp 50, weight 1)
and actuation bounds (URDF effort, hard constraint), solved with SolverHQuadProgFast (eiquadprog-fast).
"""

import argparse
import ctypes
import json
import math
import os
import platform
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore", category=RuntimeWarning)  # duplicate boost converter notices

import pinocchio as pin  # noqa: E402
import tsid  # noqa: E402

MU = 0.3
FMIN = 5.0
FMAX = 1000.0
W_FORCE_REG = 1e-5
KP_CONTACT = 10.0
KP_COM, W_COM = 10.0, 1.0
KP_TORSO, W_TORSO = 50.0, 1.0
KP_POSTURE, W_POSTURE = 5.0, 1e-3
W_ACT_BOUNDS = 1.0
DT = 1e-3

VARIANTS = {
    # name: (torso orientation task, actuation bounds)
    "base": (False, False),
    "torso_bounds": (True, True),
}


def robots(robots_dir):
    """The two robots: URDF, frames, sole rectangle (in the foot frame) and standing q0 recipe."""
    return {
        "talos": dict(
            urdf=os.path.join(robots_dir, "talos_data/robots/talos_reduced.urdf"),
            srdf=os.path.join(robots_dir, "talos_data/srdf/talos.srdf"),
            left="left_sole_link",
            right="right_sole_link",
            torso="torso_2_link",
            sole=(-0.10, 0.10, -0.065, 0.065, 0.0),  # x min, x max, y min, y max, z
        ),
        "g1": dict(
            urdf=os.path.join(robots_dir, "g1_description/urdf/g1_29dof_rev_1_0.urdf"),
            left="left_ankle_roll_link",
            right="right_ankle_roll_link",
            torso="torso_link",
            sole=(-0.05, 0.12, -0.03, 0.03, -0.035),
            joints={
                **{f"{s}_hip_pitch_joint": -0.312 for s in ("left", "right")},
                **{f"{s}_knee_joint": 0.669 for s in ("left", "right")},
                **{f"{s}_ankle_pitch_joint": -0.363 for s in ("left", "right")},
                **{f"{s}_elbow_joint": 0.6 for s in ("left", "right")},
            },
        ),
    }


def sole_points(sole):
    """3x4 matrix of the sole corners in the foot frame (columns)."""
    x0, x1, y0, y1, z = sole
    return np.array([[x0, x0, x1, x1], [y0, y1, y0, y1], [z, z, z, z]], dtype=float)


def standing_q0(name, r):
    """Standing configuration: TALOS half_sitting from the SRDF; G1 from the joint recipe with the
    base lowered so the lowest sole corner is at z = 0 (base orientation identity)."""
    model = pin.buildModelFromUrdf(r["urdf"], pin.JointModelFreeFlyer())
    if "srdf" in r:
        pin.loadReferenceConfigurations(model, r["srdf"], False)
        return model, np.array(model.referenceConfigurations["half_sitting"])
    q = pin.neutral(model)
    for jn, val in r["joints"].items():
        jid = model.getJointId(jn)
        assert jid < model.njoints, jn
        q[model.joints[jid].idx_q] = val
    q[2] = 0.0
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    pts = sole_points(r["sole"])
    zmin = math.inf
    for fn in (r["left"], r["right"]):
        M = data.oMf[model.getFrameId(fn)]
        for k in range(4):
            zmin = min(zmin, (M.act(pts[:, k]))[2])
    q[2] = -zmin
    return model, q


def cmd_setup(args):
    os.makedirs(args.dir, exist_ok=True)
    for name, r in robots(args.robots).items():
        _, q0 = standing_q0(name, r)
        path = os.path.join(args.dir, f"{name}.cfg")
        with open(path, "w") as f:
            f.write(f"name {name}\nurdf {r['urdf']}\nleft {r['left']}\nright {r['right']}\n")
            f.write(f"torso {r['torso']}\nsole {' '.join(repr(float(x)) for x in r['sole'])}\n")
            f.write("q0 " + " ".join(repr(float(x)) for x in q0) + "\n")
        print(f"[bench_tsid] wrote {path}", file=sys.stderr)


class Tick:
    """One TSID formulation + solver for a robot and a variant."""

    def __init__(self, r, q0, robots_dir, torso, bounds):
        self.robot = tsid.RobotWrapper(r["urdf"], [robots_dir], pin.JointModelFreeFlyer(), False)
        robot = self.robot
        model = robot.model()
        self.model = model
        self.q0 = q0.copy()
        na = robot.na
        self.formulation = tsid.InverseDynamicsFormulationAccForce("tsid", robot, False)
        form = self.formulation
        v0 = np.zeros(robot.nv)
        form.computeProblemData(0.0, q0, v0)
        data = form.data()

        pts = sole_points(r["sole"])
        normal = np.array([0.0, 0.0, 1.0])
        self.contacts = []
        for side in ("left", "right"):
            fn = r[side]
            c = tsid.Contact6d(f"contact_{side}", robot, fn, pts, normal, MU, FMIN, FMAX)
            c.setKp(KP_CONTACT * np.ones(6))
            c.setKd(2.0 * math.sqrt(KP_CONTACT) * np.ones(6))
            c.setReference(robot.framePosition(data, model.getFrameId(fn)))
            form.addRigidContact(c, W_FORCE_REG)  # motion as a level-0 equality
            self.contacts.append(c)

        self.com_task = tsid.TaskComEquality("task-com", robot)
        self.com_task.setKp(KP_COM * np.ones(3))
        self.com_task.setKd(2.0 * math.sqrt(KP_COM) * np.ones(3))
        form.addMotionTask(self.com_task, W_COM, 1, 0.0)
        self.com_ref = np.array(robot.com(data))
        self.traj_com = tsid.TrajectoryEuclidianConstant("traj-com", self.com_ref)
        self.com_task.setReference(self.traj_com.computeNext())

        self.posture_task = tsid.TaskJointPosture("task-posture", robot)
        self.posture_task.setKp(KP_POSTURE * np.ones(na))
        self.posture_task.setKd(2.0 * math.sqrt(KP_POSTURE) * np.ones(na))
        form.addMotionTask(self.posture_task, W_POSTURE, 1, 0.0)
        self.traj_posture = tsid.TrajectoryEuclidianConstant("traj-posture", q0[7:])
        self.posture_task.setReference(self.traj_posture.computeNext())

        if torso:
            self.torso_task = tsid.TaskSE3Equality("task-torso", robot, r["torso"])
            self.torso_task.setKp(KP_TORSO * np.ones(6))
            self.torso_task.setKd(2.0 * math.sqrt(KP_TORSO) * np.ones(6))
            self.torso_task.setMask(np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]))
            form.addMotionTask(self.torso_task, W_TORSO, 1, 0.0)
            H = robot.framePosition(data, model.getFrameId(r["torso"]))
            self.traj_torso = tsid.TrajectorySE3Constant("traj-torso", H)
            self.torso_task.setReference(self.traj_torso.computeNext())

        if bounds:
            tau_max = np.array(model.effortLimit[-na:])
            self.bounds_task = tsid.TaskActuationBounds("task-actuation-bounds", robot)
            self.bounds_task.setBounds(-tau_max, tau_max)
            form.addActuationTask(self.bounds_task, W_ACT_BOUNDS, 0, 0.0)

        self.solver = tsid.SolverHQuadProgFast("qp-solver")
        self.solver.resize(form.nVar, form.nEq, form.nIn)
        self.sizes = dict(variables=int(form.nVar), equalities=int(form.nEq),
                          inequalities=int(form.nIn))

        self.fixed = False
        self.q = self.q0.copy()
        self.v = np.zeros(model.nv)
        self.t = 0.0
        self.ticks = 0
        self.tau0 = None
        self.failures = 0
        self.max_dv = 0.0

    def block(self, n, out=None):
        """Run n ticks; if out is given (n x 5), record per tick: tick, problem, solve,
        actuator forces (wall, µs) and the tick's thread CPU time (µs)."""
        form, solver, model = self.formulation, self.solver, self.model
        clock, cpu_clock = time.perf_counter_ns, time.thread_time_ns
        q, v, t = self.q, self.v, self.t
        for i in range(n):
            cpu0 = cpu_clock()
            c0 = clock()
            hqp = form.computeProblemData(t, q, v)
            c1 = clock()
            sol = solver.solve(hqp)
            c2 = clock()
            tau = form.getActuatorForces(sol)
            c3 = clock()
            cpu1 = cpu_clock()
            if out is not None:
                out[i] = (c3 - c0, c1 - c0, c2 - c1, c3 - c2, cpu1 - cpu0)
            if sol.status != 0:
                self.failures += 1
            dv = form.getAccelerations(sol)
            if self.ticks == 0:
                self.tau0 = np.array(tau)
            self.ticks += 1
            self.max_dv = max(self.max_dv, float(np.max(np.abs(dv))))
            if not self.fixed:
                v = v + DT * dv
                q = pin.integrate(model, q, DT * v)
                t += DT
        self.q, self.v, self.t = q, v, t
        if out is not None:
            out[:n] /= 1e3

    def info(self):
        return dict(failures=self.failures, max_abs_dv=self.max_dv,
                    com_error_end_m=float(np.linalg.norm(
                        self.robot.com(self.formulation.data()) - self.com_ref)),
                    base_drift_end_m=float(np.linalg.norm(self.q[:3] - self.q0[:3])))


class CppTick:
    """The same tick in C++ (bench.cpp, built as libtsid_tick.so), driven through ctypes."""

    COLS = 6  # tick, problem, solve, actuator forces, thread CPU (µs), iterations
    PROBE_COLS = 3  # standalone eiquadprog solve (µs), its iterations, its active-set size

    def __init__(self, lib, cfg, torso, bounds, fixed):
        self.lib = lib
        self.h = lib.tsid_tick_create(cfg.encode(), int(torso), int(bounds), int(fixed))
        if not self.h:
            raise RuntimeError(f"tsid_tick_create({cfg}): {lib.tsid_tick_error().decode()}")

    def block(self, n, out=None):
        ptr = None
        if out is not None:
            assert out.dtype == np.float64 and out.flags.c_contiguous
            assert out.shape == (n, self.COLS)
            ptr = out.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        if self.lib.tsid_tick_run(self.h, n, ptr) != 0:
            raise RuntimeError(f"tsid_tick_run: {self.lib.tsid_tick_error().decode()}")

    def probe(self, n, out):
        assert out.dtype == np.float64 and out.flags.c_contiguous
        assert out.shape == (n, self.PROBE_COLS)
        ptr = out.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        if self.lib.tsid_tick_probe(self.h, n, ptr) != 0:
            raise RuntimeError(f"tsid_tick_probe: {self.lib.tsid_tick_error().decode()}")

    def info(self):
        buf = (ctypes.c_double * 12)()
        self.lib.tsid_tick_info(self.h, buf)
        i = list(buf)
        tau0 = (ctypes.c_double * 64)()
        k = self.lib.tsid_tick_tau0(self.h, tau0, 64)
        return dict(qp=dict(variables=int(i[0]), equalities=int(i[1]), inequalities=int(i[2]),
                            eiquadprog_ce_rows=int(i[3]), eiquadprog_ci_rows=int(i[4])),
                    failures=int(i[6]), max_abs_dv=i[7], standalone_eiquadprog_max_x_diff=i[8],
                    com_error_end_m=i[9], base_drift_end_m=i[10],
                    tau0=np.array(list(tau0)[:k]))

    def close(self):
        if self.h:
            self.lib.tsid_tick_destroy(self.h)
            self.h = None


def load_lib(path):
    lib = ctypes.CDLL(path)
    lib.tsid_tick_error.restype = ctypes.c_char_p
    lib.tsid_tick_create.restype = ctypes.c_void_p
    lib.tsid_tick_create.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_int, ctypes.c_int]
    lib.tsid_tick_run.restype = ctypes.c_int
    lib.tsid_tick_run.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_double)]
    lib.tsid_tick_probe.restype = ctypes.c_int
    lib.tsid_tick_probe.argtypes = lib.tsid_tick_run.argtypes
    lib.tsid_tick_info.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)]
    lib.tsid_tick_tau0.restype = ctypes.c_int
    lib.tsid_tick_tau0.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_int]
    lib.tsid_tick_destroy.argtypes = [ctypes.c_void_p]
    return lib


def stats(x):
    x = np.asarray(x, dtype=float)
    return dict(median=float(np.median(x)), p99=float(np.percentile(x, 99)),
                p10=float(np.percentile(x, 10)), mean=float(np.mean(x)), min=float(np.min(x)))


def loadavg():
    try:
        with open("/proc/loadavg") as f:
            return [float(v) for v in f.read().split()[:3]]
    except OSError:
        return None



def fmt(robot, variant, d):
    line = (f"tsid {robot} {variant} median_us={d['tick_us']['median']:.1f} "
            f"p99_us={d['tick_us']['p99']:.1f} problem_us={d['problem_us']['median']:.1f} "
            f"solve_us={d['solve_us']['median']:.1f} "
            f"cpu_p99_us={d['tick_thread_cpu_us']['p99']:.1f}")
    if "eiquadprog_us" in d:
        line += f" eiquadprog_us={d['eiquadprog_us']['median']:.1f}"
    if "iterations" in d:
        line += f" iters={d['iterations']['median']:g}"
    q = d["qp"]
    line += f" qp={q['variables']}x{q['equalities']}x{q['inequalities']}"
    return line


def cmd_run(args):
    rs = robots(args.robots)
    lib = load_lib(args.lib) if args.lib else None
    mode = "fixed" if args.fixed else "integrate"
    setups = []
    for name in args.robot:
        _, q0 = standing_q0(name, rs[name])
        for variant in args.variant:
            torso, bounds = VARIANTS[variant]
            py = Tick(rs[name], q0, args.robots, torso, bounds)
            py.fixed = args.fixed
            cpp = None
            if lib is not None:
                cpp = CppTick(lib, os.path.join(args.cfg, f"{name}.cfg"), torso, bounds, args.fixed)
            setups.append(dict(robot=name, variant=variant, py=py, cpp=cpp,
                               py_rec=np.empty((args.ticks, 5)),
                               cpp_rec=np.empty((args.ticks, CppTick.COLS)),
                               probe_rec=[]))
    load_before = loadavg()
    t_start = time.time()
    # Warm-up, then the timed ticks in interleaved blocks: every (robot, variant, language) runs
    # `block` ticks in turn, so that all of them see the same mix of machine load.
    for st in setups:
        if st["cpp"]:
            st["cpp"].block(args.warmup)
        st["py"].block(args.warmup)
    done, rnd = 0, 0
    while done < args.ticks:
        n = min(args.block, args.ticks - done)
        for st in setups:
            runs = [lambda st=st: st["py"].block(n, st["py_rec"][done:done + n])]
            if st["cpp"]:
                runs.append(lambda st=st: st["cpp"].block(n, st["cpp_rec"][done:done + n]))
            if rnd % 2:
                runs.reverse()
            for r in runs:
                r()
            if st["cpp"]:
                m = max(1, n // 5)
                st["probe_rec"].append(np.empty((m, CppTick.PROBE_COLS)))
                st["cpp"].probe(m, st["probe_rec"][-1])
        done += n
        rnd += 1
    elapsed = time.time() - t_start
    load_after = loadavg()

    results = []
    for st in setups:
        common = dict(robot=st["robot"], variant=st["variant"], mode=mode, ticks=args.ticks,
                      warmup=args.warmup, block=args.block)
        c = None
        if st["cpp"]:
            rec, info = st["cpp_rec"], st["cpp"].info()
            probe = np.concatenate(st["probe_rec"])
            c = dict(common, impl="cpp", qp=info["qp"],
                     tick_us=stats(rec[:, 0]), problem_us=stats(rec[:, 1]),
                     solve_us=stats(rec[:, 2]), actuator_forces_us=stats(rec[:, 3]),
                     tick_thread_cpu_us=stats(rec[:, 4]), iterations=stats(rec[:, 5]),
                     eiquadprog_us=stats(probe[:, 0]), eiquadprog_probes=len(probe),
                     eiquadprog_iterations=stats(probe[:, 1]),
                     active_set_size=stats(probe[:, 2]),
                     **{k: v for k, v in info.items() if k not in ("qp", "tau0")})
            c["retrieve_qp_data_us_estimate"] = (c["solve_us"]["median"]
                                                 - c["eiquadprog_us"]["median"])
            c["iterations"]["max"] = float(np.max(rec[:, 5]))
            c["active_set_size"]["max"] = float(np.max(probe[:, 2]))
            results.append(c)
            print(fmt(st["robot"], st["variant"], c), flush=True)
        rec, py = st["py_rec"], st["py"]
        d = dict(common, impl="python", qp=py.sizes,
                 tick_us=stats(rec[:, 0]), problem_us=stats(rec[:, 1]),
                 solve_us=stats(rec[:, 2]), actuator_forces_us=stats(rec[:, 3]),
                 tick_thread_cpu_us=stats(rec[:, 4]), **py.info())
        if c is not None:
            # Python overhead: Python minus C++, per tick and per call, on the medians and on the
            # 10th percentiles.
            parts = dict(tick="tick_us", problem="problem_us", solve="solve_us",
                         actuator_forces="actuator_forces_us")
            for key, stat in (("python_overhead_us", "median"), ("python_overhead_p10_us", "p10")):
                d[key] = {k: d[f][stat] - c[f][stat] for k, f in parts.items()}
            d["tau0_max_abs_diff_vs_cpp"] = float(np.max(np.abs(py.tau0 - info["tau0"])))
        results.append(d)
        print(fmt(st["robot"], st["variant"] + ".py", d), flush=True)
        if c is not None:
            o, o10 = d["python_overhead_us"], d["python_overhead_p10_us"]
            print(f"# {st['robot']} {st['variant']}: python - c++: tick {o['tick']:.1f} us "
                  f"(problem {o['problem']:.1f}, solve {o['solve']:.1f}, "
                  f"tau {o['actuator_forces']:.1f}); p10 {o10['tick']:.1f} us; "
                  f"|tau0 py - cpp|max = {d['tau0_max_abs_diff_vs_cpp']:.1e}", file=sys.stderr)
    for st in setups:
        if st["cpp"]:
            st["cpp"].close()

    out = dict(
        what=("TSID 1.10.0 tick: computeProblemData + SolverHQuadProgFast.solve + "
              "getActuatorForces, C++ (libtsid_tick.so) and Python in one process, "
              "interleaved blocks"),
        units="us", mode=mode, dt_s=DT, ticks=args.ticks, warmup=args.warmup, block=args.block,
        params=dict(mu=MU, fmin_N=FMIN, fmax_N=FMAX, force_reg_weight=W_FORCE_REG,
                    kp_contact=KP_CONTACT, kp_com=KP_COM, w_com=W_COM, kp_torso=KP_TORSO,
                    w_torso=W_TORSO, kp_posture=KP_POSTURE, w_posture=W_POSTURE,
                    kd="2*sqrt(kp)", actuation_bounds="URDF effort, priority 0 (hard)"),
        versions=dict(tsid="1.10.0", pinocchio=pin.__version__, numpy=np.__version__,
                      python=platform.python_version()),
        omp_num_threads=os.environ.get("OMP_NUM_THREADS"),
        loadavg_before=load_before, loadavg_after=load_after, elapsed_s=elapsed,
        results=results,
    )
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump(out, f, indent=1)
    print(f"[bench_tsid] wrote {args.json} (load {load_before} -> {load_after})", file=sys.stderr)
    if any(r["failures"] for r in results):
        print("[bench_tsid] some QPs did not solve (see 'failures' in the JSON)", file=sys.stderr)
        return 1
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("setup", help="write the robot setups for the C++ side")
    s.add_argument("dir")
    s.add_argument("--robots", required=True, help="example-robot-data robots/ folder")
    r = sub.add_parser("run", help="time the tick (C++ via --lib, and Python)")
    r.add_argument("--robots", required=True, help="example-robot-data robots/ folder")
    r.add_argument("--lib", help="libtsid_tick.so built from bench.cpp (omit: Python only)")
    r.add_argument("--cfg", help="folder written by `setup` (needed with --lib)")
    r.add_argument("--ticks", type=int, default=5000, help="timed ticks per robot and variant")
    r.add_argument("--warmup", type=int, default=500)
    r.add_argument("--block", type=int, default=100, help="ticks per interleaved block")
    r.add_argument("--fixed", action="store_true",
                   help="keep q, v fixed at the standing state instead of integrating")
    r.add_argument("--robot", nargs="+", default=["talos", "g1"], choices=["talos", "g1"])
    r.add_argument("--variant", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    r.add_argument("--json", required=True)
    args = p.parse_args()
    if args.cmd == "setup":
        return cmd_setup(args)
    if args.lib and not args.cfg:
        p.error("--lib needs --cfg")
    if args.ticks < 1 or args.block < 1 or args.warmup < 0:
        p.error("--ticks and --block must be >= 1, --warmup >= 0")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return cmd_run(args)


if __name__ == "__main__":
    sys.exit(main() or 0)
