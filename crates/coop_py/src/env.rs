//! `coop._coop.EnvCore`: the step API of `coop_core::sim::env` over numpy arrays. Every call
//! takes whole-batch arrays and returns new ones (moved from Rust, not copied); the stepping
//! itself runs with the GIL released. `coop.Env` (Python) wraps it with rewards and rendering.

use crate::errors::{Failure, guard};
use crate::results;
use coop_core::error::CoreError;
use coop_core::scenario::Plan;
use coop_core::sim::env::{Actions, Buffers, EnvBatch, EnvShape, Messages, Observations, StepInfo};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::Mutex;

/// A batch of copies of one scenario driven from Python (`coop.Env` wraps it): the core's
/// [`EnvBatch`] behind a mutex (a pyclass must be `Sync`; calls from two threads take turns),
/// with the arrays it reuses when made with `copy=False`.
#[pyclass(module = "coop._coop")]
pub struct EnvCore {
    batch: Mutex<EnvBatch>,
    /// `copy=False`: the outputs' arrays, reused by every call.
    reused: Option<crate::env_reuse::Reused>,
    shape: EnvShape,
    copies: usize,
    dt_s: f64,
    /// The last step of a run (t = duration).
    steps: u64,
}

/// One call's outputs, owned until they are moved into numpy arrays (or copied into the reused
/// ones).
pub(crate) struct Out(pub(crate) Buffers);

impl Out {
    pub(crate) fn new(b: usize, s: &EnvShape) -> Self {
        Self(Buffers::new(b, s))
    }

    pub(crate) fn views(&mut self) -> (Observations<'_>, StepInfo<'_>) {
        self.0.views()
    }

    /// What the outputs derive from the core's: terminated = ¬alive, t = k·dt, k as i64.
    pub(crate) fn derived(&self, dt_s: f64) -> (Vec<bool>, Vec<f64>, Vec<i64>) {
        let o = &self.0;
        (
            o.alive.iter().map(|a| !a).collect(),
            o.step.iter().map(|&k| k as f64 * dt_s).collect(),
            o.step.iter().map(|&k| k as i64).collect(),
        )
    }

    /// `(observations, infos)` for a reset; `(observations, rewards, terminated, truncated,
    /// infos)` for a step (rewards zero: the Python side adds its reward function's).
    fn into_py<'py>(
        self,
        py: Python<'py>,
        b: usize,
        s: &EnvShape,
        dt_s: f64,
        with_step: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = s.n;
        let (terminated, t_s, step) = self.derived(dt_s);
        let o = self.0;
        let obs = PyDict::new(py);
        obs.set_item("sensors", shaped(py, o.sensors, &[b, n, s.sensor_width])?)?;
        obs.set_item(
            "inbox",
            shaped(py, o.inbox, &[b, n, s.slots, s.message_width])?,
        )?;
        obs.set_item("inbox_mask", shaped(py, o.inbox_mask, &[b, n, s.slots])?)?;
        obs.set_item("alive", shaped(py, o.alive, &[b, n])?)?;
        let infos = PyDict::new(py);
        infos.set_item("step", step.into_pyarray(py))?;
        infos.set_item("t_s", t_s.into_pyarray(py))?;
        infos.set_item("reset", o.reset.into_pyarray(py))?;
        if !with_step {
            return PyTuple::new(py, [obs.into_any(), infos.into_any()]);
        }
        let items: Vec<Bound<'py, PyAny>> = vec![
            obs.into_any(),
            shaped(py, vec![0.0f64; b * n], &[b, n])?,
            shaped(py, terminated, &[b, n])?,
            o.truncated.into_pyarray(py).into_any(),
            infos.into_any(),
        ];
        PyTuple::new(py, items)
    }
}

/// A new numpy array of `shape` owning `v` (one Python object, no copy).
fn shaped<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let a = numpy::ndarray::Array::from_shape_vec(numpy::ndarray::IxDyn(shape), v)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// Robot-steps above which a call releases the GIL while it steps. Releasing and taking it back
/// costs about a microsecond; a step of 256 robot-steps takes 100 µs or more (≈ 0.4 µs per
/// robot-step at best, `docs/benchmarks.md`), one of a single 20-robot env ≈ 7 µs, where the
/// microsecond is 15 % of the call.
const DETACH_ABOVE_ROBOT_STEPS: usize = 256;

fn shape_err(name: &str, want: &str, got: &[usize]) -> PyErr {
    PyValueError::new_err(format!("{name}: expected shape {want}, got {got:?}"))
}

/// A C-contiguous array's data, or an error naming the argument.
fn data<'a, T: numpy::Element>(name: &str, a: &'a PyReadonlyArrayDyn<'_, T>) -> PyResult<&'a [T]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name}: must be a C-contiguous array")))
}

