"""The Python bindings: compile, diagnostics, the step on NumPy arrays, bad input, retuning, the
program swap, and zero Rust allocations in the loop."""

from pathlib import Path

import numpy as np
import pytest

import wbc

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def program():
    return wbc.compile(str(EXAMPLES / "talos_balance.toml"))


def standing(ctl, program):
    return program.initial_q.copy(), np.zeros(ctl.nv)


def test_compile_error_carries_every_diagnostic(tmp_path):
    text = (EXAMPLES / "talos_balance.toml").read_text()
    bad = text.replace('frame = "left_sole_link"', 'frame = "left_sole_lnk"').replace(
        'frame = "torso_2_link"', 'frame = "torso_2_lnk"'
    )
    path = EXAMPLES / "_pytest_bad.toml"  # beside the original: the URDF path is relative
    path.write_text(bad)
    try:
        with pytest.raises(wbc.CompileError) as e:
            wbc.compile(str(path))
    finally:
        path.unlink()
    errors = [d for d in e.value.diagnostics if d.severity == "error"]
    assert len(errors) >= 2
    frame = next(d for d in errors if "left_sole_lnk" in d.message)
    assert frame.file.endswith("_pytest_bad.toml")
    assert frame.line > 0 and frame.col > 0 and frame.code.startswith("E")
    assert frame.hint and "left_sole_link" in frame.hint
    assert f":{frame.line}:{frame.col}: error[{frame.code}]" in str(e.value)


def test_unreadable_files_raise():
    with pytest.raises(wbc.CompileError):
        wbc.compile("/nonexistent/task.toml")
    with pytest.raises(ValueError):
        wbc.load("/nonexistent/program.json")


def test_step_returns_torques_views_and_info(program, tmp_path):
    ctl = wbc.Controller(program)
    q, v = standing(ctl, program)
    tau = ctl.tau
    assert tau.shape == (ctl.nj,) and not tau.flags.writeable
    assert ctl.step(q, v), ctl.error
    assert ctl.error is None and not ctl.safe
    assert np.all(np.isfinite(tau)) and np.abs(tau).max() > 1.0  # the view saw the step
    assert ctl.info.levels == 2
    out = np.empty(ctl.nj)
    assert ctl.step(q, v, out)
    np.testing.assert_array_equal(out, tau)
    forces = ctl.forces
    w = ctl.contact_wrench(ctl.contact("left_foot")) + ctl.contact_wrench(ctl.contact("right_foot"))
    assert forces.shape == (12,) and 800 < w[2] < 1100  # TALOS's weight on the soles
    # A program.json round trip gives the same controller.
    path = tmp_path / "talos.program.json"
    program.save(str(path))
    first, again = wbc.Controller(program), wbc.Controller(wbc.load(str(path)))
    assert first.step(q, v) and again.step(q, v)
    np.testing.assert_allclose(again.tau, first.tau, atol=1e-9)


