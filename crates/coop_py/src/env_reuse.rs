//! `EnvCore(copy=False)`: every call writes its outputs into the same numpy arrays and returns
//! them in the same tuple, so a small batch allocates no array and no Python object per step.
//! The arrays are overwritten by the next `step` or `reset`; `coop.Env` documents it.
//!
//! The core writes into Rust-owned buffers ([`Out`]); they are copied into the arrays by raw
//! pointer, after checking — before the call steps anything — that no input of the call lies
//! in them (an output array passed back as an input is refused by name, and the refused call
//! changes nothing) — no reference to
//! their memory is made, so nothing Python wrote into them is read. The whole call holds the
//! GIL.

use crate::env::Out;
use coop_core::error::CoreError;
use coop_core::sim::env::{EnvShape, Observations, StepInfo};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::Mutex;

/// The arrays (and the tuples holding them) every call of a `copy=False` environment returns,
/// and the Rust-side buffers the core writes first.
pub struct Reused {
    scratch: Mutex<Out>,
    sensors: Py<PyArrayDyn<f64>>,
    inbox: Py<PyArrayDyn<f64>>,
    mask: Py<PyArrayDyn<bool>>,
    alive: Py<PyArrayDyn<bool>>,
    rewards: Py<PyArrayDyn<f64>>,
    terminated: Py<PyArrayDyn<bool>>,
    truncated: Py<PyArrayDyn<bool>>,
    step: Py<PyArrayDyn<i64>>,
    t_s: Py<PyArrayDyn<f64>>,
    reset: Py<PyArrayDyn<bool>>,
    /// (observations, infos) and (observations, rewards, terminated, truncated, infos).
    reset_tuple: Py<PyTuple>,
    step_tuple: Py<PyTuple>,
}

fn zeros<'py, T: numpy::Element>(py: Python<'py>, shape: &[usize]) -> Bound<'py, PyArrayDyn<T>> {
    PyArrayDyn::<T>::zeros(py, numpy::ndarray::IxDyn(shape), false)
}

/// The address range of a slice (to tell whether an input lies in an output array).
pub fn span<T>(v: &[T]) -> (usize, usize) {
    let lo = v.as_ptr() as usize;
    (lo, lo + std::mem::size_of_val(v))
}

/// Refuses the array `name` if it no longer holds `len` C-contiguous elements or if its memory
/// overlaps one of this call's inputs (`inputs`, address ranges). Every array is checked before
/// the call steps anything, so a refused call changes nothing.
fn check<T: numpy::Element>(
    py: Python<'_>,
    name: &str,
    to: &Py<PyArrayDyn<T>>,
    len: usize,
    inputs: &[(usize, usize)],
) -> PyResult<()> {
    let a = to.bind(py);
    if !a.is_c_contiguous() || a.len() != len {
        return Err(PyValueError::new_err(format!(
            "{name}: the output array was reshaped or made non-contiguous"
        )));
    }
    let lo = a.data() as usize;
    let hi = lo + len * std::mem::size_of::<T>();
    if inputs.iter().any(|&(ilo, ihi)| ilo < hi && lo < ihi) {
        return Err(PyValueError::new_err(format!(
            "{name}: this output array of the environment (copy=False) is also an input of this call: pass a copy"
        )));
    }
    Ok(())
}

/// Copies `from` into the array `to`, which [`check`] accepted for `from.len()` elements in
/// this call.
fn put<T: numpy::Element + Copy>(py: Python<'_>, to: &Py<PyArrayDyn<T>>, from: &[T]) {
    let a = to.bind(py);
    debug_assert!(a.is_c_contiguous() && a.len() == from.len());
    // SAFETY: the array is C-contiguous with `from.len()` elements of T and overlaps none of
    // this call's inputs (checked before the step), and the GIL has been held since, so no
    // Python code read, resized or reshaped it meanwhile. No reference to its memory is made:
    // what Python wrote into it (even an invalid bool) is never read.
    unsafe { std::ptr::copy_nonoverlapping(from.as_ptr(), a.data(), from.len()) };
}

