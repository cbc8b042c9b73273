//! Python bindings of wbc (the extension `wbc._wbc` of the package `wbc`, PyO3 abi3): compile a
//! task file, load a `program.json`, run the controller on NumPy arrays and retune it live, run
//! a scenario in MuJoCo. The stubs in `python/wbc/_wbc.pyi` document the Python side;
//! `docs/embedding.md` shows a loop.
//!
//! The state goes in without a copy (read-only views of contiguous float64 arrays); the outputs
//! come out as views of the controller's own buffers (`Controller.tau`, `.vdot`, `.forces`,
//! overwritten by every `step`) or are copied into caller-provided arrays. `step` allocates
//! nothing on the Rust side. Bad input raises `ValueError`/`TypeError`; a failed tick returns
//! `False` with the safe command in `tau` and the reason in `Controller.error`.

#![warn(missing_docs)]

mod diagnostics;
mod scenario;

use numpy::ndarray::ArrayView1;
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIndexError, PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use wbc::runtime::controller::{
    Command, ContactHandle, Controller as Ctl, JointHandle, SetError, TaskHandle, TickInfo,
};
use wbc::runtime::program::Program as Prog;

/// A compiled program: the output of `compile` or `load`.
#[pyclass(module = "wbc", frozen)]
struct Program {
    program: Prog,
    initial_q: Vec<f64>,
}

#[pymethods]
impl Program {
    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.program.dt
    }

    /// The initial state: for a compiled task file the configuration the compiler's dry first
    /// tick ran at (the spec's posture reference, active soles flat on `z = 0`), for a loaded
    /// `program.json` the neutral one (a copy).
    #[getter]
    fn initial_q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.initial_q)
    }

    /// The robot's total mass (kg), from its URDF.
    #[getter]
    fn mass(&self) -> f64 {
        self.program.model.mass()
    }

    /// Writes the program as `program.json` (what `wbc-compile -o` writes).
    fn save(&self, path: &str) -> PyResult<()> {
        let text = wbc::program::json::to_string(&self.program)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        std::fs::write(path, text).map_err(|e| PyValueError::new_err(format!("{path}: {e}")))
    }

    fn __repr__(&self) -> String {
        let p = &self.program;
        format!(
            "<wbc.Program: {} tasks, {} contacts, {} levels, nq = {}, nv = {}, dt = {} s>",
            p.tasks.len(),
            p.contacts.len(),
            p.levels.len(),
            p.model.nq(),
            p.model.nv(),
            p.dt
        )
    }
}

/// Compiles and checks the task file at `path` as `wbc-compile` does (compile, then a dry first
/// tick). Raises `CompileError` carrying every error (file, line, column, code, message, hint).
#[pyfunction]
fn compile(py: Python<'_>, path: &str) -> PyResult<Program> {
    let mut sources = wbc::spec::SourceMap::new();
    match py.detach(|| wbc::check::check_file(path, &mut sources)) {
        Ok((program, _warnings)) => {
            let mut spec_sources = wbc::spec::SourceMap::new();
            let initial_q = match wbc::spec::load(path, &mut spec_sources) {
                Ok((spec, _)) => wbc::compiler::rest::initial_state(&spec, &program).q,
                Err(_) => program.model.neutral(),
            };
            Ok(Program { program, initial_q })
        }
        Err(d) => Err(diagnostics::compile_error(py, &d, &sources)),
    }
}

/// Loads a `program.json` written by `wbc-compile -o` (or `Program.save`).
#[pyfunction]
fn load(path: &str) -> PyResult<Program> {
    wbc::program::json::read(std::path::Path::new(path))
        .map(|program| Program {
            initial_q: program.model.neutral(),
            program,
        })
        .map_err(|e| PyValueError::new_err(format!("{path}: {e}")))
}

/// Statistics of the last tick.
#[pyclass(module = "wbc", frozen, get_all)]
#[derive(Clone, Copy, Default)]
struct Info {
    /// QP iterations summed over levels.
    iterations: usize,
    /// Levels solved.
    levels: usize,
    /// Largest violation of a hard constraint by the solution.
    worst_violation: f64,
    /// Time in the dynamics update (s).
    dynamics_time: f64,
    /// Time assembling the QPs (s).
    assembly_time: f64,
    /// Time in the QP backends (s).
    solve_time: f64,
}

#[pymethods]
impl Info {
    fn __repr__(&self) -> String {
        format!(
            "Info(iterations={}, levels={}, worst_violation={:.3e}, dynamics_time={:.3e}, \
             assembly_time={:.3e}, solve_time={:.3e})",
            self.iterations,
            self.levels,
            self.worst_violation,
            self.dynamics_time,
            self.assembly_time,
            self.solve_time
        )
    }
}

