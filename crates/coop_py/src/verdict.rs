//! The verdict of a saved or finished result with other tolerances: the core's judge
//! (`coop_core::verdict::judge`) run on the result's arrays, exactly as the run judged its own
//! recording. `coop.Result.verdict(tolerances=…)` calls it.

use coop_core::algorithms::Team;
use coop_core::verdict::{self, Recorded, TruthView};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pythonize::pythonize;
use std::collections::BTreeMap;

type Array<'py> = PyReadonlyArrayDyn<'py, f64>;

fn slice<'a>(name: &str, a: &'a Array<'_>, len: usize) -> PyResult<&'a [f64]> {
    let s = a
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name}: the array must be C-contiguous")))?;
    if s.len() == len {
        Ok(s)
    } else {
        Err(PyValueError::new_err(format!(
            "{name}: expected {len} values, got shape {:?}",
            a.shape()
        )))
    }
}

fn optional<'a>(name: &str, a: Option<&'a Array<'_>>, len: usize) -> PyResult<Option<&'a [f64]>> {
    a.map(|a| slice(name, a, len)).transpose()
}

/// Judges a result's arrays: `scenario` is its normalised scenario (the algorithm and the
/// channel's faults), `tolerances` overrides the scenario's and the algorithm's by key.
#[pyfunction]
#[pyo3(signature = (scenario, tolerances, t, alive, estimates, truth, pose=None, com=None, twist=None))]
#[allow(clippy::too_many_arguments)]
pub fn judge<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    tolerances: BTreeMap<String, f64>,
    t: Array<'py>,
    alive: PyReadonlyArrayDyn<'py, u8>,
    estimates: &Bound<'py, PyDict>,
    truth: &Bound<'py, PyDict>,
    pose: Option<Array<'py>>,
    com: Option<Array<'py>>,
    twist: Option<Array<'py>>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = crate::input::spec_from(scenario).map_err(|e| e.into_pyerr(py))?;
    let algorithm = spec.algorithm.algorithm();
    let judging = algorithm
        .judging(&Team::of(&spec))
        .with_tolerances("verdict.tolerances", &spec.verdict.tolerances)
        .and_then(|j| j.with_tolerances("tolerances", &tolerances))
        .map_err(|e| crate::errors::scenario_err(py, e))?;
    let n = spec.robots.len();
    let t_s = t
        .as_slice()
        .map_err(|_| PyValueError::new_err("t: the array must be C-contiguous"))?;
    let samples = t_s.len();
    let alive_s = alive
        .as_slice()
        .map_err(|_| PyValueError::new_err("alive: the array must be C-contiguous"))?;
    if alive_s.len() != samples * n {
        return Err(PyValueError::new_err(format!(
            "alive: expected {} values, got {}",
            samples * n,
            alive_s.len()
        )));
    }
    // Borrow every array first, then slice them: the views must outlive the slices.
    let est: Vec<(String, Array<'py>)> = estimates
        .iter()
        .map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<Array<'py>>()?)))
        .collect::<PyResult<_>>()?;
    let tru: Vec<(String, Array<'py>)> = truth
        .iter()
        .map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<Array<'py>>()?)))
        .collect::<PyResult<_>>()?;
    let mut rec = Recorded {
        n,
        t_s,
        alive: alive_s,
        ..Recorded::default()
    };
    for (name, a) in &est {
        let width = a.shape().get(2).copied().unwrap_or(1);
        rec.estimates
            .push((name.as_str(), width, slice(name, a, samples * n * width)?));
    }
    for column in algorithm.truth_columns() {
        if let Some((name, a)) = tru.iter().find(|(k, _)| k == column.name) {
            let rows = if column.constant { 1 } else { samples };
            rec.truth.push(TruthView {
                column: *column,
                data: slice(name, a, rows * column.len(n))?,
            });
        }
    }
    rec.payload_pose = optional("pose", pose.as_ref(), samples * 3)?;
    rec.payload_com = optional("com", com.as_ref(), samples * 2)?;
    rec.payload_twist = optional("twist", twist.as_ref(), samples * 3)?;
    let v = verdict::judge(&judging, &verdict::fault_times_s(&spec.channel), &rec);
    let warnings: Vec<(&str, Vec<u32>, String)> = verdict::warnings(&v, n)
        .into_iter()
        .map(|w| (w.code, w.robots, w.text))
        .collect();
    let out = pythonize(py, &v)?;
    out.set_item("warnings", warnings)?;
    Ok(out)
}
