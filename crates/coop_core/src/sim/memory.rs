//! What a run will hold in memory, estimated from its plan before anything is allocated, and
//! what this machine can give it: a run that would not fit is refused with a
//! [`ScenarioError`] naming `robots`, instead of aborting in an allocation half-way through
//! set-up (a failed allocation in Rust aborts the process, Python with it).
//!
//! The estimate adds the parts the runtime allocates by team size — agents and their edge
//! states (type sizes, plus what an algorithm keeps on the heap per robot), the message arenas
//! (`latency + 1` rounds of one record per robot), counters, topology, I/O, noise streams,
//! probes and the recording — to what the plan itself holds, with a margin. What the machine
//! has is the least of the memory the kernel says is available, the cgroup's limit less its
//! usage, and the address-space limit (`ulimit -v`) less what the process has mapped.

use crate::algorithms::Footprint;
use crate::error::ScenarioError;
use crate::scenario::{Plan, RobotSpec, recording_size};

/// The estimate of one run, by part (bytes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemoryEstimate {
    pub parts: Vec<(&'static str, u64)>,
}

impl MemoryEstimate {
    #[must_use]
    pub fn total(&self) -> u64 {
        self.parts.iter().map(|(_, b)| b).sum()
    }
}

fn gib(b: u64) -> f64 {
    b as f64 / (1u64 << 30) as f64
}

/// The parts of a run whose robots each cost `f`.
fn parts(plan: &Plan, f: &Footprint) -> MemoryEstimate {
    let spec = &plan.spec;
    let n = plan.n() as u64;
    let e = 2 * plan.graph.edge_count() as u64;
    let width = plan
        .spec
        .algorithm
        .algorithm()
        .probes(plan.n())
        .iter()
        .map(|p| p.width as u64)
        .sum::<u64>();
    let permuted = !plan.layout.is_identity();
    let agents = n * (f.agent_bytes + f.heap_bytes_per_robot) + e * f.edge_bytes;
    let router = (f.router_bytes)(
        plan.n(),
        e as usize,
        permuted,
        &spec.channel,
        spec.execution.wire_roundtrip,
    );
    let noise = if spec.noise.is_zero() { 0 } else { 320 };
    let command = if plan.arms.is_some() {
        8 * crate::model::MAX_DOF as u64
    } else {
        16
    };
    let io = n * (command + 16 + noise);
    let probes = n * width * 8 * if permuted { 2 } else { 1 };
    let plan_bytes = n * (std::mem::size_of::<RobotSpec>() as u64 + 24 + 4) + 4 * e;
    let recording = recording_size(spec).total;
    // What the run hands back once its agents are still held: per robot the final counters
    // (64 B) and state size, the agents by id to read them, then the same counters and sizes
    // as the arrays the binding returns.
    let output = n * (2 * std::mem::size_of::<crate::net::NetCounters>() as u64 + 16 + 16);
    MemoryEstimate {
        parts: vec![
            ("agents", agents),
            ("messages", router),
            ("robot I/O", io + probes),
            ("world", n * f.world_bytes_per_robot),
            ("scenario", plan_bytes),
            ("recording", recording),
            ("results", output),
        ],
    }
}

/// The memory a plan's run will need.
#[must_use]
pub fn estimate(plan: &Plan) -> MemoryEstimate {
    let footprint = plan.spec.algorithm.algorithm().footprint(&plan.setup());
    parts(plan, &footprint)
}

/// Bytes this process can still allocate, as far as the system says; `None` if it does not.
#[must_use]
pub fn available_bytes() -> Option<u64> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let field = |text: &str, key: &str| -> Option<u64> {
        text.lines()
            .find(|l| l.starts_with(key))?
            .split_whitespace()
            .nth(1)?
            .parse()
            .ok()
    };
    let mut limits = Vec::new();
    if let Some(m) = read("/proc/meminfo") {
        if let Some(kb) = field(&m, "MemAvailable:") {
            limits.push(kb * 1024);
        }
    }
    // cgroup v2: the limit of this process's group, less what it uses.
    if let (Some(max), Some(cur)) = (
        read("/sys/fs/cgroup/memory.max"),
        read("/sys/fs/cgroup/memory.current"),
    ) {
        if let (Ok(max), Ok(cur)) = (max.trim().parse::<u64>(), cur.trim().parse::<u64>()) {
            limits.push(max.saturating_sub(cur));
        }
    }
    // `ulimit -v`: the address space left.
    if let (Some(lim), Some(status)) = (read("/proc/self/limits"), read("/proc/self/status")) {
        let soft = lim
            .lines()
            .find(|l| l.starts_with("Max address space"))
            .and_then(|l| l.split_whitespace().nth(3))
            .and_then(|v| v.parse::<u64>().ok());
        if let (Some(soft), Some(vm_kb)) = (soft, field(&status, "VmSize:")) {
            limits.push(soft.saturating_sub(vm_kb * 1024));
        }
    }
    limits.into_iter().min()
}

