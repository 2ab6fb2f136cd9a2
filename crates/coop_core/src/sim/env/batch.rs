//! A batch of copies of one scenario, stepped together (see [`super`] for the semantics).

use super::copy::{ActRows, Driven, Finished, ObsRows, build};
use super::{EnvShape, MAX_MESSAGE_WIDTH, copy_seed};
use crate::error::CoreError;
use crate::scenario::Plan;
use crate::sim::{Notes, RunOutput, pool_for, reports};
use crate::warning::Warning;
use nalgebra::Vector2;
use rayon::prelude::*;
use std::sync::Arc;

/// The messages of an action: none, one per robot for all its neighbours, or one per
/// (robot, neighbour slot). `send` masks which are sent (all when `None`).
#[derive(Debug, Clone, Copy)]
pub enum Messages<'a> {
    None,
    /// `values`: (copies, n, width); `send`: (copies, n).
    Broadcast {
        values: &'a [f64],
        send: Option<&'a [bool]>,
    },
    /// `values`: (copies, n, slots, width); `send`: (copies, n, slots).
    PerNeighbor {
        values: &'a [f64],
        send: Option<&'a [bool]>,
    },
}

/// Every copy's actions: `command` (copies, n, command width) and the messages.
#[derive(Debug, Clone, Copy)]
pub struct Actions<'a> {
    pub command: &'a [f64],
    pub messages: Messages<'a>,
}

/// Where observations are written: `sensors` (copies, n, sensor width), `inbox` (copies, n,
/// slots, width), `inbox_mask` (copies, n, slots), `alive` (copies, n).
pub struct Observations<'a> {
    pub sensors: &'a mut [f64],
    pub inbox: &'a mut [f64],
    pub inbox_mask: &'a mut [bool],
    pub alive: &'a mut [bool],
}

/// Owned observation and step-info arrays for a whole batch, shaped for it: what a caller
/// steps into ([`Buffers::views`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Buffers {
    pub sensors: Vec<f64>,
    pub inbox: Vec<f64>,
    pub inbox_mask: Vec<bool>,
    pub alive: Vec<bool>,
    pub step: Vec<u64>,
    pub truncated: Vec<bool>,
    pub reset: Vec<bool>,
}

impl Buffers {
    /// Zeroed arrays for `copies` copies of `shape`.
    #[must_use]
    pub fn new(copies: usize, s: &EnvShape) -> Self {
        Self {
            sensors: vec![0.0; copies * s.n * s.sensor_width],
            inbox: vec![0.0; copies * s.n * s.slots * s.message_width],
            inbox_mask: vec![false; copies * s.n * s.slots],
            alive: vec![false; copies * s.n],
            step: vec![0; copies],
            truncated: vec![false; copies],
            reset: vec![false; copies],
        }
    }

    /// Views to hand to [`EnvBatch::reset`] and [`EnvBatch::step`].
    pub fn views(&mut self) -> (Observations<'_>, StepInfo<'_>) {
        (
            Observations {
                sensors: &mut self.sensors,
                inbox: &mut self.inbox,
                inbox_mask: &mut self.inbox_mask,
                alive: &mut self.alive,
            },
            StepInfo {
                step: &mut self.step,
                truncated: &mut self.truncated,
                reset: &mut self.reset,
            },
        )
    }
}

/// Per copy: the step observed (k, t = k·dt), whether it is the run's last (t = duration: the
/// episode is truncated), and whether this call reset the copy (its actions were not used).
pub struct StepInfo<'a> {
    pub step: &'a mut [u64],
    pub truncated: &'a mut [bool],
    pub reset: &'a mut [bool],
}

/// One copy's current episode.
struct Episode {
    run: Box<dyn Driven>,
    episode: u64,
    notes: Notes,
    /// The last step was played: the copy waits for a reset.
    over: bool,
    /// Its run was handed out by `finish` (`run` is what stays of it).
    taken: bool,
    /// Every robot had crashed at the last observation: the episode is over (terminated).
    all_crashed: bool,
    /// The seed its noise and drops are drawn from ([`copy_seed`]).
    seed: u64,
    /// The observation of t = duration, shown again by the step that plays it (without
    /// autoreset), whose own observation would lie past the run.
    final_obs: Option<FinalObs>,
}

/// A copy's observation rows, kept.
struct FinalObs {
    sensors: Vec<f64>,
    inbox: Vec<f64>,
    mask: Vec<bool>,
    alive: Vec<bool>,
}