def test_bad_input_is_an_error_not_a_crash(program):
    ctl = wbc.Controller(program)
    q, v = standing(ctl, program)
    with pytest.raises(ValueError):
        ctl.step(q[:-1], v)
    with pytest.raises(ValueError):
        ctl.step(q[::2].copy()[: ctl.nq // 2], v)
    with pytest.raises(ValueError):
        ctl.step(np.zeros(2 * ctl.nq)[::2], v)  # not contiguous
    with pytest.raises(TypeError):
        ctl.step(q.astype(np.float32), v)
    with pytest.raises(ValueError):
        ctl.step(q, v, np.empty(3))
    q_nan = q.copy()
    q_nan[10] = np.nan
    assert not ctl.step(q_nan, v)
    assert ctl.safe and ctl.error
    assert np.all(ctl.tau == 0.0)  # never a NaN command
    com = ctl.task("com")
    with pytest.raises(ValueError):
        ctl.set_reference(com, np.array([0.0, np.nan, 0.8]))
    with pytest.raises(ValueError):
        ctl.set_reference(com, np.zeros(2))
    with pytest.raises(KeyError):
        ctl.task("no_such_task")
    with pytest.raises(IndexError):
        ctl.set_contact_active(99, False)
    with pytest.raises(ValueError):
        ctl.set_task_weight(com, -np.ones(3))


def test_retuned_gains_and_weights_change_the_command(program):
    ctl = wbc.Controller(program)
    q, v = standing(ctl, program)
    assert ctl.step(q, v)
    com = ctl.task("com")
    ref = ctl.reference(com)
    ref[1] += 0.02
    ctl.set_reference(com, ref)
    assert ctl.step(q, v)
    before = ctl.vdot.copy()
    ctl.set_task_gains(com, np.full(3, 40.0), np.full(3, 2 * 40.0**0.5))
    assert ctl.step(q, v)
    after = ctl.vdot.copy()
    # The base's lateral acceleration follows the CoM's PD term: 4x the stiffness, ~4x the pull.
    assert abs(after[1]) > 3.0 * abs(before[1]) > 0
    ctl.set_contact_friction(ctl.contact("left_foot"), 0.5)
    ctl.set_task_weight(ctl.task("posture"), np.full(ctl.nj, 1e-2))
    assert ctl.step(q, v)


def test_swap_of_a_recompiled_program_and_refusal_of_another_structure(program):
    ctl = wbc.Controller(program)
    q, v = standing(ctl, program)
    assert ctl.step(q, v)
    before = wbc.allocations()
    ctl.swap(wbc.compile(str(EXAMPLES / "talos_balance.toml")))
    # (compiling allocates; the swap and the step after it are counted below)
    recompiled = wbc.compile(str(EXAMPLES / "talos_balance.toml"))
    before = wbc.allocations()
    ctl.swap(recompiled)
    assert ctl.step(q, v)
    assert wbc.allocations() - before == 0
    with pytest.raises(ValueError, match="not swappable"):
        ctl.swap(wbc.compile(str(EXAMPLES / "talos_single_support.toml")))


def test_the_loop_allocates_nothing_in_rust(program):
    ctl = wbc.Controller(program)
    q, v = standing(ctl, program)
    com = ctl.task("com")
    assert ctl.step(q, v)
    c0 = ctl.reference(com)
    ref, vel, acc = c0.copy(), np.zeros(3), np.zeros(3)
    out = np.empty(ctl.nj)
    before = wbc.allocations()
    for i in range(500):
        t = i * ctl.dt
        ref[1] = c0[1] + 0.02 * np.sin(np.pi * t)
        ctl.set_reference(com, ref, vel, acc)
        assert ctl.step(q, v, out)
    assert wbc.allocations() - before == 0


def test_run_scenario_runs_the_closed_loop_and_writes_its_page(tmp_path):
    r = wbc.run_scenario(str(ROOT / "scenarios/talos_stand_sway.toml"), short=True, out=str(tmp_path))
    assert r.passed and not r.fell, r.text
    n = r.t.size
    assert n > 2000 and r.com.shape == (n, 3) and r.com_ref.shape == (n, 3)
    assert r.tau.shape == (n, len(r.joint_names))
    # The CoM follows its swaying reference (the scenario's bound is 5 mm RMS).
    rms = np.sqrt(np.mean(np.sum((r.com - r.com_ref) ** 2, axis=1)))
    assert rms < 0.005 and 0 < r.metrics["com_rms"] < 0.005
    assert np.ptp(r.com_ref[:, 1]) > 0.02  # it did sway
    assert all(ok for (_, _, _, ok) in r.criteria) and "| criterion |" in r.text
    page = tmp_path / "talos_stand_sway" / "report.html"
    assert str(page) in r.files and "<table" in page.read_text()


def test_run_scenario_reports_a_missing_file():
    with pytest.raises(RuntimeError, match="no_such_scenario.toml"):
        wbc.run_scenario(str(ROOT / "scenarios/no_such_scenario.toml"))
