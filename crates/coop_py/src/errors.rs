//! The one mapping from coop_core's error tree onto Python's exceptions.
//!
//! The exception classes live in `coop/errors.py` (so `ScenarioError` can be both a
//! `coop.CoopError` and a `ValueError`); this module only looks them up and raises them. Rust
//! panics are caught at the boundary and become `coop.InternalError`: none reaches Python.

use coop_core::error::{CoreError, ScenarioError};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError};
use pyo3::prelude::*;

fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("coop.errors")?.getattr(name)
}

fn raise(py: Python<'_>, name: &str, msg: String) -> PyErr {
    match class(py, name).and_then(|c| c.call1((msg.clone(),))) {
        Ok(obj) => PyErr::from_value(obj),
        Err(_) => PyRuntimeError::new_err(msg),
    }
}

pub fn scenario_err(py: Python<'_>, e: ScenarioError) -> PyErr {
    let msg = e.to_string();
    match class(py, "ScenarioError").and_then(|c| c.call1((e.field.clone(), e.reason.clone()))) {
        Ok(obj) => PyErr::from_value(obj),
        Err(_) => PyRuntimeError::new_err(msg),
    }
}

pub fn core_err(py: Python<'_>, e: CoreError) -> PyErr {
    let msg = e.to_string();
    match e {
        CoreError::Scenario(s) => scenario_err(py, s),
        CoreError::Graph(g) => scenario_err(py, ScenarioError::new("graph", g.to_string())),
        CoreError::Route(_) => raise(py, "RouteError", msg),
        CoreError::Wire(_) => raise(py, "WireError", msg),
        CoreError::Io(_) => raise(py, "CoopError", msg),
        CoreError::Env { .. } => pyo3::exceptions::PyValueError::new_err(msg),
        // Python's own: what `except MemoryError` catches, and what a failed numpy
        // allocation raises too.
        CoreError::OutOfMemory(_) => PyMemoryError::new_err(msg),
    }
}

/// A failure inside the released-GIL section: either the core's error or a caught panic.
pub enum Failure {
    Core(CoreError),
    Panic(String),
}

impl Failure {
    pub fn into_pyerr(self, py: Python<'_>) -> PyErr {
        match self {
            Failure::Core(e) => core_err(py, e),
            Failure::Panic(m) => {
                let msg = format!("internal error in coop's Rust core (please report it): {m}");
                raise(py, "InternalError", msg)
            }
        }
    }
}

/// Runs `f`, turning a panic into [`Failure::Panic`].
pub fn guard<T>(f: impl FnOnce() -> Result<T, CoreError>) -> Result<T, Failure> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(Failure::Core(e)),
        Err(p) => Err(Failure::Panic(
            p.downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into()),
        )),
    }
}
