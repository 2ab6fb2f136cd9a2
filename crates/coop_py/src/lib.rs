//! `coop._coop`: the thin pyo3 layer over coop_core. Scenarios come in as Python dicts (robots
//! optionally as numpy columns, see `input`), one at a time (`run`) or many in one call
//! (`batch`); results leave as numpy arrays handed over without a copy, their metadata kept
//! native until asked for (`results`). Nothing here computes anything that coop_core does not;
//! see DESIGN.md ("pure Rust function first, thin wrapper second").

mod batch;
mod depy;
mod env;
mod env_reuse;
mod errors;
mod input;
mod progress;
mod results;
mod verdict;
mod workloads;

use coop_core::algorithms::transport_pi::{BermanGeometry, analyze};
use coop_core::scenario::{Plan, from_json_str, from_toml_str};
use errors::{core_err, guard, scenario_err};
use pyo3::prelude::*;
use pythonize::{depythonize, pythonize};

/// Validates and resolves a scenario dict; a panic in there becomes `coop.InternalError`.
fn plan_from(obj: &Bound<'_, PyAny>) -> PyResult<Plan> {
    let spec = input::spec_from(obj).map_err(|e| e.into_pyerr(obj.py()))?;
    guard(|| Plan::build(spec)).map_err(|e| e.into_pyerr(obj.py()))
}

/// Runs a scenario (a dict) with the GIL released. `progress(done, total)` is called about 200
/// times; returning False, or a pending KeyboardInterrupt, cancels the run.
#[pyfunction]
#[pyo3(signature = (scenario, progress=None))]
fn run<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let plan = plan_from(scenario)?;
    let mut prog = progress::PyProgress::new(progress);
    let out = py.detach(|| guard(|| coop_core::sim::run_plan(&plan, &mut prog)));
    if let Some(err) = prog.take_error() {
        return Err(err);
    }
    let out = out.map_err(|e| e.into_pyerr(py))?;
    results::to_python(py, plan, out)
}

/// Validates a scenario dict and returns it normalised (every default filled in).
#[pyfunction]
fn normalize<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let plan = plan_from(scenario)?;
    Ok(pythonize(py, &plan.spec)?)
}

/// Parses a TOML scenario file's text into a normalised dict (not yet validated).
#[pyfunction]
fn parse_toml<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    let spec = from_toml_str(text).map_err(|e| scenario_err(py, e))?;
    Ok(pythonize(py, &spec)?)
}

/// Parses a JSON scenario's text into a normalised dict (not yet validated).
#[pyfunction]
fn parse_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    let spec = from_json_str(text).map_err(|e| scenario_err(py, e))?;
    Ok(pythonize(py, &spec)?)
}

/// Writes a scenario dict as TOML text (the scenario-file format), validated first.
/// The scenario format's JSON Schema (text), derived from the core's serde types.
#[pyfunction]
fn scenario_schema() -> String {
    coop_core::scenario::json_schema()
}

#[pyfunction]
fn to_toml(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    let plan = plan_from(scenario)?;
    toml::to_string(&plan.spec).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}

/// (n, edges, connected).
type GraphSummary = (u32, Vec<(u32, u32)>, bool);

/// The communication graph a scenario builds: (n, sorted edge list, connected).
#[pyfunction]
fn graph_of(scenario: &Bound<'_, PyAny>) -> PyResult<GraphSummary> {
    let plan = plan_from(scenario)?;
    Ok((
        plan.graph.n(),
        plan.graph.edges(),
        plan.graph.is_connected(),
    ))
}

/// Farivarnejad & Berman's closed-loop analysis (c_t, c_r, ξ, f_s, f_c, r_g, r_c, eig Q, ε by
/// (26) and (29)) for a geometry dict with the fields of `BermanGeometry`.
#[pyfunction]
fn berman_analysis<'py>(
    py: Python<'py>,
    geometry: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let g: BermanGeometry = depythonize(geometry)?;
    if g.robot_attach_in_body.len() != g.robot_mass_kg.len() || g.robot_attach_in_body.is_empty() {
        return Err(scenario_err(
            py,
            coop_core::ScenarioError::new(
                "robot_mass_kg",
                "needs one mass per robot, and at least one robot",
            ),
        ));
    }
    let a = guard(|| Ok(analyze(&g))).map_err(|e| e.into_pyerr(py))?;
    Ok(pythonize(py, &a)?)
}

/// Encodes a message into a wire envelope (for inspection and tests of the wire format).
#[pyfunction]
fn wire_encode_f64<'py>(
    py: Python<'py>,
    sender: u32,
    receiver: u32,
    round: u64,
    seq: u64,
    value: f64,
) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
    let bytes = coop_core::net::wire::encode(sender, receiver, round, seq, &value)
        .map_err(|e| core_err(py, e.into()))?;
    Ok(pyo3::types::PyBytes::new(py, &bytes))
}

/// Decodes an envelope carrying one f64: (from, to, round, seq, value). Malformed bytes raise
/// `coop.WireError`.
#[pyfunction]
fn wire_decode_f64(py: Python<'_>, data: &[u8]) -> PyResult<(u32, u32, u64, u64, f64)> {
    let (env, v): (_, f64) =
        coop_core::net::wire::decode(data).map_err(|e| core_err(py, e.into()))?;
    Ok((env.from, env.to, env.round, env.seq, v))
}

#[pymodule]
fn _coop(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("WIRE_VERSION", coop_core::net::wire::WIRE_VERSION)?;
    m.add("MAX_THREADS", coop_core::scenario::MAX_THREADS)?;
    m.add_class::<results::RunMeta>()?;
    m.add_class::<env::EnvCore>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(results::record_columns, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_schema, m)?)?;
    m.add_function(wrap_pyfunction!(batch::run_batch, m)?)?;
    m.add_function(wrap_pyfunction!(workloads::workload_names, m)?)?;
    m.add_function(wrap_pyfunction!(workloads::workload_info, m)?)?;
    m.add_function(wrap_pyfunction!(workloads::workload_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(normalize, m)?)?;
    m.add_function(wrap_pyfunction!(verdict::judge, m)?)?;
    m.add_function(wrap_pyfunction!(parse_toml, m)?)?;
    m.add_function(wrap_pyfunction!(parse_json, m)?)?;
    m.add_function(wrap_pyfunction!(graph_of, m)?)?;
    m.add_function(wrap_pyfunction!(to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(berman_analysis, m)?)?;
    m.add_function(wrap_pyfunction!(wire_encode_f64, m)?)?;
    m.add_function(wrap_pyfunction!(wire_decode_f64, m)?)?;
    Ok(())
}