impl From<TickInfo> for Info {
    fn from(t: TickInfo) -> Info {
        Info {
            iterations: t.iterations,
            levels: t.levels,
            worst_violation: t.worst_violation,
            dynamics_time: t.dynamics_time,
            assembly_time: t.assembly_time,
            solve_time: t.solve_time,
        }
    }
}

/// A whole-body controller instantiated from a `Program`.
#[pyclass(module = "wbc", unsendable)]
struct Controller {
    ctl: Ctl,
    cmd: Command,
    tasks: Vec<TaskHandle>,
    contacts: Vec<ContactHandle>,
    joints: Vec<JointHandle>,
    info: Info,
    /// The last step's error (`None` after a success), formatted only when read.
    error: Option<wbc::runtime::controller::StepError>,
}

fn set_err(e: SetError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A float64 array argument. Read without numpy's dynamic borrow tracking, whose bookkeeping
/// allocates on every borrow: the slices below live only inside one call, which holds the GIL,
/// and a written array is checked not to be one that is read.
type Arr<'py> = Bound<'py, PyArray1<f64>>;

/// A contiguous float64 view, or a `ValueError` naming the argument.
fn view<'a>(a: &'a Arr<'_>, name: &str) -> PyResult<&'a [f64]> {
    // SAFETY: see `Arr`; nothing writes this array during the call.
    unsafe { a.as_slice() }
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous float64 array")))
}

/// A contiguous, writeable float64 view.
///
/// # Safety
/// No other view of the same array may be alive while the returned one is (the callers check
/// with [`same`] that no other argument is this array); the GIL is held for the call.
// A NumPy array is shared by nature (Python holds references to it): a `&mut` into its buffer
// from a `&` to the object is the point, and the contract above is what makes it sound.
#[allow(clippy::mut_from_ref)]
unsafe fn view_mut<'a>(a: &'a Arr<'_>, name: &str) -> PyResult<&'a mut [f64]> {
    // SAFETY: reads the flags of a live array object.
    let flags = unsafe { (*a.as_array_ptr()).flags };
    if flags & numpy::npyffi::NPY_ARRAY_WRITEABLE == 0 {
        return Err(PyValueError::new_err(format!("{name} is read-only")));
    }
    // SAFETY: the function's contract.
    unsafe { a.as_slice_mut() }
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous float64 array")))
}

/// Whether two arrays share their data pointer (an output given as an input).
fn same(a: &Arr<'_>, b: &Arr<'_>) -> bool {
    a.data() == b.data()
}

fn handle<H: Copy>(handles: &[H], i: usize, what: &str) -> PyResult<H> {
    handles
        .get(i)
        .copied()
        .ok_or_else(|| PyIndexError::new_err(format!("{what} handle {i} out of range")))
}

/// Resolves `name` among `names` to its index (the handle), or a `KeyError` listing them.
fn resolve<'a>(
    mut names: impl Iterator<Item = &'a str> + Clone,
    name: &str,
    what: &str,
) -> PyResult<usize> {
    names.clone().position(|n| n == name).ok_or_else(|| {
        let known: Vec<&str> = names.by_ref().collect();
        PyKeyError::new_err(format!("no {what} `{name}` (known: {})", known.join(", ")))
    })
}

/// A read-only NumPy view of `data`, kept alive by `owner`.
fn output<'py>(owner: &Bound<'py, Controller>, data: &[f64]) -> Bound<'py, PyArray1<f64>> {
    // SAFETY: `data` is a buffer of the controller's command, allocated once and never resized;
    // the array holds a reference to the controller, so the buffer outlives it.
    let a = unsafe { ArrayView1::from_shape_ptr(data.len(), data.as_ptr()) };
    let arr = unsafe { PyArray1::borrow_from_array(&a, owner.clone().into_any()) };
    // Read-only for Python: only `step` writes these buffers.
    let _ = arr.getattr("setflags").and_then(|f| f.call1((false,)));
    arr
}

#[pymethods]
impl Controller {
    /// Instantiates `program` (allocates every buffer, once).
    #[new]
    fn new(program: &Program) -> PyResult<Controller> {
        let ctl = Ctl::new(&program.program).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let p = ctl.program();
        let tasks = p.tasks.iter().filter_map(|t| ctl.task(&t.name)).collect();
        let contacts = p
            .contacts
            .iter()
            .filter_map(|c| ctl.contact(&c.name))
            .collect();
        let joints = (0..p.model.nj())
            .filter_map(|k| ctl.joint(&p.model.joint(k).name))
            .collect();
        let cmd = ctl.command();
        Ok(Controller {
            ctl,
            cmd,
            tasks,
            contacts,
            joints,
            info: Info::default(),
            error: None,
        })
    }

