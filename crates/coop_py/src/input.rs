//! Scenarios in from Python. A scenario is a dict in the scenario-file format, depythonized by
//! serde, except when its robots come as columns of arrays (`{"attach_m": (n, 2), "mass_kg":
//! (n,) or a number}`, see `coop.robots.arrays`): then the columns are read straight from the
//! numpy buffers and serde sees the rest of the dict only. At 10⁵ robots a list of dicts through
//! serde costs more than building the whole run, and the columns cost almost nothing.
//!
//! Nothing here mutates the caller's objects (so `coop.run` needs no defensive copy), and the
//! columns are checked only for shape and type: what a robot must satisfy (finite points,
//! non-negative masses, no two at the same point) is the core's validation, whichever way the
//! robots came.

use crate::depy::Depy;
use coop_core::ScenarioError;
use coop_core::scenario::{RobotSpec, ScenarioSpec, from_value};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Why a scenario could not be read: the scenario's fault, or Python's (an exception raised
/// while looking at it, which is passed on as it is).
pub enum ReadError {
    Scenario(ScenarioError),
    Python(PyErr),
}

impl From<PyErr> for ReadError {
    fn from(e: PyErr) -> Self {
        ReadError::Python(e)
    }
}

impl From<ScenarioError> for ReadError {
    fn from(e: ScenarioError) -> Self {
        ReadError::Scenario(e)
    }
}

impl ReadError {
    pub fn into_pyerr(self, py: Python<'_>) -> PyErr {
        match self {
            ReadError::Scenario(e) => crate::errors::scenario_err(py, e),
            ReadError::Python(e) => e,
        }
    }
}

/// The keys of the robot columns.
const COLUMNS: &str = "attach_m ((n, 2) array) and mass_kg ((n,) array or a number)";

/// Reads a scenario (a dict, or anything serde can walk) without validating it.
pub fn spec_from(obj: &Bound<'_, PyAny>) -> Result<ScenarioSpec, ReadError> {
    if let Ok(d) = obj.cast::<PyDict>()
        && let Some(robots) = d.get_item("robots")?
        && let Ok(columns) = robots.cast::<PyDict>()
    {
        let robots = robots_from_columns(columns)?;
        // A shallow copy with an empty team: serde walks the small rest of the scenario.
        let rest = d.copy()?;
        rest.set_item("robots", PyList::empty(obj.py()))?;
        let mut spec = depythonize_spec(rest.as_any())?;
        spec.robots = robots;
        return Ok(spec);
    }
    depythonize_spec(obj)
}

fn depythonize_spec(obj: &Bound<'_, PyAny>) -> Result<ScenarioSpec, ReadError> {
    Ok(from_value(Depy(obj.clone()))?)
}

fn bad(field: &str, reason: impl Into<String>) -> ReadError {
    ReadError::Scenario(ScenarioError::new(field, reason))
}

/// `obj` as an f64 numpy array: any array-like of real numbers (integers are converted, as
/// they are for a robot dict); booleans, complex numbers, strings and objects are refused.
fn real_array<'py>(
    field: &str,
    obj: &Bound<'py, PyAny>,
) -> Result<Bound<'py, PyArrayDyn<f64>>, ReadError> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => np
            .call_method1("asarray", (obj,))
            .map_err(|e| bad(field, format!("cannot be read as an array: {e}")))?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| bad(field, "cannot be read as an array"))?,
    };
    let dtype = arr.dtype();
    if !matches!(dtype.kind(), b'f' | b'i' | b'u') {
        let name = dtype.str().map(|s| s.to_string()).unwrap_or_default();
        return Err(bad(
            field,
            format!("must hold real numbers, got dtype {name}"),
        ));
    }
    let arr = arr.call_method1("astype", (np.getattr("float64")?,))?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>().map_err(PyErr::from)?)
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [a] => format!("({a},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The team from its columns. Manipulators (robots with an `arm`) have no column form.
fn robots_from_columns(cols: &Bound<'_, PyDict>) -> Result<Vec<RobotSpec>, ReadError> {
    for key in cols.keys() {
        let key: String = key
            .extract()
            .map_err(|_| bad("robots", "column names must be strings"))?;
        match key.as_str() {
            "attach_m" | "mass_kg" => {}
            "arm" => {
                return Err(bad(
                    "robots.arm",
                    "manipulators (robots with an arm) are given as a list of robot dicts, not as arrays",
                ));
            }
            other => {
                return Err(bad(
                    &format!("robots.{other}"),
                    format!("unknown column: robots as arrays take {COLUMNS}"),
                ));
            }
        }
    }
    let attach = cols.get_item("attach_m")?.ok_or_else(|| {
        bad(
            "robots.attach_m",
            format!("missing: robots as arrays take {COLUMNS}"),
        )
    })?;
    let attach = real_array("robots.attach_m", &attach)?;
    let attach = attach
        .try_readonly()
        .map_err(|e| bad("robots.attach_m", e.to_string()))?;
    let a = attach.as_array();
    if a.ndim() != 2 || a.shape()[1] != 2 {
        return Err(bad(
            "robots.attach_m",
            format!(
                "must be an (n, 2) array of body-frame points, got shape {}",
                shape_text(a.shape())
            ),
        ));
    }
    let a = a
        .into_dimensionality::<numpy::ndarray::Ix2>()
        .map_err(|e| bad("robots.attach_m", e.to_string()))?;
    let n = a.nrows();
    let masses = match cols.get_item("mass_kg")? {
        None => Masses::All(0.0),
        Some(m) => {
            let m = real_array("robots.mass_kg", &m)?;
            let m = m
                .try_readonly()
                .map_err(|e| bad("robots.mass_kg", e.to_string()))?;
            let v = m.as_array();
            match v.shape() {
                [] => Masses::All(v.iter().copied().next().unwrap_or(0.0)),
                [k] if *k == n => Masses::Each(v.iter().copied().collect()),
                s => {
                    return Err(bad(
                        "robots.mass_kg",
                        format!(
                            "must be a number or an ({n},) array (one per robot), got shape {}",
                            shape_text(s)
                        ),
                    ));
                }
            }
        }
    };
    Ok((0..n)
        .map(|i| RobotSpec {
            attach_m: [a[[i, 0]], a[[i, 1]]],
            mass_kg: match &masses {
                Masses::All(m) => *m,
                Masses::Each(each) => each[i],
            },
            arm: None,
        })
        .collect())
}

/// One mass for the whole team, or one per robot.
enum Masses {
    All(f64),
    Each(Vec<f64>),
}
