//! The benchmark workloads of `coop_core::workloads`, for `python -m coop bench`: the same
//! scenarios `cargo bench` steps, handed to Python as scenario dicts so that the benchmark
//! times what users run (`coop.run`), robots as columns (a 10⁶-robot list of dicts would cost
//! more to build than to run).

use crate::errors::scenario_err;
use coop_core::ScenarioError;
use coop_core::workloads::{Workload, scenario, warmup_steps};
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pythonize::pythonize;

fn workload(py: Python<'_>, name: &str) -> PyResult<Workload> {
    Workload::from_name(name).ok_or_else(|| {
        let known: Vec<_> = Workload::ALL.iter().map(|w| w.name()).collect();
        scenario_err(
            py,
            ScenarioError::new(
                "workload",
                format!("unknown workload {name:?} (known: {})", known.join(", ")),
            ),
        )
    })
}

/// The workloads' names, in the core's order.
#[pyfunction]
pub fn workload_names() -> Vec<&'static str> {
    Workload::ALL.iter().map(|w| w.name()).collect()
}

/// What a workload is: `algorithm`, `warmup_steps` (played before timing, so that its
/// estimators are running), `max_n` (None: any team) and `needs_physics`.
#[pyfunction]
pub fn workload_info<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let w = workload(py, name)?;
    let d = PyDict::new(py);
    d.set_item("name", w.name())?;
    d.set_item("algorithm", w.algorithm())?;
    d.set_item("warmup_steps", warmup_steps(w))?;
    d.set_item("max_n", (w.max_n() != usize::MAX).then_some(w.max_n()))?;
    d.set_item("needs_physics", w.needs_physics())?;
    Ok(d)
}

/// The scenario dict of workload `name` for `n` robots (robots as `attach_m`/`mass_kg` arrays;
/// duration far beyond any benchmark, recording only t = 0 and the end).
#[pyfunction]
#[pyo3(signature = (name, n, physics = true, threads = 1))]
pub fn workload_scenario<'py>(
    py: Python<'py>,
    name: &str,
    n: usize,
    physics: bool,
    threads: u32,
) -> PyResult<Bound<'py, PyAny>> {
    let w = workload(py, name)?;
    if !(2..=u32::MAX as usize / 2).contains(&n) {
        return Err(scenario_err(
            py,
            ScenarioError::new("n", format!("a workload needs 2 or more robots, got {n}")),
        ));
    }
    let mut spec = scenario(w, n, physics, threads);
    let robots = std::mem::take(&mut spec.robots);
    let attach: Vec<f64> = robots.iter().flat_map(|r| r.attach_m).collect();
    let mass: Vec<f64> = robots.iter().map(|r| r.mass_kg).collect();
    drop(robots);
    let d = pythonize(py, &spec)?;
    let cols = PyDict::new(py);
    cols.set_item("attach_m", attach.into_pyarray(py).reshape(vec![n, 2])?)?;
    cols.set_item("mass_kg", mass.into_pyarray(py))?;
    d.set_item("robots", cols)?;
    Ok(d)
}