impl FinalObs {
    fn of(rows: &ObsRows<'_>) -> Self {
        Self {
            sensors: rows.sensors.to_vec(),
            inbox: rows.inbox.to_vec(),
            mask: rows.inbox_mask.to_vec(),
            alive: rows.alive.to_vec(),
        }
    }

    fn show(&self, rows: ObsRows<'_>) {
        rows.sensors.copy_from_slice(&self.sensors);
        rows.inbox.copy_from_slice(&self.inbox);
        rows.inbox_mask.copy_from_slice(&self.mask);
        rows.alive.copy_from_slice(&self.alive);
    }
}

/// B copies of one scenario whose robots are driven from outside ([`super`]).
pub struct EnvBatch {
    plan: Plan,
    shape: EnvShape,
    copies: Vec<Episode>,
    base_seed: u64,
    record: bool,
    autoreset: bool,
    pool: Option<Arc<rayon::ThreadPool>>,
    /// (n, slots) neighbour ids, −1 past a robot's degree.
    neighbors: Vec<i64>,
    warnings: Vec<Warning>,
    num_copies: usize,
}

/// Consecutive rows of `per` elements of `v` (empty rows when `per` is 0).
struct Rows<'a, T> {
    rest: &'a mut [T],
    per: usize,
}

fn rows<T>(v: &mut [T], per: usize) -> Rows<'_, T> {
    Rows { rest: v, per }
}

impl<'a, T> Rows<'a, T> {
    fn next(&mut self) -> &'a mut [T] {
        let (row, rest) = std::mem::take(&mut self.rest).split_at_mut(self.per);
        self.rest = rest;
        row
    }
}

/// `n·width` per copy, checked.
fn per_copy(field: &str, got: usize, copies: usize, per: usize) -> Result<(), CoreError> {
    if got == copies * per {
        Ok(())
    } else {
        Err(CoreError::Env {
            field: field.into(),
            reason: format!("needs {copies}×{per} values, got {got}"),
        })
    }
}

impl EnvBatch {
    /// `copies` copies of `plan` (whose algorithm must be driven from outside:
    /// [`crate::algorithms::Algorithm::external`]). `record`: keep each copy's recording for
    /// [`EnvBatch::finish`]. `autoreset`: a copy whose episode ended is reset by the next
    /// `step` (its actions then unused), instead of refusing to step. `threads`: 0 one per
    /// core, 1 serial. Call [`EnvBatch::reset`] before the first step.
    pub fn new(
        plan: Plan,
        copies: usize,
        record: bool,
        autoreset: bool,
        threads: u32,
    ) -> Result<Self, CoreError> {
        let algorithm = plan.spec.algorithm.algorithm();
        let Some(external) = algorithm.external() else {
            return Err(CoreError::Env {
                field: "algorithm.kind".into(),
                reason: format!(
                    "\"{}\" builds its own agents; an environment drives robots whose agents \
                     come from outside (kind \"python\")",
                    plan.spec.algorithm.kind()
                ),
            });
        };
        if copies == 0 {
            return Err(CoreError::Env {
                field: "num_envs".into(),
                reason: "needs at least one copy".into(),
            });
        }
        // A copy whose robots have all crashed has ended, and autoreset starts its next
        // episode: with every robot crashed at t = 0 that would be every step, forever.
        let mut down_at_start = vec![false; plan.n()];
        for c in &plan.spec.channel.crashes {
            if c.t_s <= 0.0 {
                if let Some(d) = down_at_start.get_mut(c.robot as usize) {
                    *d = true;
                }
            }
        }
        if down_at_start.iter().all(|&d| d) {
            return Err(CoreError::Env {
                field: "channel.crashes".into(),
                reason: "every robot crashes at t = 0: an episode would end before its first step"
                    .into(),
            });
        }
        debug_assert!(external.message_width <= MAX_MESSAGE_WIDTH);
        crate::sim::memory::check_batch(&plan, copies as u64, record)?;
        let n = plan.n();
        let dof = plan.arms.as_ref().map_or(0, |a| {
            a.robots.iter().map(|m| m.arm.dof()).max().unwrap_or(0)
        });
        let slots = (0..n as u32)
            .map(|i| plan.graph.degree(i))
            .max()
            .unwrap_or(0);
        let shape = EnvShape {
            n,
            slots,
            message_width: external.message_width,
            sensor_width: if dof > 0 { 3 * dof + 3 } else { 4 },
            command_width: if dof > 0 { dof } else { 2 },
            dof,
        };
        let mut neighbors = vec![-1i64; n * slots];
        for i in 0..n {
            for (s, &j) in plan.graph.neighbors(i as u32).iter().enumerate() {
                neighbors[i * slots + s] = i64::from(j);
            }
        }
        let pool = if threads == 1 || copies == 1 {
            None
        } else {
            Some(pool_for(threads)?)
        };
        let mut warnings = algorithm.warnings(&plan.setup());
        warnings.extend(reports::scenario_warnings(&plan));
        Ok(Self {
            base_seed: plan.spec.seed,
            shape,
            copies: Vec::new(),
            num_copies: copies,
            record,
            autoreset,
            pool,
            neighbors,
            warnings,
            plan,
        })
    }

