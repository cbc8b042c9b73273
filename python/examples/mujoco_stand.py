"""TALOS stands and sways its CoM ±2 cm in MuJoCo (official `mujoco` bindings), torque-controlled
by wbc at 1 kHz. The plant is examples/plants/talos_nontwin.xml (armature, friction, a backpack
the controller does not know). Usage: python python/examples/mujoco_stand.py [seconds]"""
import sys
from pathlib import Path

import mujoco
import numpy as np

import wbc

ROOT = Path(__file__).resolve().parents[2]
program = wbc.compile(str(ROOT / "examples/talos_balance.toml"))
ctl = wbc.Controller(program)
m = mujoco.MjModel.from_xml_path(str(ROOT / "examples/plants/talos_nontwin.xml"))
d = mujoco.MjData(m)
jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in ctl.joint_names]
qadr, vadr = m.jnt_qposadr[jid], m.jnt_dofadr[jid]
act = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in ctl.joint_names]
q, v, R = program.initial_q.copy(), np.zeros(ctl.nv), np.zeros(9)
d.qpos[:3], d.qpos[3:7], d.qpos[qadr] = q[:3], np.roll(q[3:7], 1), q[7:]  # xyzw -> wxyz
com, tau = ctl.task("com"), ctl.tau
substeps = round(ctl.dt / m.opt.timestep)
err, failures, seconds = [], 0, float(sys.argv[1]) if len(sys.argv) > 1 else 4.0
for i in range(round(seconds / ctl.dt)):
    q[:3], q[3:7], q[7:] = d.qpos[:3], np.roll(d.qpos[3:7], -1), d.qpos[qadr]  # wxyz -> xyzw
    mujoco.mju_quat2Mat(R, d.qpos[3:7])
    v[:3], v[3:6], v[6:] = R.reshape(3, 3).T @ d.qvel[:3], d.qvel[3:6], d.qvel[vadr]
    if i == 0:
        ctl.step(q, v)
        c0 = ctl.reference(com)
    t, w = i * ctl.dt, np.pi
    ref = c0 + [0.0, 0.02 * np.sin(w * t), 0.0]
    ctl.set_reference(com, ref, np.array([0, 0.02 * w * np.cos(w * t), 0]),
                      np.array([0, -0.02 * w * w * np.sin(w * t), 0]))
    failures += not ctl.step(q, v)
    d.ctrl[act] = tau
    for _ in range(substeps):
        mujoco.mj_step(m, d)
    err.append(np.linalg.norm(ctl.task_error(com)))
err = np.array(err[500:]) * 1e3
fell = d.qpos[2] < 0.7
print(f"{seconds:.0f} s: CoM error RMS {np.sqrt(np.mean(err**2)):.2f} mm, max {err.max():.2f} mm; "
      f"base height {d.qpos[2]:.3f} m; failed ticks {failures}; fell: {'yes' if fell else 'no'}")
sys.exit(1 if fell or failures else 0)
