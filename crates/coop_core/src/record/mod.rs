//! The columnar recorder: a table of named columns ([`columns::COLUMNS`]), each a flat vector
//! with one row per sample, handed to numpy without a copy; beside them each agent's probes
//! (`estimates`) and the algorithm's truth columns ([`truth`]). Which channels and how often
//! are the user's choice ([`RecordSpec`]); t = 0 and the final instant are always kept, and
//! validation refuses a recording that would not fit.
//!
//! Sample k holds, at time t_k: the payload's state, each robot's attachment point, the
//! velocity it measured (for manipulators: the tool's true velocity), the force it commanded
//! over [t_k, t_k + dt) (manipulators: the force of the wrist wrench), its probes after acting,
//! and its cumulative traffic counters; for manipulators also joint states, commanded
//! torques, wrist wrenches and arm outlines.

pub mod columns;
mod spec;
pub mod truth;

pub use columns::{ARM_POINTS, COLUMNS, Col, ColumnDef, Dim, Dtype};
pub use spec::{Channel, RecordSpec, RecordingSize, Shape};
pub use truth::{TruthColumn, TruthSeries, TruthSource, WorldTruth};

use crate::agent::ProbeSpec;
use crate::net::NetCounters;
use crate::plant::BodySnapshot;
use nalgebra::Vector2;
use std::ops::Index;

/// One named estimate of every robot over time: `data` is (T, n, width), row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateSeries {
    pub name: String,
    pub width: usize,
    pub data: Vec<f64>,
}

/// One column's values, row-major (T, dims…).
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnData {
    F64(Vec<f64>),
    U8(Vec<u8>),
    U64(Vec<u64>),
}

impl ColumnData {
    /// Every value's bits, for comparisons that must be exact (NaN included).
    #[must_use]
    pub fn bits(&self) -> Vec<u64> {
        match self {
            Self::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
            Self::U8(v) => v.iter().map(|&x| u64::from(x)).collect(),
            Self::U64(v) => v.clone(),
        }
    }

    fn of(d: Dtype) -> Self {
        match d {
            Dtype::F64 => Self::F64(Vec::new()),
            Dtype::U8 => Self::U8(Vec::new()),
            Dtype::U64 => Self::U64(Vec::new()),
        }
    }

