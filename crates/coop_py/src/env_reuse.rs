//! `EnvCore(copy=False)`: the step's outputs written into the same numpy arrays every call
//! (and returned in the same tuple), so a small batch pays for no allocation and no new Python
//! object per step. The arrays are overwritten by the next `step` or `reset`; `coop.Env`
//! documents it.

use coop_core::error::CoreError;
use coop_core::sim::env::{EnvShape, Observations, StepInfo};
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

pub struct Reused {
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

    /// Runs `f` on views of the arrays (the GIL held: nothing else touches them meanwhile),
    /// then derives the rest (terminated = ¬alive, t = k·dt, rewards zero); returns the tuple
    /// of a step (`with_step`) or of a reset.
    pub fn fill<'py>(
        &self,
        py: Python<'py>,
        dt_s: f64,
        with_step: bool,
        f: impl FnOnce(Observations<'_>, StepInfo<'_>) -> Result<(), CoreError>,
    ) -> Result<Bound<'py, PyTuple>, crate::errors::Failure> {
        // SAFETY: the arrays are this object's own, C-contiguous and created by it; the GIL is
        // held for the whole call, so no Python code can read or resize them meanwhile, and the
        // slices do not outlive it.
        let (sensors, inbox, mask, alive, trunc, reset) = unsafe {
            (
                self.sensors.bind(py).as_slice_mut(),
                self.inbox.bind(py).as_slice_mut(),
                self.mask.bind(py).as_slice_mut(),
                self.alive.bind(py).as_slice_mut(),
                self.truncated.bind(py).as_slice_mut(),
                self.reset.bind(py).as_slice_mut(),
            )
        };
        let (sensors, inbox, mask, alive, trunc, reset) = (
            sensors.expect("contiguous"),
            inbox.expect("contiguous"),
            mask.expect("contiguous"),
            alive.expect("contiguous"),
            trunc.expect("contiguous"),
            reset.expect("contiguous"),
        );
        let mut step = vec![0u64; trunc.len()];
        crate::errors::guard(|| {
            f(
                Observations {
                    sensors,
                    inbox,
                    inbox_mask: mask,
                    alive,
                },
                StepInfo {
                    step: &mut step,
                    truncated: trunc,
                    reset,
                },
            )
        })?;
        // SAFETY: as above.
        unsafe {
            let alive = self.alive.bind(py).as_slice().expect("contiguous");
            for (t, a) in self
                .terminated
                .bind(py)
                .as_slice_mut()
                .expect("contiguous")
                .iter_mut()
                .zip(alive)
            {
                *t = !a;
            }
            let t_s = self.t_s.bind(py).as_slice_mut().expect("contiguous");
            let ks = self.step.bind(py).as_slice_mut().expect("contiguous");
            for ((t, out), &k) in t_s.iter_mut().zip(ks.iter_mut()).zip(&step) {
                *t = k as f64 * dt_s;
                *out = k as i64;
            }
            self.rewards
                .bind(py)
                .as_slice_mut()
                .expect("contiguous")
                .fill(0.0);
        }
        Ok(if with_step {
            self.step_tuple.bind(py).clone()
        } else {
            self.reset_tuple.bind(py).clone()
        })
    }
}
