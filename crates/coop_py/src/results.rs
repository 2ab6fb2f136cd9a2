//! A run's output as a dict of numpy arrays (moved, not copied) plus its metadata, which stays
//! in Rust ([`RunMeta`]) until Python asks for it.

use coop_core::net::NetCounters;
use coop_core::record::{COLUMNS, ColumnData};
use coop_core::scenario::Plan;
use coop_core::sim::RunOutput;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn arr<'py>(py: Python<'py>, v: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(v.into_pyarray(py).reshape(shape.to_vec())?.into_any())
}

pub fn to_python<'py>(py: Python<'py>, plan: Plan, out: RunOutput) -> PyResult<Bound<'py, PyAny>> {
    let mut r = out.recording;
    let (t, n) = (r.t_s.len(), r.n);
    let d = PyDict::new(py);
    let (estimates, truth) = r.take_series();
    d.set_item("t", std::mem::take(&mut r.t_s).into_pyarray(py))?;
    // Every recorded column under its key, shaped (T, dims…): the table in `record::columns`.
    for (def, data) in r.into_columns() {
        let mut shape = vec![t];
        shape.extend(def.sample_shape(n));
        let a = match data {
            ColumnData::F64(v) => v.into_pyarray(py).reshape(shape)?.into_any(),
            ColumnData::U8(v) => v.into_pyarray(py).reshape(shape)?.into_any(),
            ColumnData::U64(v) => v.into_pyarray(py).reshape(shape)?.into_any(),
        };
        d.set_item(def.key, a)?;
    }
    let est = PyDict::new(py);
    for e in estimates {
        est.set_item(e.name, arr(py, e.data, &[t, n, e.width])?)?;
    }
    d.set_item("estimates", est)?;
    let tru = PyDict::new(py);
    for s in truth {
        tru.set_item(s.column.name, arr(py, s.data, &s.column.shape(t, n))?)?;
    }
    d.set_item("truth", tru)?;
    let totals: Vec<u64> = out
        .net_totals
        .iter()
        .flat_map(NetCounters::to_array)
        .collect();
    d.set_item("net_totals", totals.into_pyarray(py).reshape(vec![n, 8])?)?;
    d.set_item("net_fields", NetCounters::FIELDS.to_vec())?;
    let state: Vec<u64> = out.state_bytes.iter().map(|&b| b as u64).collect();
    d.set_item("state_bytes", state.into_pyarray(py))?;
    // Each warning as (code, robots, text): `coop.RunWarning` is built from it.
    let warnings: Vec<(&str, Vec<u32>, String)> = out
        .warnings
        .into_iter()
        .map(|w| (w.code, w.robots, w.text))
        .collect();
    d.set_item("warnings", warnings)?;
    d.set_item("cancelled", out.cancelled)?;
    d.set_item("verdict", pythonize::pythonize(py, &out.verdict)?)?;
    let meta = RunMeta {
        n,
        steps: out.steps,
        total_mass_kg: out.total_mass_kg,
        total_inertia_kg_m2: out.total_inertia_kg_m2,
        runtime_bytes: out.runtime_bytes,
        plan,
    };
    d.set_item("meta", Bound::new(py, meta)?)?;
    Ok(d.into_any())
}

/// What a run was: the normalised scenario and the graph it built, with the few figures a
/// result needs at once. The scenario and the edge list are the bulk of a large team's result
/// (8 MB of JSON at 10⁵ robots, slower to hand to Python than the run itself), so they leave
/// only when asked, as the JSON text `coop.Result.meta` has always been parsed from.
#[pyclass(frozen, module = "coop._coop")]
pub struct RunMeta {
    #[pyo3(get)]
    n: usize,
    #[pyo3(get)]
    steps: u64,
    #[pyo3(get)]
    total_mass_kg: f64,
    #[pyo3(get)]
    total_inertia_kg_m2: f64,
    /// Bytes the runtime held for the team besides the agents.
    #[pyo3(get)]
    runtime_bytes: usize,
    plan: Plan,
}

#[pymethods]
impl RunMeta {
    /// `algorithm.kind` of the scenario.
    #[getter]
    fn algorithm(&self) -> &'static str {
        self.plan.spec.algorithm.kind()
    }

    #[getter]
    fn rounds_per_step(&self) -> u32 {
        self.plan.spec.rounds_per_step
    }

    /// The whole metadata as JSON text: the scenario normalised (every default filled in), the
    /// graph's edges, the figures above and the versions.
    fn json(&self) -> String {
        let plan = &self.plan;
        serde_json::json!({
            "coop_version": env!("CARGO_PKG_VERSION"),
            "scenario": plan.spec,
            "n": self.n,
            "steps": self.steps,
            "total_mass_kg": self.total_mass_kg,
            "total_inertia_kg_m2": self.total_inertia_kg_m2,
            "runtime_bytes": self.runtime_bytes,
            "graph_edges": plan.graph.edges(),
            "graph_connected": plan.graph.is_connected(),
            "wire_version": coop_core::net::wire::WIRE_VERSION,
        })
        .to_string()
    }

    fn __repr__(&self) -> String {
        format!(
            "RunMeta(algorithm={:?}, n={}, steps={})",
            self.algorithm(),
            self.n,
            self.steps
        )
    }
}

/// The recorder's column table, for `coop.Result` and the docs: one dict per column (key,
/// group, field, channel, sample shape with "n" for the team's size, dtype, doc).
#[pyfunction]
pub fn record_columns<'py>(py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    COLUMNS
        .iter()
        .map(|c| {
            let d = PyDict::new(py);
            d.set_item("key", c.key)?;
            d.set_item("group", c.group)?;
            d.set_item("field", c.field)?;
            let channel = c.channel.map(|ch| {
                serde_json::to_value(ch)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_owned))
                    .unwrap_or_default()
            });
            d.set_item("channel", channel)?;
            let dims = PyList::empty(py);
            for dim in c.dims {
                match dim {
                    coop_core::record::Dim::Robots => dims.append("n")?,
                    coop_core::record::Dim::Fixed(w) => dims.append(*w)?,
                }
            }
            d.set_item("shape", dims)?;
            d.set_item("dtype", c.dtype.numpy())?;
            d.set_item("doc", c.doc)?;
            Ok(d)
        })
        .collect()
}