/// Runs `f` (the GIL released when the call steps more than [`DETACH_ABOVE_ROBOT_STEPS`] robots).
fn run_core<T: Send>(
    py: Python<'_>,
    work: usize,
    f: impl FnOnce() -> Result<T, CoreError> + Send,
) -> PyResult<T> {
    if work > DETACH_ABOVE_ROBOT_STEPS {
        py.detach(|| guard(f))
    } else {
        guard(f)
    }
    .map_err(|e: Failure| e.into_pyerr(py))
}

#[pymethods]
impl EnvCore {
    #[new]
    #[pyo3(signature = (scenario, num_envs=1, record=false, autoreset=true, threads=0, copy=true))]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        num_envs: usize,
        record: bool,
        autoreset: bool,
        threads: u32,
        copy: bool,
    ) -> PyResult<Self> {
        let spec = crate::input::spec_from(scenario).map_err(|e| e.into_pyerr(py))?;
        let batch =
            guard(|| EnvBatch::new(Plan::build(spec)?, num_envs, record, autoreset, threads))
                .map_err(|e| e.into_pyerr(py))?;
        let reused = if copy {
            None
        } else {
            Some(crate::env_reuse::Reused::new(py, num_envs, &batch.shape())?)
        };
        Ok(Self {
            reused,
            shape: batch.shape(),
            dt_s: batch.plan().spec.dt_s,
            steps: batch.plan().steps,
            copies: num_envs,
            batch: Mutex::new(batch),
        })
    }

    /// {"num_envs", "n", "slots", "message_width", "sensor_width", "command_width", "dof",
    /// "steps"} (steps: the index of the last step, at t = duration).
    #[getter]
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let s = &self.shape;
        d.set_item("num_envs", self.copies)?;
        d.set_item("n", s.n)?;
        d.set_item("slots", s.slots)?;
        d.set_item("message_width", s.message_width)?;
        d.set_item("sensor_width", s.sensor_width)?;
        d.set_item("command_width", s.command_width)?;
        d.set_item("dof", s.dof)?;
        d.set_item("steps", self.steps)?;
        Ok(d)
    }

    /// (n, slots) neighbour ids of each robot's inbox slots, −1 past its degree.
    #[getter]
    fn neighbors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.lock(py)?.neighbors().to_vec();
        Ok(v.into_pyarray(py)
            .reshape(vec![self.shape.n, self.shape.slots])?
            .into_any())
    }

    /// The scenario's (normalized) dict, as every copy runs it (its seed is the base seed).
    #[getter]
    fn scenario<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.lock(py)?.plan().spec)?)
    }

    /// Whether copy `copy` has been reset and has not yet played its last step.
    #[pyo3(signature = (copy=0))]
    fn running(&self, py: Python<'_>, copy: usize) -> PyResult<bool> {
        Ok(self.lock(py)?.running(copy))
    }

    /// [(code, robots, text)] the scenario and its algorithm warn about.
    fn warnings(&self, py: Python<'_>) -> PyResult<Vec<(String, Vec<u32>, String)>> {
        Ok(self
            .lock(py)?
            .warnings()
            .iter()
            .map(|w| (w.code.to_string(), w.robots.clone(), w.text.clone()))
            .collect())
    }

    /// `(observations, infos)`: observations {"sensors", "inbox", "inbox_mask", "alive"},
    /// infos {"step", "t_s", "reset"}.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyTuple>> {
        let mut batch = self.lock(py)?;
        let b = &mut *batch;
        if let Some(r) = &self.reused {
            return r.fill(py, self.dt_s, false, &[], |o, i| b.reset(seed, o, i));
        }
        let mut out = Out::new(self.copies, &self.shape);
        let out = run_core(py, usize::MAX, || {
            let (o, i) = out.views();
            b.reset(seed, o, i)?;
            Ok(out)
        })?;
        out.into_py(py, self.copies, &self.shape, self.dt_s, false)
    }

    /// `(observations, rewards (zero), terminated, truncated, infos)` after one step of every
    /// copy. `command` (B, n, command_width); `message` (B, n, W) for one message to every neighbour
    /// or (B, n, slots, W) for one per neighbour slot; `send` (B, n) or (B, n, slots) masks
    /// which are sent (all when absent).
    #[pyo3(signature = (command, message=None, send=None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        command: PyReadonlyArrayDyn<'py, f64>,
        message: Option<PyReadonlyArrayDyn<'py, f64>>,
        send: Option<PyReadonlyArrayDyn<'py, bool>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let s = self.shape;
        let (b, n) = (self.copies, s.n);
        if command.shape() != [b, n, s.command_width] {
            return Err(shape_err(
                "command",
                &format!(
                    "(num_envs, n, command_width) = ({b}, {n}, {})",
                    s.command_width
                ),
                command.shape(),
            ));
        }
        let c = data("command", &command)?;
        let m = message.as_ref().map(|m| data("message", m)).transpose()?;
        let sd = send.as_ref().map(|x| data("send", x)).transpose()?;
        let per_neighbor = match &message {
            None => None,
            Some(m) if m.shape() == [b, n, s.message_width] => Some(false),
            Some(m) if m.shape() == [b, n, s.slots, s.message_width] => Some(true),
            Some(m) => {
                return Err(shape_err(
                    "message",
                    &format!(
                        "(num_envs, n, message_width) = ({b}, {n}, {w}) or (num_envs, n, slots, \
                         message_width) = ({b}, {n}, {k}, {w})",
                        w = s.message_width,
                        k = s.slots
                    ),
                    m.shape(),
                ));
            }
        };
        if let (Some(x), Some(per)) = (&send, per_neighbor) {
            let want: &[usize] = if per { &[b, n, s.slots] } else { &[b, n] };
            if x.shape() != want {
                return Err(shape_err("send", &format!("{want:?}"), x.shape()));
            }
        } else if send.is_some() {
            return Err(PyValueError::new_err("send: given without a message"));
        }
        let messages = match (m, per_neighbor) {
            (Some(values), Some(false)) => Messages::Broadcast { values, send: sd },
            (Some(values), Some(true)) => Messages::PerNeighbor { values, send: sd },
            _ => Messages::None,
        };
        let mut batch = self.lock(py)?;
        let bt = &mut *batch;
        if let Some(r) = &self.reused {
            let actions = Actions {
                command: c,
                messages,
            };
            let mut inputs = vec![crate::env_reuse::span(c)];
            inputs.extend(m.map(crate::env_reuse::span));
            inputs.extend(sd.map(crate::env_reuse::span));
            return r.fill(py, self.dt_s, true, &inputs, |o, i| bt.step(actions, o, i));
        }
        let mut out = Out::new(b, &s);
        let out = run_core(py, b * n, || {
            let (o, i) = out.views();
            bt.step(
                Actions {
                    command: c,
                    messages,
                },
                o,
                i,
            )?;
            Ok(out)
        })?;
        out.into_py(py, b, &s, self.dt_s, true)
    }

    /// The global view (never in an observation): {"pose": (B, 3), "twist": (B, 3),
    /// "points": (B, n, 2), "command": (B, n, command_width)}.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.shape;
        let b = self.copies;
        let mut pose = vec![0.0; b * 3];
        let mut twist = vec![0.0; b * 3];
        let mut points = vec![0.0; b * s.n * 2];
        let mut command = vec![0.0; b * s.n * s.command_width];
        let batch = self.lock(py)?;
        for c in 0..b {
            let mut p = [0.0; 3];
            let mut t = [0.0; 3];
            batch
                .state(
                    c,
                    &mut p,
                    &mut t,
                    &mut points[c * s.n * 2..(c + 1) * s.n * 2],
                    &mut command[c * s.n * s.command_width..(c + 1) * s.n * s.command_width],
                )
                .map_err(|e| crate::errors::core_err(py, e))?;
            pose[c * 3..c * 3 + 3].copy_from_slice(&p);
            twist[c * 3..c * 3 + 3].copy_from_slice(&t);
        }
        let d = PyDict::new(py);
        d.set_item("pose", pose.into_pyarray(py).reshape(vec![b, 3])?)?;
        d.set_item("twist", twist.into_pyarray(py).reshape(vec![b, 3])?)?;
        d.set_item("points", points.into_pyarray(py).reshape(vec![b, s.n, 2])?)?;
        d.set_item(
            "command",
            command
                .into_pyarray(py)
                .reshape(vec![b, s.n, s.command_width])?,
        )?;
        Ok(d)
    }

    /// Copy `copy`'s run so far as `coop.run`'s raw result (recording, counters, warnings).
    #[pyo3(signature = (copy=0))]
    fn finish<'py>(&self, py: Python<'py>, copy: usize) -> PyResult<Bound<'py, PyAny>> {
        let mut batch = self.lock(py)?;
        let bt = &mut *batch;
        let (plan, out) = run_core(py, usize::MAX, || {
            let mut plan = bt.plan().clone();
            plan.spec.seed = bt.seed_of(copy).unwrap_or(plan.spec.seed);
            Ok((plan, bt.finish(copy)?))
        })?;
        results::to_python(py, plan, out)
    }
}

impl EnvCore {
    /// The batch, waited for with the GIL released (another thread may be stepping it with the
    /// GIL released: waiting with it held would deadlock both).
    fn lock(&self, py: Python<'_>) -> PyResult<std::sync::MutexGuard<'_, EnvBatch>> {
        loop {
            match self.batch.try_lock() {
                Ok(g) => return Ok(g),
                Err(std::sync::TryLockError::Poisoned(_)) => {
                    return Err(PyValueError::new_err(
                        "the environment failed in an earlier call",
                    ));
                }
                // Wait for the other thread without the GIL, then take the lock with it.
                Err(std::sync::TryLockError::WouldBlock) => py.detach(|| drop(self.batch.lock())),
            }
        }
    }
}