    /// Length of `q`.
    #[getter]
    fn nq(&self) -> usize {
        self.ctl.program().model.nq()
    }

    /// Length of `v`.
    #[getter]
    fn nv(&self) -> usize {
        self.ctl.program().model.nv()
    }

    /// Number of controlled joints (length of `tau`).
    #[getter]
    fn nj(&self) -> usize {
        self.ctl.program().model.nj()
    }

    /// The control period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.ctl.program().dt
    }

    /// Controlled joint names, in the order of `tau` and of `q`'s joint part.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        let m = &self.ctl.program().model;
        (0..m.nj()).map(|k| m.joint(k).name.clone()).collect()
    }

    /// Task names (handle = index).
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.ctl
            .program()
            .tasks
            .iter()
            .map(|t| t.name.clone())
            .collect()
    }

    /// Contact names (handle = index).
    #[getter]
    fn contact_names(&self) -> Vec<String> {
        self.ctl
            .program()
            .contacts
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// The handle of the task named `name` (`KeyError` if none).
    fn task(&self, name: &str) -> PyResult<usize> {
        resolve(
            self.ctl.program().tasks.iter().map(|t| t.name.as_str()),
            name,
            "task",
        )
    }

    /// The handle of the contact named `name`.
    fn contact(&self, name: &str) -> PyResult<usize> {
        resolve(
            self.ctl.program().contacts.iter().map(|t| t.name.as_str()),
            name,
            "contact",
        )
    }

    /// The handle (index in `tau`) of the controlled joint named `name`.
    fn joint(&self, name: &str) -> PyResult<usize> {
        let m = &self.ctl.program().model;
        resolve((0..m.nj()).map(|k| m.joint(k).name.as_str()), name, "joint")
    }

    /// Sets a task's reference: `target` laid out by the task's kind (`[x y z]`, a quaternion
    /// `[x y z w]`, `[x y z qx qy qz qw]` or one value per joint), velocity and feedforward
    /// acceleration (task dimension; zeros when omitted).
    #[pyo3(signature = (task, target, vel = None, acc = None))]
    fn set_reference(
        &mut self,
        task: usize,
        target: Arr<'_>,
        vel: Option<Arr<'_>>,
        acc: Option<Arr<'_>>,
    ) -> PyResult<()> {
        let h = handle(&self.tasks, task, "task")?;
        let zeros = [0.0; 64];
        let dim = self.ctl.task_dim(h);
        let zero = || {
            zeros.get(..dim).ok_or_else(|| {
                PyValueError::new_err("give vel and acc explicitly for a task of more than 64 rows")
            })
        };
        let vel_s = match &vel {
            Some(a) => view(a, "vel")?,
            None => zero()?,
        };
        let acc_s = match &acc {
            Some(a) => view(a, "acc")?,
            None => zero()?,
        };
        self.ctl
            .set_reference_flat(h, view(&target, "target")?, vel_s, acc_s)
            .map_err(set_err)
    }

    /// The current position reference of a task (flat, as `set_reference` takes it).
    fn reference<'py>(&self, py: Python<'py>, task: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let h = handle(&self.tasks, task, "task")?;
        let t = self.ctl.reference(h);
        let flat: Vec<f64> = match t {
            wbc::runtime::controller::Target::Position(p) => p.0.to_vec(),
            wbc::runtime::controller::Target::Orientation(o) => o.xyzw().to_vec(),
            wbc::runtime::controller::Target::Pose(p) => {
                let mut v = p.position.0.to_vec();
                v.extend(p.orientation.xyzw());
                v
            }
            wbc::runtime::controller::Target::Joints(j) => j.to_vec(),
        };
        Ok(PyArray1::from_vec(py, flat))
    }

    /// A task's error as of the last tick (a copy).
    fn task_error<'py>(&self, py: Python<'py>, task: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let h = handle(&self.tasks, task, "task")?;
        Ok(PyArray1::from_slice(py, self.ctl.task_error(h)))
    }

    /// Activates or releases a contact from the next tick on.
    fn set_contact_active(&mut self, contact: usize, active: bool) -> PyResult<()> {
        let h = handle(&self.contacts, contact, "contact")?;
        self.ctl.set_contact_active(h, active).map_err(set_err)
    }

    /// Whether a contact is active.
    fn contact_active(&self, contact: usize) -> PyResult<bool> {
        Ok(self
            .ctl
            .contact_active(handle(&self.contacts, contact, "contact")?))
    }

    /// Sets a contact's normal-force bounds (N, `0 ≤ fmin ≤ fmax`, `fmax` may be `inf`).
    fn set_contact_force_bounds(&mut self, contact: usize, fmin: f64, fmax: f64) -> PyResult<()> {
        let h = handle(&self.contacts, contact, "contact")?;
        self.ctl
            .set_contact_force_bounds(h, fmin, fmax)
            .map_err(set_err)
    }

    /// Sets a contact's friction coefficient (> 0), live.
    fn set_contact_friction(&mut self, contact: usize, mu: f64) -> PyResult<()> {
        let h = handle(&self.contacts, contact, "contact")?;
        self.ctl.set_contact_friction(h, mu).map_err(set_err)
    }

    /// The net wrench `(f, n)` of a contact in its frame, from the last command.
    fn contact_wrench<'py>(
        &self,
        py: Python<'py>,
        contact: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let h = handle(&self.contacts, contact, "contact")?;
        Ok(PyArray1::from_slice(
            py,
            &self.ctl.contact_wrench(h, &self.cmd),
        ))
    }

    /// Sets a joint's torque bounds (N m).
    fn set_torque_limits(&mut self, joint: usize, lower: f64, upper: f64) -> PyResult<()> {
        let h = handle(&self.joints, joint, "joint")?;
        self.ctl.set_torque_limits(h, lower, upper).map_err(set_err)
    }

    /// Sets a joint's position limits (the program must enforce position limits).
    fn set_joint_position_limits(&mut self, joint: usize, lower: f64, upper: f64) -> PyResult<()> {
        let h = handle(&self.joints, joint, "joint")?;
        self.ctl
            .set_joint_position_limits(h, lower, upper)
            .map_err(set_err)
    }

    /// Sets a joint's velocity limit (the program must enforce velocity limits).
    fn set_joint_velocity_limit(&mut self, joint: usize, v_max: f64) -> PyResult<()> {
        let h = handle(&self.joints, joint, "joint")?;
        self.ctl.set_joint_velocity_limit(h, v_max).map_err(set_err)
    }

    /// Sets a joint's friction compensation (Coulomb N m, viscous N m s/rad; `[compensation]`).
    fn set_joint_friction(&mut self, joint: usize, coulomb: f64, viscous: f64) -> PyResult<()> {
        let h = handle(&self.joints, joint, "joint")?;
        self.ctl
            .set_joint_friction(h, coulomb, viscous)
            .map_err(set_err)
    }

    /// Sets a task's per-row weights (task dimension, ≥ 0), live.
    fn set_task_weight(&mut self, task: usize, weight: Arr<'_>) -> PyResult<()> {
        let h = handle(&self.tasks, task, "task")?;
        self.ctl
            .set_task_weight(h, view(&weight, "weight")?)
            .map_err(set_err)
    }

    /// Sets a task's PD gains (task dimension each, ≥ 0), live.
    fn set_task_gains(&mut self, task: usize, kp: Arr<'_>, kd: Arr<'_>) -> PyResult<()> {
        let h = handle(&self.tasks, task, "task")?;
        self.ctl
            .set_task_gains(h, view(&kp, "kp")?, view(&kd, "kd")?)
            .map_err(set_err)
    }

    /// Swaps in a recompiled program of the same structure between two ticks (no allocation);
    /// raises `ValueError` with the reason when its structure differs (nothing changes then).
    fn swap(&mut self, program: &Program) -> PyResult<()> {
        self.ctl
            .swap_program(&program.program)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Runs one tick at state `q` (nq), `v` (nv): contiguous float64 arrays, read in place.
    /// Returns True on success; False when the tick failed, `tau` then holds the safe command
    /// (send it) and `error` says why. Torques are also copied into `tau_out` when given.
    /// Raises `ValueError` for arrays of the wrong length or layout.
    #[pyo3(signature = (q, v, tau_out = None))]
    fn step(&mut self, q: Arr<'_>, v: Arr<'_>, tau_out: Option<Arr<'_>>) -> PyResult<bool> {
        let (qs, vs) = (view(&q, "q")?, view(&v, "v")?);
        let m = &self.ctl.program().model;
        if qs.len() != m.nq() || vs.len() != m.nv() {
            return Err(PyValueError::new_err(format!(
                "q and v must have {} and {} values, got {} and {}",
                m.nq(),
                m.nv(),
                qs.len(),
                vs.len()
            )));
        }
        let out = tau_out;
        if let Some(o) = &out {
            if same(o, &q) || same(o, &v) {
                return Err(PyValueError::new_err("tau_out must not be q or v"));
            }
            // SAFETY: `o` is neither `q` nor `v` (checked above), and this view ends here.
            if unsafe { view_mut(o, "tau_out")? }.len() != self.cmd.tau().len() {
                return Err(PyValueError::new_err(format!(
                    "tau_out must have {} values",
                    self.cmd.tau().len()
                )));
            }
        }
        let ok = match self.ctl.step(qs, vs, &mut self.cmd) {
            Ok(info) => {
                self.info = info.into();
                self.error = None;
                true
            }
            Err(e) => {
                self.info = Info::default();
                self.error = Some(e);
                false
            }
        };
        if let Some(o) = &out {
            // SAFETY: as above; `qs` and `vs` view other arrays.
            unsafe { view_mut(o, "tau_out")? }.copy_from_slice(self.cmd.tau());
        }
        Ok(ok)
    }

    /// Benchmark helper: runs `ticks` steps at `(q, v)` inside Rust and returns each one's
    /// wall time (ns), so that a Python loop of `step` calls can be set beside the same ticks
    /// without the Python call in between (`python/bench/bench_tick.py`).
    fn time_steps<'py>(
        &mut self,
        py: Python<'py>,
        q: Arr<'_>,
        v: Arr<'_>,
        ticks: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (qs, vs) = (view(&q, "q")?, view(&v, "v")?);
        let mut times = vec![0.0; ticks];
        for t in &mut times {
            let t0 = std::time::Instant::now();
            let r = self.ctl.step(qs, vs, &mut self.cmd);
            *t = t0.elapsed().as_nanos() as f64;
            if let Err(e) = r {
                return Err(PyRuntimeError::new_err(self.ctl.describe(&e)));
            }
        }
        Ok(PyArray1::from_vec(py, times))
    }

    /// Joint targets for joint PD servos from the last command at `(q, v)`, written into `q_d`
    /// and `v_d` (nj each).
    fn servo_targets(&self, q: Arr<'_>, v: Arr<'_>, q_d: Arr<'_>, v_d: Arr<'_>) -> PyResult<()> {
        if same(&q_d, &v_d) || [&q, &v].iter().any(|a| same(a, &q_d) || same(a, &v_d)) {
            return Err(PyValueError::new_err(
                "q_d and v_d must be distinct from q, v and each other",
            ));
        }
        // SAFETY: the four arrays are distinct (checked above).
        let (q_d, v_d) = unsafe { (view_mut(&q_d, "q_d")?, view_mut(&v_d, "v_d")?) };
        self.ctl
            .servo_targets(view(&q, "q")?, view(&v, "v")?, &self.cmd, q_d, v_d)
            .map_err(set_err)
    }

    /// Joint torques of the last tick: a read-only view, updated in place by every `step`.
    #[getter]
    fn tau<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<f64>> {
        let this = slf.borrow();
        output(slf, this.cmd.tau())
    }

    /// Accelerations `v̇` of the last tick (read-only view; zeros on a safe command).
    #[getter]
    fn vdot<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<f64>> {
        let this = slf.borrow();
        output(slf, this.cmd.vdot())
    }

    /// Contact force variables of the last tick, contact after contact (read-only view).
    #[getter]
    fn forces<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray1<f64>> {
        let this = slf.borrow();
        output(slf, this.cmd.forces())
    }

    /// Whether `tau` is the safe command (the last tick failed).
    #[getter]
    fn safe(&self) -> bool {
        self.cmd.is_safe()
    }

    /// Statistics of the last tick (zeros after a failed one).
    #[getter]
    fn info(&self) -> Info {
        self.info
    }

    /// Why the last tick failed, with block and task names; `None` after a success.
    #[getter]
    fn error(&self) -> Option<String> {
        self.error.as_ref().map(|e| self.ctl.describe(e))
    }
}

/// Rust allocations of the calling thread inside this module so far (a counting allocator):
/// read it around a loop to check that `step` allocates nothing.
#[pyfunction]
fn allocations() -> u64 {
    wbc::runtime::alloc_count::allocations()
}

/// The wbc controller: compile a task file, run it on NumPy arrays, retune it live.
#[pymodule]
#[pyo3(name = "_wbc")]
fn wbc_python(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Program>()?;
    m.add_class::<Controller>()?;
    m.add_class::<Info>()?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(allocations, m)?)?;
    m.add_class::<scenario::ScenarioResult>()?;
    m.add_function(wrap_pyfunction!(scenario::run_scenario, m)?)?;
    diagnostics::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
