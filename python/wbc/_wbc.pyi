"""wbc: a declarative whole-body controller for humanoid robots.

Compile a task file, run the controller on NumPy arrays, retune it live::

    import numpy as np, wbc
    program = wbc.compile("examples/talos_balance.toml")   # raises wbc.CompileError
    ctl = wbc.Controller(program)
    com = ctl.task("com")
    q, v = program.initial_q, np.zeros(ctl.nv)
    tau = ctl.tau                      # read-only view, updated by every step
    while True:
        ctl.set_reference(com, com_ref, com_vel, com_acc)
        if not ctl.step(q, v):          # False: tau holds the safe command
            log(ctl.error)
        send(tau)

Quaternions are ``[x y z w]`` everywhere. ``q = [x y z, qx qy qz qw, joints]``,
``v = [v_lin, omega (base frame), joint rates]``.
"""

from typing import Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

Array = npt.NDArray[np.float64]

class CompileError(ValueError):
    """A task file that does not compile. ``str(e)`` is the rendered report (every error with
    ``file:line:col``, the offending text and its hint); ``e.diagnostics`` the list."""

    diagnostics: List["Diagnostic"]

class Diagnostic:
    """One finding of the compiler."""

    severity: str
    """``"error"`` or ``"warning"``."""
    code: str
    """Stable code, e.g. ``"E101"``."""
    message: str
    file: Optional[str]
    line: Optional[int]
    """One-based."""
    col: Optional[int]
    """One-based, in characters."""
    label: Optional[str]
    hint: Optional[str]

class Program:
    """A compiled program (``compile`` or ``load``)."""

    @property
    def dt(self) -> float:
        """The control period (s)."""
    @property
    def mass(self) -> float:
        """The robot's total mass (kg), from its URDF."""
    @property
    def initial_q(self) -> Array:
        """The compiler's initial state (spec posture, active soles flat on z = 0) for a compiled
        task file; the neutral configuration for a loaded ``program.json``. A copy."""
    def save(self, path: str) -> None:
        """Writes the program as ``program.json`` (what ``wbc-compile -o`` writes)."""

def compile(path: str) -> Program:
    """Compiles and checks a task file as ``wbc-compile`` does (compile, dry first tick).

    Raises ``CompileError`` with every error."""

def load(path: str) -> Program:
    """Loads a ``program.json``. Raises ``ValueError`` if unreadable."""

def allocations() -> int:
    """Rust allocations of the calling thread inside this module so far (counting allocator)."""

class Info:
    """Statistics of the last tick (zeros after a failed one)."""

    iterations: int
    levels: int
    worst_violation: float
    dynamics_time: float
    """Seconds."""
    assembly_time: float
    solve_time: float