    fn f64s(&mut self) -> &mut Vec<f64> {
        match self {
            Self::F64(v) => v,
            _ => unreachable!("an f64 column"),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    pub n: usize,
    /// (T,)
    pub t_s: Vec<f64>,
    /// One entry per [`COLUMNS`] row, in its order; `None` where the column is not recorded.
    columns: Vec<Option<ColumnData>>,
    pub estimates: Vec<EstimateSeries>,
    pub truth: Vec<TruthSeries>,
}

impl Recording {
    /// An empty recording of the columns `spec` asks for (manipulators' columns only when
    /// the robots have arms) and of the agents' `probes`.
    #[must_use]
    pub fn new(n: usize, spec: &RecordSpec, arms: bool, probes: &[ProbeSpec]) -> Self {
        let estimates = if spec.has(Channel::Estimates) {
            probes
                .iter()
                .map(|p| EstimateSeries {
                    name: p.name.to_string(),
                    width: p.width,
                    data: Vec::new(),
                })
                .collect()
        } else {
            Vec::new()
        };
        Self {
            n,
            t_s: Vec::new(),
            columns: COLUMNS
                .iter()
                .map(|c| {
                    c.recorded(&spec.channels, arms)
                        .then(|| ColumnData::of(c.dtype))
                })
                .collect(),
            estimates,
            truth: Vec::new(),
        }
    }

    /// Adds the algorithm's truth columns (before the first sample).
    pub fn with_truth(&mut self, columns: &[TruthColumn]) {
        self.truth = columns
            .iter()
            .map(|&column| TruthSeries {
                column,
                data: Vec::new(),
            })
            .collect();
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// A column's data, if it was recorded.
    #[must_use]
    pub fn column(&self, c: Col) -> Option<&ColumnData> {
        self.columns.get(c as usize).and_then(Option::as_ref)
    }

    /// Every recorded column with its definition, in table order.
    pub fn columns(&self) -> impl Iterator<Item = (&'static ColumnDef, &ColumnData)> {
        COLUMNS
            .iter()
            .zip(&self.columns)
            .filter_map(|(d, c)| c.as_ref().map(|c| (d, c)))
    }

    /// Every recorded column with its definition, in table order (moved out: for the binding).
    pub fn into_columns(self) -> impl Iterator<Item = (&'static ColumnDef, ColumnData)> {
        COLUMNS
            .iter()
            .zip(self.columns)
            .filter_map(|(d, c)| c.map(|c| (d, c)))
    }

    /// Splits off the estimates and the truth, leaving the columns.
    pub fn take_series(&mut self) -> (Vec<EstimateSeries>, Vec<TruthSeries>) {
        (
            std::mem::take(&mut self.estimates),
            std::mem::take(&mut self.truth),
        )
    }

    /// The liveness column, (T, n) of 0/1.
    #[must_use]
    pub fn alive(&self) -> &[u8] {
        match self.column(Col::Alive) {
            Some(ColumnData::U8(v)) => v,
            _ => &[],
        }
    }

    /// What the verdict reads of this recording ([`crate::verdict::Recorded`]).
    #[must_use]
    pub fn view(&self) -> crate::verdict::Recorded<'_> {
        let f64s = |c: Col| match self.column(c) {
            Some(ColumnData::F64(v)) => Some(v.as_slice()),
            _ => None,
        };
        crate::verdict::Recorded {
            n: self.n,
            t_s: &self.t_s,
            alive: self.alive(),
            estimates: self
                .estimates
                .iter()
                .map(|e| (e.name.as_str(), e.width, e.data.as_slice()))
                .collect(),
            truth: self
                .truth
                .iter()
                .map(|s| crate::verdict::TruthView {
                    column: s.column,
                    data: &s.data,
                })
                .collect(),
            payload_pose: f64s(Col::PayloadPose),
            payload_com: f64s(Col::PayloadCom),
            payload_twist: f64s(Col::PayloadTwist),
        }
    }

    /// The traffic counters, (T, n, 8), empty unless `network` was recorded.
    #[must_use]
    pub fn network(&self) -> &[u64] {
        match self.column(Col::Network) {
            Some(ColumnData::U64(v)) => v,
            _ => &[],
        }
    }

    /// Appends to an f64 column, if it is recorded.
    fn extend(&mut self, c: Col, values: impl IntoIterator<Item = f64>) {
        if let Some(col) = self.columns[c as usize].as_mut() {
            col.f64s().extend(values);
        }
    }

    fn records(&self, c: Col) -> bool {
        self.columns[c as usize].is_some()
    }

    /// Appends one sample's time, liveness, probes and counters. `probe_row` is every robot's
    /// probes, (n, total width), NaN for crashed robots. The world then appends its own
    /// columns ([`Recording::push_payload`], [`Recording::push_robots`],
    /// [`Recording::push_arms`]) and the algorithm its truth ([`Recording::push_truth`]).
    pub fn push(
        &mut self,
        t_s: f64,
        alive: &[bool],
        probe_row: &[f64],
        counters: impl Fn(usize) -> NetCounters,
    ) {
        self.t_s.push(t_s);
        if let Some(ColumnData::U8(v)) = self.columns[Col::Alive as usize].as_mut() {
            v.extend(alive.iter().map(|&a| u8::from(a)));
        }
        if !self.estimates.is_empty() {
            let total: usize = self.estimates.iter().map(|e| e.width).sum();
            for i in 0..self.n {
                let row = &probe_row[i * total..(i + 1) * total];
                let mut off = 0;
                for e in &mut self.estimates {
                    e.data.extend_from_slice(&row[off..off + e.width]);
                    off += e.width;
                }
            }
        }
        if let Some(ColumnData::U64(v)) = self.columns[Col::Network as usize].as_mut() {
            for i in 0..self.n {
                v.extend(counters(i).to_array());
            }
        }
    }

    /// The payload's pose, centre of mass and twist.
    pub fn push_payload(&mut self, snap: &BodySnapshot) {
        self.extend(
            Col::PayloadPose,
            [
                snap.origin_in_world.x,
                snap.origin_in_world.y,
                snap.angle_rad,
            ],
        );
        self.extend(Col::PayloadCom, [snap.com_in_world.x, snap.com_in_world.y]);
        self.extend(
            Col::PayloadTwist,
            [
                snap.v_com_in_world.x,
                snap.v_com_in_world.y,
                snap.omega_rad_s,
            ],
        );
    }

    /// Each robot's point on the load, the velocity recorded for it and its force on the load.
    pub fn push_robots(
        &mut self,
        points_in_world: &[Vector2<f64>],
        vels: &[Vector2<f64>],
        forces: &[Vector2<f64>],
    ) {
        for (c, vs) in [
            (Col::RobotPos, points_in_world),
            (Col::RobotForce, forces),
            (Col::RobotVel, vels),
        ] {
            if self.records(c) {
                self.extend(c, vs.iter().flat_map(|v| [v.x, v.y]));
            }
        }
    }

    /// Manipulators' joint states, torques, wrist wrenches and arm outlines of one sample,
    /// each robot's row padded with NaN past its dof / its links.
    pub fn push_arms(&mut self, arms: &ArmSample<'_>) {
        for (c, v) in [
            (Col::JointQ, arms.q),
            (Col::JointQd, arms.qd),
            (Col::JointTau, arms.tau),
            (Col::Wrench, arms.wrench),
            (Col::ArmPoints, arms.points),
        ] {
            self.extend(c, v.iter().copied());
        }
    }

    /// The algorithm's truth of one sample.
    pub fn push_truth(&mut self, source: &mut dyn TruthSource, world: &WorldTruth<'_>) {
        if self.truth.is_empty() {
            return;
        }
        let first = self.t_s.len() == 1;
        let mut out: Vec<Vec<f64>> = self
            .truth
            .iter_mut()
            .map(|s| std::mem::take(&mut s.data))
            .collect();
        source.sample(world, first, &mut out);
        for (s, d) in self.truth.iter_mut().zip(out) {
            debug_assert_eq!(
                d.len(),
                s.column.len(self.n) * if s.column.constant { 1 } else { self.t_s.len() },
                "truth column {} of the wrong length",
                s.column.name
            );
            s.data = d;
        }
    }
}

/// An f64 column by its name in the table: `rec[Col::PayloadTwist]`; empty when not recorded.
impl Index<Col> for Recording {
    type Output = [f64];

    fn index(&self, c: Col) -> &[f64] {
        match self.column(c) {
            Some(ColumnData::F64(v)) => v,
            Some(_) => panic!("{} is not an f64 column", c.def().key),
            None => &[],
        }
    }
}

/// One sample of every manipulator, flat and row-major, as [`Recording::push_arms`] takes it.
pub struct ArmSample<'a> {
    /// (n, MAX_DOF) true generalized coordinates.
    pub q: &'a [f64],
    /// (n, MAX_DOF) true generalized velocities.
    pub qd: &'a [f64],
    /// (n, MAX_DOF) commanded generalized forces.
    pub tau: &'a [f64],
    /// (n, 3) true wrist wrench on the load (f_x, f_y, moment about the grasp point).
    pub wrench: &'a [f64],
    /// (n, ARM_POINTS, 2): base, joints 2…k, tip.
    pub points: &'a [f64],
}
