//! Many scenarios in one native call (`coop.sweep`): every scenario read and validated first
//! (GIL held, a bad one named by its index before anything runs), then all run with the GIL
//! released once, rayon over scenarios, then every result converted.
//!
//! Inside a batch each scenario runs serially (the batch is the parallel section; a scenario's
//! own `execution.threads` would only oversubscribe the cores). That never changes a result:
//! serial and parallel runs are bit-identical, and the result's metadata keeps the scenario as
//! it was written. While the batch runs, the calling thread only watches for signals, so Ctrl-C
//! stops every scenario at its next progress tick instead of after the whole batch.

use crate::errors::{Failure, guard};
use crate::input::{ReadError, spec_from};
use crate::results;
use coop_core::ScenarioError;
use coop_core::error::CoreError;
use coop_core::scenario::Plan;
use coop_core::sim::{Progress, RunOutput, run_plan};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

/// How often the calling thread looks for a pending signal while the batch runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// A scenario's error, with the scenario's index in front of the field.
fn scenario_error_at(i: usize, e: ScenarioError) -> ScenarioError {
    ScenarioError::new(format!("scenarios[{i}].{}", e.field), e.reason)
}

fn failure_at(i: usize, f: Failure) -> Failure {
    match f {
        Failure::Core(CoreError::Scenario(e)) => {
            Failure::Core(CoreError::Scenario(scenario_error_at(i, e)))
        }
        Failure::Core(CoreError::Graph(g)) => Failure::Core(CoreError::Scenario(
            ScenarioError::new(format!("scenarios[{i}].graph"), g.to_string()),
        )),
        Failure::Core(CoreError::Io(m)) => {
            Failure::Core(CoreError::Io(format!("scenario {i}: {m}")))
        }
        Failure::Core(other) => Failure::Core(other),
        Failure::Panic(m) => Failure::Panic(format!("scenario {i}: {m}")),
    }
}

/// Cancels a run once the batch is cancelled.
struct Cancel<'a>(&'a AtomicBool);

impl Progress for Cancel<'_> {
    fn tick(&mut self, _: u64, _: u64) -> bool {
        !self.0.load(Ordering::Relaxed)
    }
}

/// Runs `work` on another thread while this one (which holds no GIL) polls for signals; a
/// pending signal's exception (KeyboardInterrupt) sets `cancel` and is returned.
fn watching_signals<T: Send>(
    cancel: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> (T, Option<PyErr>) {
    let (done_tx, done_rx) = channel::<()>();
    std::thread::scope(|s| {
        let worker = s.spawn(move || {
            let out = work();
            let _ = done_tx.send(());
            out
        });
        let mut interrupt = None;
        loop {
            match done_rx.recv_timeout(SIGNAL_POLL) {
                Ok(()) | Err(RecvTimeoutError::Disconnected) => break,
                Err(RecvTimeoutError::Timeout) if interrupt.is_none() => {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        interrupt = Some(e);
                        cancel.store(true, Ordering::Relaxed);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {}
            }
        }
        // The worker catches every panic of a run (`guard`); one in rayon itself is re-raised.
        let out = worker
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p));
        (out, interrupt)
    })
}

/// Where a batch runs: on the calling thread, on rayon's global pool (one thread per core, no
/// start-up cost), or on a pool of its own size.
enum Exec {
    Serial,
    Global,
    Pool(rayon::ThreadPool),
}

impl Exec {
    fn new(threads: u32) -> Result<Self, CoreError> {
        match threads {
            1 => Ok(Exec::Serial),
            0 => Ok(Exec::Global),
            t if t as usize == rayon::current_num_threads() => Ok(Exec::Global),
            t => rayon::ThreadPoolBuilder::new()
                .num_threads(t as usize)
                .build()
                .map(Exec::Pool)
                .map_err(|e| CoreError::Io(format!("cannot start worker threads: {e}"))),
        }
    }

    /// Maps `f` over `items` (consumed), results in order.
    fn map_into<T: Send, U: Send>(
        &self,
        items: Vec<T>,
        f: impl Fn(T) -> U + Sync + Send,
    ) -> Vec<U> {
        let par = |items: Vec<T>| items.into_par_iter().with_max_len(1).map(&f).collect();
        match self {
            Exec::Serial => items.into_iter().map(&f).collect(),
            Exec::Global => par(items),
            Exec::Pool(p) => p.install(|| par(items)),
        }
    }

    /// Maps `f` over `items`, results in order.
    fn map<T: Sync, U: Send>(&self, items: &[T], f: impl Fn(&T) -> U + Sync) -> Vec<U> {
        let par = || items.par_iter().with_max_len(1).map(&f).collect();
        match self {
            Exec::Serial => items.iter().map(&f).collect(),
            Exec::Global => par(),
            Exec::Pool(p) => p.install(par),
        }
    }
}

/// Runs every scenario of `scenarios` (a sequence of scenario dicts) on `threads` worker
/// threads (0: one per core) and returns their results in order, each the dict `coop.run`'s
/// native call returns. Bad input in any scenario raises `coop.ScenarioError` with the field
/// prefixed by `scenarios[i].`, before anything runs.
#[pyfunction]
#[pyo3(signature = (scenarios, threads = 0))]
pub fn run_batch<'py>(
    py: Python<'py>,
    scenarios: &Bound<'py, PyAny>,
    threads: u32,
) -> PyResult<Bound<'py, PyList>> {
    let mut specs = Vec::new();
    for (i, item) in scenarios.try_iter()?.enumerate() {
        let spec = spec_from(&item?).map_err(|e| match e {
            ReadError::Scenario(e) => ReadError::Scenario(scenario_error_at(i, e)),
            other => other,
        });
        specs.push(spec.map_err(|e| e.into_pyerr(py))?);
    }
    if threads > coop_core::scenario::MAX_THREADS {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "threads: must be at most {} (0: one per core), got {threads}",
            coop_core::scenario::MAX_THREADS
        )));
    }
    let exec = Exec::new(threads).map_err(|e| Failure::Core(e).into_pyerr(py))?;
    let built = py.detach(|| exec.map_into(specs, |spec| guard(|| Plan::build(spec))));
    let mut plans = Vec::with_capacity(built.len());
    for (i, plan) in built.into_iter().enumerate() {
        plans.push(plan.map_err(|f| failure_at(i, f).into_pyerr(py))?);
    }
    // Serially inside the batch (see the module doc), as written in the results.
    let written: Vec<u32> = plans.iter().map(|p| p.spec.execution.threads).collect();
    for p in &mut plans {
        p.spec.execution.threads = 1;
    }
    let cancel = AtomicBool::new(false);
    let (outs, interrupt) = py.detach(|| {
        watching_signals(&cancel, || {
            exec.map(&plans, |plan| -> Option<Result<RunOutput, Failure>> {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                Some(guard(|| run_plan(plan, &mut Cancel(&cancel))))
            })
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let list = PyList::empty(py);
    for (i, ((mut plan, out), threads)) in plans.into_iter().zip(outs).zip(written).enumerate() {
        let out = match out {
            Some(Ok(out)) => out,
            Some(Err(f)) => return Err(failure_at(i, f).into_pyerr(py)),
            None => {
                return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
                    "batch cancelled",
                ));
            }
        };
        plan.spec.execution.threads = threads;
        list.append(results::to_python(py, plan, out)?)?;
    }
    Ok(list)
}