class Controller:
    """A whole-body controller instantiated from a ``Program``. Not thread-safe: use one
    controller from one thread (it cannot be shared between threads)."""

    def __init__(self, program: Program) -> None: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def nj(self) -> int:
        """Controlled joints: the length of ``tau``."""
    @property
    def dt(self) -> float: ...
    @property
    def joint_names(self) -> List[str]:
        """In the order of ``tau`` and of ``q``'s joint part."""
    @property
    def task_names(self) -> List[str]: ...
    @property
    def contact_names(self) -> List[str]: ...
    def task(self, name: str) -> int:
        """The handle of a task (``KeyError`` if unknown)."""
    def contact(self, name: str) -> int: ...
    def joint(self, name: str) -> int:
        """The handle of a controlled joint: its index in ``tau``."""
    def set_reference(
        self,
        task: int,
        target: Array,
        vel: Optional[Array] = None,
        acc: Optional[Array] = None,
    ) -> None:
        """Sets a task's reference from the next tick on. ``target`` by the task's kind:
        ``[x y z]`` (com, position, angular momentum), ``[x y z w]`` (orientation),
        ``[x y z qx qy qz qw]`` (frame, relative pose), one value per joint (posture);
        ``vel``/``acc`` of the task's dimension (zeros if omitted). ``ValueError`` on a wrong
        length or a non-finite value (nothing changes then)."""
    def reference(self, task: int) -> Array:
        """The current position reference (a copy, laid out as ``set_reference`` takes it)."""
    def task_error(self, task: int) -> Array:
        """The task's error at the last tick (a copy)."""
    def set_contact_active(self, contact: int, active: bool) -> None: ...
    def contact_active(self, contact: int) -> bool: ...
    def set_contact_force_bounds(self, contact: int, fmin: float, fmax: float) -> None:
        """Normal-force bounds (N), ``0 <= fmin <= fmax`` (``fmax`` may be ``inf``)."""
    def set_contact_friction(self, contact: int, mu: float) -> None:
        """Friction coefficient (> 0), live."""
    def contact_wrench(self, contact: int) -> Array:
        """The contact's net wrench ``(f, n)`` in its frame from the last command."""
    def set_torque_limits(self, joint: int, lower: float, upper: float) -> None: ...
    def set_joint_position_limits(self, joint: int, lower: float, upper: float) -> None: ...
    def set_joint_velocity_limit(self, joint: int, v_max: float) -> None: ...
    def set_joint_friction(self, joint: int, coulomb: float, viscous: float) -> None:
        """Friction compensation of a joint (``[compensation]`` programs)."""
    def set_task_weight(self, task: int, weight: Array) -> None:
        """Per-row weights (task dimension, >= 0), live."""
    def set_task_gains(self, task: int, kp: Array, kd: Array) -> None:
        """PD gains (task dimension each, >= 0), live."""
    def swap(self, program: Program) -> None:
        """Swaps in a recompiled program of the same structure between two ticks (no
        allocation). ``ValueError`` with the reason when the structure differs."""
    def step(self, q: Array, v: Array, tau_out: Optional[Array] = None) -> bool:
        """One control tick at ``(q, v)`` (contiguous float64, read in place). True on success;
        False when the tick failed: ``tau`` then holds the safe command (send it) and
        ``error`` says why. Copies the torques into ``tau_out`` when given. ``ValueError`` for
        arrays of the wrong length or layout."""
    def time_steps(self, q: Array, v: Array, ticks: int) -> Array:
        """Benchmark helper: ``ticks`` steps timed inside Rust, wall ns each."""
    def servo_targets(self, q: Array, v: Array, q_d: Array, v_d: Array) -> None:
        """Joint PD-servo targets from the last command, written into ``q_d``, ``v_d``."""
    @property
    def tau(self) -> Array:
        """Joint torques of the last tick: a read-only view updated in place by ``step``."""
    @property
    def vdot(self) -> Array:
        """Accelerations of the last tick (read-only view)."""
    @property
    def forces(self) -> Array:
        """Contact force variables of the last tick, contact after contact (read-only view)."""
    @property
    def safe(self) -> bool:
        """Whether ``tau`` is the safe command."""
    @property
    def info(self) -> Info: ...
    @property
    def error(self) -> Optional[str]:
        """Why the last tick failed (named blocks and tasks), ``None`` after a success."""

class ScenarioResult:
    """The outcome of ``run_scenario``: what ``wbc-sim run`` prints and writes, as values."""
    @property
    def name(self) -> str: ...
    @property
    def passed(self) -> bool:
        """Every pass criterion of the scenario holds."""
    @property
    def fell(self) -> bool: ...
    @property
    def criteria(self) -> List[Tuple[str, str, str, bool]]:
        """``(name, value, bound, passed)``, value and bound formatted with units."""
    @property
    def metrics(self) -> Dict[str, float]:
        """Summary numbers in SI units (m, N, s, rad; ``*_use`` ratios): simulated, com_rms,
        com_max, max_slip, max_foot_tilt, min_normal, min_cop_margin, max_friction_use,
        max_torque_use, min_support_margin, solve_p50, solve_p99, solve_max, cpu_p50, cpu_p99,
        failures, steps_planned, steps_landed, max_landing_error, max_landing_yaw (NaN where
        the run has no such thing)."""
    @property
    def text(self) -> str:
        """``metrics.md``: the metrics and criteria tables."""
    @property
    def files(self) -> List[str]:
        """The files written (with ``out``), else empty."""
    @property
    def t(self) -> Array:
        """Sample times (s), one per control tick."""
    @property
    def com(self) -> Array:
        """CoM (n × 3, m, world)."""
    @property
    def com_ref(self) -> Array:
        """CoM reference (n × 3, m)."""
    @property
    def tau(self) -> Array:
        """Commanded joint torques (n × nj, N m, ``joint_names`` order)."""
    @property
    def joint_names(self) -> List[str]: ...

def run_scenario(path: str, short: bool = False, out: Optional[str] = None) -> ScenarioResult:
    """Runs a scenario file closed loop in MuJoCo, as ``wbc-sim run`` does (its ``[short]``
    variant with ``short=True``); with ``out``, writes the run into ``out/<name>/``
    (samples.csv, plots, metrics.md, report.html). Releases the GIL while it runs. Raises
    ``RuntimeError`` with the reason when the scenario, its task file or the plant cannot be
    loaded."""
