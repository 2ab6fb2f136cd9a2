//! Progress reporting from the released-GIL run back to a Python callable.

use coop_core::sim::Progress;
use pyo3::prelude::*;

pub struct PyProgress {
    callback: Option<Py<PyAny>>,
    error: Option<PyErr>,
}

impl PyProgress {
    pub fn new(callback: Option<Py<PyAny>>) -> Self {
        Self {
            callback,
            error: None,
        }
    }

    /// The exception that cancelled the run (KeyboardInterrupt, or one the callback raised).
    pub fn take_error(&mut self) -> Option<PyErr> {
        self.error.take()
    }
}

impl Progress for PyProgress {
    fn tick(&mut self, done: u64, total: u64) -> bool {
        if self.error.is_some() {
            return false;
        }
        Python::attach(|py| {
            if let Err(e) = py.check_signals() {
                self.error = Some(e);
                return false;
            }
            let Some(cb) = &self.callback else {
                return true;
            };
            match cb.call1(py, (done, total)) {
                Ok(r) => !r.bind(py).is(pyo3::types::PyBool::new(py, false)),
                Err(e) => {
                    self.error = Some(e);
                    false
                }
            }
        })
    }
}