/// What a copy of a step API's batch holds besides its plan's estimate: its plant. A rapier
/// world (sets, phases and solver buffers; ≈ 56 KB measured for a 4-robot payload with its loop,
/// rounded up) where the load has obstacles or the robots are arms; otherwise the lone body
/// replay (`plant::lone_body`, ≈ 200 bytes; 8.5–13 KiB a copy measured in all for a 4-robot
/// batch, rounded up).
fn copy_plant_bytes(plan: &Plan) -> u64 {
    if plan.arms.is_some() || !plan.plant.obstacles.is_empty() {
        64 << 10
    } else {
        16 << 10
    }
}

/// Refuses a batch of `copies` copies of `plan` ([`crate::sim::env::EnvBatch`]) that would not
/// fit — in `execution.max_memory_bytes` if set (the whole batch), and in what the machine has
/// available — naming `num_envs`. A copy that records nothing (`record = false`) holds no
/// recording: its estimate leaves that part out.
pub fn check_batch(plan: &Plan, copies: u64, record: bool) -> Result<(), ScenarioError> {
    let est = estimate(plan);
    let recording = if record {
        0
    } else {
        est.parts
            .iter()
            .filter(|(name, _)| *name == "recording")
            .map(|(_, b)| b)
            .sum()
    };
    let per_copy = est.total() - recording + copy_plant_bytes(plan);
    let need = with_margin(per_copy.saturating_mul(copies));
    match limit(plan, need) {
        Some((limit, whose)) if need > limit => Err(ScenarioError::new(
            "num_envs",
            format!(
                "{copies} copies need ≈ {:.2} GiB ({:.1} KiB each), more than the {:.2} GiB {whose}",
                gib(need),
                per_copy as f64 / 1024.0,
                gib(limit),
            ),
        )),
        _ => Ok(()),
    }
}

/// What a run of `bytes` needs with a margin of 10 % and 64 MiB for everything else.
fn with_margin(bytes: u64) -> u64 {
    bytes.saturating_add(bytes / 10).saturating_add(64 << 20)
}

/// The limit a run needing `need` bytes must fit in, and whose it is: the lower of
/// `execution.max_memory_bytes` and what the machine has available; `None` when there is none
/// to check (small runs without a cap need no look at the machine: a batch builds thousands
/// of small plans).
fn limit(plan: &Plan, need: u64) -> Option<(u64, &'static str)> {
    let cap = plan.spec.execution.max_memory_bytes;
    if cap.is_none() && need <= SMALL_RUN {
        return None;
    }
    match (cap, available_bytes()) {
        (Some(c), Some(m)) if c <= m => Some((c, "execution.max_memory_bytes")),
        (Some(c), None) => Some((c, "execution.max_memory_bytes")),
        (_, Some(m)) => Some((m, "this machine has available")),
        (None, None) => None,
    }
}

/// Runs below this need no look at the machine.
const SMALL_RUN: u64 = 512 << 20;

/// Refuses a run that would not fit: in `execution.max_memory_bytes` if set, and in what the
/// machine has available (with a margin of 10 % and 64 MiB for everything else).
pub fn check(plan: &Plan) -> Result<(), ScenarioError> {
    let est = estimate(plan);
    let need = with_margin(est.total());
    let Some((limit, whose)) = limit(plan, need) else {
        return Ok(());
    };
    if need <= limit {
        return Ok(());
    }
    let by_part: Vec<String> = est
        .parts
        .iter()
        .filter(|(_, b)| *b > 0)
        .map(|(name, b)| format!("{name} {:.2}", gib(*b)))
        .collect();
    let field = if est
        .parts
        .iter()
        .max_by_key(|(_, b)| *b)
        .is_some_and(|(name, _)| *name == "recording")
    {
        "record"
    } else {
        "robots"
    };
    Err(ScenarioError::new(
        field,
        format!(
            "{} robots need ≈ {:.2} GiB ({} GiB), more than the {:.2} GiB {whose}: run fewer robots, \
             record less (record.every, record.channels), or raise the limit",
            plan.n(),
            gib(need),
            by_part.join(", "),
            gib(limit),
        ),
    ))
}
