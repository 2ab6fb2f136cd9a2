//! The recording's columns, named once: each column's key (its name in a result and in a saved
//! file), where Python shows it (`res.<group>.<field>`), the channel that turns it on, its shape
//! per sample and its unit. The recorder, the size estimate, the binding and `coop.Result`
//! all iterate [`COLUMNS`]; none of them names a column.

use super::Channel;
use crate::model::{MAX_DOF, MAX_LINKS};
use crate::net::NetCounters;

/// One dimension of a sample: the team's size or a fixed width.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    Robots,
    Fixed(usize),
}

impl Dim {
    #[must_use]
    pub fn len(self, n: usize) -> usize {
        match self {
            Dim::Robots => n,
            Dim::Fixed(w) => w,
        }
    }
}

/// The element type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dtype {
    F64,
    U8,
    U64,
}

impl Dtype {
    #[must_use]
    pub fn bytes(self) -> usize {
        match self {
            Dtype::F64 | Dtype::U64 => 8,
            Dtype::U8 => 1,
        }
    }

    /// numpy's name of the type.
    #[must_use]
    pub fn numpy(self) -> &'static str {
        match self {
            Dtype::F64 => "float64",
            Dtype::U8 => "uint8",
            Dtype::U64 => "uint64",
        }
    }
}

/// One recorded array: (T, dims…).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColumnDef {
    /// The array's name in a result's data and in a saved `.npz`.
    pub key: &'static str,
    /// Where `coop.Result` shows it: `res.<group>.<field>`.
    pub group: &'static str,
    pub field: &'static str,
    /// The channel that records it; `None`: always recorded.
    pub channel: Option<Channel>,
    /// Shape of one sample.
    pub dims: &'static [Dim],
    pub dtype: Dtype,
    /// Meaning, frame and unit.
    pub doc: &'static str,
}

impl ColumnDef {
    /// Elements of one sample for a team of `n`.
    #[must_use]
    pub fn width(&self, n: usize) -> usize {
        self.dims.iter().map(|d| d.len(n)).product()
    }

    /// The shape of one sample for a team of `n`.
    #[must_use]
    pub fn sample_shape(&self, n: usize) -> Vec<usize> {
        self.dims.iter().map(|d| d.len(n)).collect()
    }

    /// Whether a run records it: its channel was asked for, and (for manipulators' channels)
    /// the robots have arms.
    #[must_use]
    pub fn recorded(&self, channels: &[Channel], arms: bool) -> bool {
        self.channel
            .is_none_or(|c| channels.contains(&c) && (arms || !c.arms_only()))
    }
}

/// Points per arm outline in the `arm_points` column: the base (joint 1), joints 2…3, tip.
pub const ARM_POINTS: usize = MAX_LINKS + 1;