impl Reused {
    pub fn new(py: Python<'_>, b: usize, s: &EnvShape) -> PyResult<Self> {
        let n = s.n;
        let sensors = zeros::<f64>(py, &[b, n, s.sensor_width]);
        let inbox = zeros::<f64>(py, &[b, n, s.slots, s.message_width]);
        let mask = zeros::<bool>(py, &[b, n, s.slots]);
        let alive = zeros::<bool>(py, &[b, n]);
        let rewards = zeros::<f64>(py, &[b, n]);
        let terminated = zeros::<bool>(py, &[b, n]);
        let truncated = zeros::<bool>(py, &[b]);
        let step = zeros::<i64>(py, &[b]);
        let t_s = zeros::<f64>(py, &[b]);
        let reset = zeros::<bool>(py, &[b]);
        let obs = PyDict::new(py);
        obs.set_item("sensors", &sensors)?;
        obs.set_item("inbox", &inbox)?;
        obs.set_item("inbox_mask", &mask)?;
        obs.set_item("alive", &alive)?;
        let infos = PyDict::new(py);
        infos.set_item("step", &step)?;
        infos.set_item("t_s", &t_s)?;
        infos.set_item("reset", &reset)?;
        let reset_tuple = PyTuple::new(py, [obs.as_any(), infos.as_any()])?.unbind();
        let step_tuple = PyTuple::new(
            py,
            [
                obs.as_any(),
                rewards.as_any(),
                terminated.as_any(),
                truncated.as_any(),
                infos.as_any(),
            ],
        )?
        .unbind();
        Ok(Self {
            scratch: Mutex::new(Out::new(b, s)),
            sensors: sensors.unbind(),
            inbox: inbox.unbind(),
            mask: mask.unbind(),
            alive: alive.unbind(),
            rewards: rewards.unbind(),
            terminated: terminated.unbind(),
            truncated: truncated.unbind(),
            step: step.unbind(),
            t_s: t_s.unbind(),
            reset: reset.unbind(),
            reset_tuple,
            step_tuple,
        })
    }

    /// Runs `f` on the Rust-side buffers, copies them into the arrays, and returns the tuple of
    /// a step (`with_step`) or of a reset.
    pub fn fill<'py>(
        &self,
        py: Python<'py>,
        dt_s: f64,
        with_step: bool,
        inputs: &[(usize, usize)],
        f: impl FnOnce(Observations<'_>, StepInfo<'_>) -> Result<(), CoreError>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        // Only the caller's batch lock reaches here, so the scratch is never contended.
        let mut out = self
            .scratch
            .lock()
            .map_err(|_| PyValueError::new_err("the environment failed in an earlier call"))?;
        let (bn, b) = (out.0.alive.len(), out.0.step.len());
        check(py, "sensors", &self.sensors, out.0.sensors.len(), inputs)?;
        check(py, "inbox", &self.inbox, out.0.inbox.len(), inputs)?;
        check(py, "inbox_mask", &self.mask, out.0.inbox_mask.len(), inputs)?;
        check(py, "alive", &self.alive, bn, inputs)?;
        check(py, "truncated", &self.truncated, b, inputs)?;
        check(py, "reset", &self.reset, b, inputs)?;
        check(py, "terminated", &self.terminated, bn, inputs)?;
        check(py, "t_s", &self.t_s, b, inputs)?;
        check(py, "step", &self.step, b, inputs)?;
        check(py, "rewards", &self.rewards, bn, inputs)?;
        crate::errors::guard(|| {
            let (o, i) = out.views();
            f(o, i)
        })
        .map_err(|e| e.into_pyerr(py))?;
        let (terminated, t_s, step) = out.derived(dt_s);
        let o = &out.0;
        put(py, &self.sensors, &o.sensors);
        put(py, &self.inbox, &o.inbox);
        put(py, &self.mask, &o.inbox_mask);
        put(py, &self.alive, &o.alive);
        put(py, &self.truncated, &o.truncated);
        put(py, &self.reset, &o.reset);
        put(py, &self.terminated, &terminated);
        put(py, &self.t_s, &t_s);
        put(py, &self.step, &step);
        put(py, &self.rewards, &vec![0.0; bn]);
        Ok(if with_step {
            self.step_tuple.bind(py).clone()
        } else {
            self.reset_tuple.bind(py).clone()
        })
    }
}