    #[must_use]
    pub fn shape(&self) -> EnvShape {
        self.shape
    }

    #[must_use]
    pub fn num_copies(&self) -> usize {
        self.num_copies
    }

    /// (n, slots) neighbour ids of each robot's inbox slots, −1 past its degree.
    #[must_use]
    pub fn neighbors(&self) -> &[i64] {
        &self.neighbors
    }

    /// The plan every copy is built from (its seed is the scenario's).
    #[must_use]
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// What the scenario and its algorithm warn about (once for the batch).
    #[must_use]
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// The seed copy `b`'s current episode draws from (`None` before the first reset).
    #[must_use]
    pub fn seed_of(&self, b: usize) -> Option<u64> {
        self.copies.get(b).map(|c| c.seed)
    }

    /// Whether copy `b` has been reset and not yet played its last step.
    #[must_use]
    pub fn running(&self, b: usize) -> bool {
        self.copies.get(b).is_some_and(|c| !c.over)
    }

    fn check_obs(&self, obs: &Observations<'_>, info: &StepInfo<'_>) -> Result<(), CoreError> {
        let (b, sh) = (self.num_copies, &self.shape);
        per_copy(
            "observations.sensors",
            obs.sensors.len(),
            b,
            sh.n * sh.sensor_width,
        )?;
        per_copy(
            "observations.inbox",
            obs.inbox.len(),
            b,
            sh.n * sh.slots * sh.message_width,
        )?;
        per_copy(
            "observations.inbox_mask",
            obs.inbox_mask.len(),
            b,
            sh.n * sh.slots,
        )?;
        per_copy("observations.alive", obs.alive.len(), b, sh.n)?;
        per_copy("info.step", info.step.len(), b, 1)?;
        per_copy("info.truncated", info.truncated.len(), b, 1)?;
        per_copy("info.reset", info.reset.len(), b, 1)
    }