/// Every column, in the order of [`Col`].
pub const COLUMNS: &[ColumnDef] = &[
    ColumnDef {
        key: "alive",
        group: "robots",
        field: "alive",
        channel: None,
        dims: &[Dim::Robots],
        dtype: Dtype::U8,
        doc: "1 while the robot runs, 0 after it crashed",
    },
    ColumnDef {
        key: "payload_pose",
        group: "payload",
        field: "pose",
        channel: Some(Channel::Payload),
        dims: &[Dim::Fixed(3)],
        dtype: Dtype::F64,
        doc: "x, y (m) of the body-frame origin (geometric centre) and angle θ (rad), world frame",
    },
    ColumnDef {
        key: "payload_com",
        group: "payload",
        field: "com",
        channel: Some(Channel::Payload),
        dims: &[Dim::Fixed(2)],
        dtype: Dtype::F64,
        doc: "centre of mass of payload plus robots (m), world frame",
    },
    ColumnDef {
        key: "payload_twist",
        group: "payload",
        field: "twist",
        channel: Some(Channel::Payload),
        dims: &[Dim::Fixed(3)],
        dtype: Dtype::F64,
        doc: "velocity of that centre of mass (m/s) and spin ω (rad/s), world frame",
    },
    ColumnDef {
        key: "robot_pos",
        group: "robots",
        field: "pos",
        channel: Some(Channel::Robots),
        dims: &[Dim::Robots, Dim::Fixed(2)],
        dtype: Dtype::F64,
        doc: "each robot's point on the load (m; manipulators: the tool tip), world frame",
    },
    ColumnDef {
        key: "robot_force",
        group: "robots",
        field: "force",
        channel: Some(Channel::Forces),
        dims: &[Dim::Robots, Dim::Fixed(2)],
        dtype: Dtype::F64,
        doc: "the force each robot commanded over [t_k, t_k + dt) (N; manipulators: the wrist wrench's force), world frame",
    },
    ColumnDef {
        key: "robot_vel",
        group: "robots",
        field: "vel",
        channel: Some(Channel::Velocities),
        dims: &[Dim::Robots, Dim::Fixed(2)],
        dtype: Dtype::F64,
        doc: "the velocity each robot measured at its point (m/s, noise included; manipulators: the tip's true velocity), world frame",
    },
    ColumnDef {
        key: "network",
        group: "network",
        field: "series",
        channel: Some(Channel::Network),
        dims: &[Dim::Robots, Dim::Fixed(NetCounters::FIELDS.len())],
        dtype: Dtype::U64,
        doc: "cumulative per-robot traffic counters, in the order of network.fields",
    },
    ColumnDef {
        key: "joint_q",
        group: "arms",
        field: "q",
        channel: Some(Channel::Joints),
        dims: &[Dim::Robots, Dim::Fixed(MAX_DOF)],
        dtype: Dtype::F64,
        doc: "true generalized coordinates (base x, y in m for a free base, then joint angles in rad), NaN past a robot's dof",
    },
    ColumnDef {
        key: "joint_qd",
        group: "arms",
        field: "qd",
        channel: Some(Channel::Joints),
        dims: &[Dim::Robots, Dim::Fixed(MAX_DOF)],
        dtype: Dtype::F64,
        doc: "true generalized velocities, NaN past a robot's dof",
    },
    ColumnDef {
        key: "joint_tau",
        group: "arms",
        field: "tau",
        channel: Some(Channel::Torques),
        dims: &[Dim::Robots, Dim::Fixed(MAX_DOF)],
        dtype: Dtype::F64,
        doc: "the generalized force each robot commanded over [t_k, t_k + dt) (N, N·m), NaN past its dof",
    },
    ColumnDef {
        key: "wrench",
        group: "arms",
        field: "wrench",
        channel: Some(Channel::Wrenches),
        dims: &[Dim::Robots, Dim::Fixed(3)],
        dtype: Dtype::F64,
        doc: "the true wrench each end-effector applied on the load over the step before t_k: f_x, f_y (N), moment about the grasp point (N·m), world frame",
    },
    ColumnDef {
        key: "arm_points",
        group: "arms",
        field: "points",
        channel: Some(Channel::Arms),
        dims: &[Dim::Robots, Dim::Fixed(ARM_POINTS), Dim::Fixed(2)],
        dtype: Dtype::F64,
        doc: "base, further joints and tip of every arm (m), world frame, NaN past the tip",
    },
];

/// A column's index in [`COLUMNS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Col {
    Alive,
    PayloadPose,
    PayloadCom,
    PayloadTwist,
    RobotPos,
    RobotForce,
    RobotVel,
    Network,
    JointQ,
    JointQd,
    JointTau,
    Wrench,
    ArmPoints,
}

impl Col {
    #[must_use]
    pub fn def(self) -> &'static ColumnDef {
        &COLUMNS[self as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_col_indexes_the_table() {
        let mut keys: Vec<_> = COLUMNS.iter().map(|c| c.key).collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), COLUMNS.len());
        assert_eq!(Col::ArmPoints as usize + 1, COLUMNS.len());
        assert_eq!(Col::PayloadTwist.def().key, "payload_twist");
        assert_eq!(Col::JointQd.def().key, "joint_qd");
        assert_eq!(Col::Network.def().dtype, Dtype::U64);
    }

    #[test]
    fn every_channel_but_estimates_and_truth_has_a_column() {
        for c in Channel::ALL {
            let has = COLUMNS.iter().any(|d| d.channel == Some(c));
            assert_eq!(
                has,
                !matches!(c, Channel::Estimates | Channel::Truth),
                "{c:?}"
            );
        }
    }
}
