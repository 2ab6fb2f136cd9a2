//! What the recorder keeps ([`RecordSpec`], the scenario's `record` section), how big that is
//! and whether it fits.

use super::columns::COLUMNS;
use super::truth::TruthColumn;
use crate::check::{Checked, err};
use serde::{Deserialize, Serialize};

/// A group of columns the user turns on or off (`record.channels`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Pose, centre of mass and twist of the payload: (T, 3), (T, 2), (T, 3).
    Payload,
    /// Attachment points in the world: (T, n, 2).
    Robots,
    /// Applied forces: (T, n, 2).
    Forces,
    /// Measured contact-point velocities: (T, n, 2).
    Velocities,
    /// Every probe of every agent: (T, n, width).
    Estimates,
    /// What the plant says each estimated quantity is, beside the estimates (the algorithm's
    /// truth columns: (T, width), (T, n, width), or without T when constant).
    Truth,
    /// Cumulative per-robot traffic counters: (T, n, 8).
    Network,
    /// Manipulators: true joint positions and velocities, (T, n, 5) each.
    Joints,
    /// Manipulators: commanded generalized forces, (T, n, 5).
    Torques,
    /// Manipulators: true wrist wrenches on the load, (T, n, 3).
    Wrenches,
    /// Manipulators: base, joints and tip of every arm, (T, n, 4, 2).
    Arms,
}

impl Channel {
    pub const ALL: [Channel; 11] = [
        Channel::Payload,
        Channel::Robots,
        Channel::Forces,
        Channel::Velocities,
        Channel::Estimates,
        Channel::Truth,
        Channel::Network,
        Channel::Joints,
        Channel::Torques,
        Channel::Wrenches,
        Channel::Arms,
    ];

    /// Whether a channel belongs to manipulators only (empty for force robots).
    #[must_use]
    pub fn arms_only(self) -> bool {
        matches!(
            self,
            Channel::Joints | Channel::Torques | Channel::Wrenches | Channel::Arms
        )
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RecordSpec {
    /// Keep one sample every `every` steps (t = 0 is always kept).
    pub every: u32,
    pub channels: Vec<Channel>,
    /// Refuse to run when the recording would exceed this many bytes.
    pub max_bytes: u64,
}

impl Default for RecordSpec {
    fn default() -> Self {
        Self {
            every: 1,
            channels: vec![
                Channel::Payload,
                Channel::Robots,
                Channel::Forces,
                Channel::Velocities,
                Channel::Estimates,
                Channel::Truth,
                Channel::Joints,
                Channel::Torques,
                Channel::Wrenches,
                Channel::Arms,
            ],
            max_bytes: 4 << 30,
        }
    }
}

/// What a run records and how big it is, from the team and its algorithm's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordingSize {
    pub samples: u64,
    /// Bytes per sample (the time, every column, the estimates and the time-varying truth).
    pub per_sample: u64,
    /// Every sample, plus the constant truth columns.
    pub total: u64,
}

/// The team a recording is sized for.
#[derive(Debug, Clone, Copy)]
pub struct Shape<'a> {
    pub steps: u64,
    pub n: usize,
    pub arms: bool,
    /// Sum of the algorithm's probe widths (per robot).
    pub probe_width: usize,
    pub truth: &'a [TruthColumn],
}

impl RecordSpec {
    /// Samples kept over `steps` steps: t = 0, then one every `every` steps.
    #[must_use]
    pub fn samples(&self, steps: u64) -> u64 {
        1 + steps / u64::from(self.every.max(1))
    }

    #[must_use]
    pub fn has(&self, c: Channel) -> bool {
        self.channels.contains(&c)
    }

    /// The recording's size, column by column.
    #[must_use]
    pub fn size(&self, s: &Shape<'_>) -> RecordingSize {
        let n = s.n as u64;
        let samples = self.samples(s.steps);
        let mut per_sample: u64 = 8; // t
        for c in COLUMNS
            .iter()
            .filter(|c| c.recorded(&self.channels, s.arms))
        {
            per_sample += (c.width(s.n) * c.dtype.bytes()) as u64;
        }
        if self.has(Channel::Estimates) {
            per_sample += 8 * s.probe_width as u64 * n;
        }
        let mut constant: u64 = 0;
        if self.has(Channel::Truth) {
            for c in s.truth {
                let b = 8 * c.len(s.n) as u64;
                if c.constant {
                    constant += b;
                } else {
                    per_sample += b;
                }
            }
        }
        RecordingSize {
            samples,
            per_sample,
            total: samples.saturating_mul(per_sample).saturating_add(constant),
        }
    }

    /// `every` ≥ 1 and the recording within `max_bytes`.
    ///
    /// # Errors
    /// Naming `record.every` or `record`.
    pub fn validate(&self, s: &Shape<'_>) -> Checked {
        if self.every < 1 {
            return err("record.every", "must be ≥ 1");
        }
        let RecordingSize {
            samples,
            per_sample,
            total,
        } = self.size(s);
        if total > self.max_bytes {
            let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
            return err(
                "record",
                format!(
                    "recording would take {:.1} GiB ({samples} samples × {per_sample} bytes), above record.max_bytes = {:.1} GiB: raise record.every or drop channels",
                    gib(total),
                    gib(self.max_bytes)
                ),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_size_counts_every_column_once_per_sample_and_constant_truth_once() {
        const TRUTH: &[TruthColumn] = &[
            TruthColumn::team("m", 1).constant(),
            TruthColumn::per_robot("z_i", 2),
        ];
        let spec = RecordSpec {
            every: 10,
            channels: vec![
                Channel::Payload,
                Channel::Robots,
                Channel::Truth,
                Channel::Joints,
            ],
            max_bytes: u64::MAX,
        };
        let n = 4;
        let shape = Shape {
            steps: 100,
            n,
            arms: false,
            probe_width: 7,
            truth: TRUTH,
        };
        let s = spec.size(&shape);
        assert_eq!(s.samples, 11);
        // t; alive (1 byte each); pose, com, twist; robot_pos; z_i. Joints are empty for force
        // robots; estimates are not recorded.
        let per = 8 + n as u64 + 8 * 8 + 8 * 2 * n as u64 + 8 * 2 * n as u64;
        assert_eq!(s.per_sample, per);
        assert_eq!(s.total, 11 * per + 8);
        let with_arms = spec.size(&Shape {
            arms: true,
            ..shape
        });
        assert_eq!(
            with_arms.per_sample,
            per + 8 * 2 * crate::model::MAX_DOF as u64 * n as u64
        );
        assert!(
            spec.validate(&shape).is_ok()
                && RecordSpec {
                    max_bytes: s.total - 1,
                    ..spec.clone()
                }
                .validate(&shape)
                .is_err()
        );
    }
}