    /// Starts a new episode in every copy (`seed`: the new base seed; `None` keeps it and
    /// continues each copy's episode count) and observes its first step.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        obs: Observations<'_>,
        info: StepInfo<'_>,
    ) -> Result<(), CoreError> {
        self.check_obs(&obs, &info)?;
        let next: Vec<u64> = match seed {
            Some(s) => {
                self.base_seed = s;
                vec![0; self.num_copies]
            }
            None => (0..self.num_copies)
                .map(|b| self.copies.get(b).map_or(0, |c| c.episode + 1))
                .collect(),
        };
        let which: Vec<(usize, u64)> = next.into_iter().enumerate().collect();
        self.copies.clear();
        self.copies = self.build_copies(&which)?;
        let all = vec![true; self.num_copies];
        self.for_each(None, obs, info, &all)
    }

    /// The episodes `(copy, episode)` of `which`, in its order, built on the batch's threads
    /// (each depends on its copy and episode only: the same bits serially or in parallel).
    fn build_copies(&self, which: &[(usize, u64)]) -> Result<Vec<Episode>, CoreError> {
        let (plan, base_seed, record) = (&self.plan, self.base_seed, self.record);
        let one = |&(b, episode): &(usize, u64)| build_copy(plan, base_seed, record, b, episode);
        match &self.pool {
            Some(pool) if which.len() > 1 => pool.install(|| which.par_iter().map(one).collect()),
            _ => which.iter().map(one).collect(),
        }
    }

    /// Refuses actions that are not finite or not shaped for the batch, before any copy moves.
    fn check_actions(&self, act: &Actions<'_>) -> Result<(), CoreError> {
        let (b, sh) = (self.num_copies, &self.shape);
        per_copy(
            "actions.command",
            act.command.len(),
            b,
            sh.n * sh.command_width,
        )?;
        let finite = |field: &str, v: &[f64], per: usize| -> Result<(), CoreError> {
            match v.iter().position(|x| !x.is_finite()) {
                None => Ok(()),
                Some(at) => Err(CoreError::Env {
                    field: field.into(),
                    reason: format!(
                        "not finite ({}) at copy {}, robot {}",
                        v[at],
                        at / (sh.n * per).max(1),
                        (at / per.max(1)) % sh.n.max(1)
                    ),
                }),
            }
        };
        finite("actions.command", act.command, sh.command_width)?;
        let (values, send, per, send_per) = match act.messages {
            Messages::None => return Ok(()),
            Messages::Broadcast { values, send } => (values, send, sh.message_width, 1),
            Messages::PerNeighbor { values, send } => {
                (values, send, sh.slots * sh.message_width, sh.slots)
            }
        };
        if sh.message_width == 0 {
            return Err(CoreError::Env {
                field: "actions.message".into(),
                reason: "the scenario's algorithm.message_width is 0: its robots send nothing"
                    .into(),
            });
        }
        per_copy("actions.message", values.len(), b, sh.n * per)?;
        if let Some(s) = send {
            per_copy("actions.send", s.len(), b, sh.n * send_per)?;
        }
        finite("actions.message", values, per)
    }

    /// Plays one step of every copy with `act` and observes the next. With `autoreset`, a copy
    /// whose last step was observed (`truncated`) or whose robots have all crashed is reset
    /// instead (its action unused). Without, a copy whose last step was observed plays it once
    /// more (recorded, not integrated: a recording ends with the commands of t = duration) and
    /// then refuses further steps until a reset.
    pub fn step(
        &mut self,
        act: Actions<'_>,
        obs: Observations<'_>,
        info: StepInfo<'_>,
    ) -> Result<(), CoreError> {
        self.check_obs(&obs, &info)?;
        self.check_actions(&act)?;
        if self.copies.len() != self.num_copies {
            return Err(CoreError::Env {
                field: "step".into(),
                reason: "call reset() before the first step".into(),
            });
        }
        let mut fresh = vec![false; self.num_copies];
        let mut rebuild = Vec::new();
        for (b, f) in fresh.iter_mut().enumerate() {
            let c = &self.copies[b];
            let ended = c.run.k() == c.run.last() || c.all_crashed;
            if c.taken && !self.autoreset {
                return Err(CoreError::Env {
                    field: "step".into(),
                    reason: format!("copy {b}'s run was taken (result()): reset() first"),
                });
            }
            if c.over || (self.autoreset && ended) {
                if !self.autoreset {
                    return Err(CoreError::Env {
                        field: "step".into(),
                        reason: format!(
                            "copy {b} has played its last step (t = duration): reset() first"
                        ),
                    });
                }
                rebuild.push((b, c.episode + 1));
                *f = true;
            }
        }
        for (&(b, _), copy) in rebuild.iter().zip(self.build_copies(&rebuild)?) {
            self.copies[b] = copy;
        }
        self.for_each(Some(act), obs, info, &fresh)
    }

    /// Every copy: acts (unless `fresh`), then observes (unless it has just played its last
    /// step), in parallel.
    fn for_each(
        &mut self,
        act: Option<Actions<'_>>,
        obs: Observations<'_>,
        info: StepInfo<'_>,
        fresh: &[bool],
    ) -> Result<(), CoreError> {
        let sh = self.shape;
        let (n, s_w, k_n, m_w, c_w) = (
            sh.n,
            sh.sensor_width,
            sh.slots,
            sh.message_width,
            sh.command_width,
        );
        fn split(v: &[f64], per: usize, b: usize) -> &[f64] {
            &v[b * per..(b + 1) * per]
        }
        let mut sensors = rows(obs.sensors, n * s_w);
        let mut inbox = rows(obs.inbox, n * k_n * m_w);
        let mut masks = rows(obs.inbox_mask, n * k_n);
        let mut alive = rows(obs.alive, n);
        let work = self
            .copies
            .iter_mut()
            .zip(
                info.step
                    .iter_mut()
                    .zip(info.truncated.iter_mut())
                    .zip(info.reset.iter_mut()),
            )
            .enumerate()
            .map(|(b, (c, ((step, trunc), reset)))| {
                let rows = ObsRows {
                    sensors: sensors.next(),
                    inbox: inbox.next(),
                    inbox_mask: masks.next(),
                    alive: alive.next(),
                };
                (b, c, rows, step, trunc, reset)
            })
            .collect::<Vec<_>>();
        let body = |(b, c, mut rows, step, trunc, reset): (
            usize,
            &mut Episode,
            ObsRows<'_>,
            &mut u64,
            &mut bool,
            &mut bool,
        )|
         -> Result<(), CoreError> {
            *reset = fresh[b];
            if let (Some(a), false) = (act, fresh[b]) {
                let messages = match a.messages {
                    super::Messages::None => super::Messages::None,
                    super::Messages::Broadcast { values, send } => super::Messages::Broadcast {
                        values: split(values, n * m_w, b),
                        send: send.map(|s| &s[b * n..(b + 1) * n]),
                    },
                    super::Messages::PerNeighbor { values, send } => super::Messages::PerNeighbor {
                        values: split(values, n * k_n * m_w, b),
                        send: send.map(|s| &s[b * n * k_n..(b + 1) * n * k_n]),
                    },
                };
                let rows = ActRows {
                    command: split(a.command, n * c_w, b),
                    messages,
                };
                c.run.act(&sh, &rows)?;
            }
            if c.run.k() > c.run.last() {
                // The last step was played: nothing lies past it to observe.
                c.over = true;
                if let Some(f) = &c.final_obs {
                    f.show(rows);
                }
            } else {
                c.all_crashed = !c.run.observe(&sh, &mut rows)?;
                if c.run.k() == c.run.last() && !self.autoreset {
                    // Kept for the step that plays it (see `final_obs`); `rows` is written.
                    c.final_obs = Some(FinalObs::of(&rows));
                }
            }
            *step = c.run.k().min(c.run.last());
            *trunc = c.run.k() >= c.run.last();
            Ok(())
        };
        let results: Vec<Result<(), CoreError>> = match &self.pool {
            Some(pool) => pool.install(|| work.into_par_iter().map(body).collect()),
            None => work.into_iter().map(body).collect(),
        };
        results.into_iter().collect()
    }

    /// The global view of copy `b` now (never part of an observation): the load's pose
    /// (x, y, θ of its frame), its twist (v_com x, y, ω), each robot's point (n, 2) and last
    /// command (n, command width), written into the slices given.
    pub fn state(
        &self,
        b: usize,
        pose: &mut [f64; 3],
        twist: &mut [f64; 3],
        points: &mut [f64],
        command: &mut [f64],
    ) -> Result<(), CoreError> {
        let c = self.copies.get(b).ok_or_else(|| CoreError::Env {
            field: "state".into(),
            reason: format!("no copy {b} (reset() first; {} copies)", self.num_copies),
        })?;
        let n = self.shape.n;
        per_copy("state.points", points.len(), 1, n * 2)?;
        per_copy(
            "state.command",
            command.len(),
            1,
            n * self.shape.command_width,
        )?;
        let mut pts = vec![Vector2::zeros(); n];
        let load = c.run.state(&self.shape, &mut pts, command);
        for (i, p) in pts.iter().enumerate() {
            points[2 * i] = p.x;
            points[2 * i + 1] = p.y;
        }
        *pose = [
            load.origin_in_world.x,
            load.origin_in_world.y,
            load.angle_rad,
        ];
        *twist = [
            load.v_com_in_world.x,
            load.v_com_in_world.y,
            load.omega_rad_s,
        ];
        Ok(())
    }

    /// Copy `b`'s run so far (its recording, counters and warnings); the copy keeps its last
    /// state (`state`) and must be reset before it steps again.
    pub fn finish(&mut self, b: usize) -> Result<RunOutput, CoreError> {
        let shape = self.shape;
        let c = self.copies.get_mut(b).ok_or_else(|| CoreError::Env {
            field: "finish".into(),
            reason: format!("no copy {b} (reset() first; {} copies)", self.num_copies),
        })?;
        if c.taken {
            return Err(CoreError::Env {
                field: "finish".into(),
                reason: format!("copy {b}'s run was already taken: reset() first"),
            });
        }
        let done = Finished::of(c.run.as_ref(), &shape);
        let run = std::mem::replace(&mut c.run, Box::new(done));
        c.over = true;
        c.taken = true;
        let mut out = run.finish();
        out.warnings.extend(self.warnings.iter().cloned());
        let mut notes = c
            .notes
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        out.warnings.append(&mut notes);
        Ok(out)
    }
}

/// Episode `episode` of copy `b`: the plan under the copy's seed ([`copy_seed`]).
fn build_copy(
    plan: &Plan,
    base_seed: u64,
    record: bool,
    b: usize,
    episode: u64,
) -> Result<Episode, CoreError> {
    let mut plan = plan.clone();
    let seed = copy_seed(base_seed, b as u64, episode);
    plan.spec.seed = seed;
    let notes = Notes::default();
    Ok(Episode {
        seed,
        final_obs: None,
        run: build(&plan, record, &notes)?,
        episode,
        notes,
        over: false,
        taken: false,
        all_crashed: false,
    })
}
