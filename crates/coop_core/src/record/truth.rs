//! The truth beside the estimates (channel `truth`): what the plant says each quantity the
//! robots estimate is, computed in the core from the state it integrates, so that an analysis
//! compares estimates with the core's physics instead of re-deriving it. An algorithm names its
//! columns and computes them ([`crate::algorithms::Algorithm::truth`]); no agent ever sees them.

use crate::plant::BodySnapshot;
use nalgebra::Vector2;

/// One truth column: (T, width) for the team, (T, n, width) per robot; without the T axis when
/// the quantity cannot change during a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TruthColumn {
    /// Named as the probe it is the truth of, where there is one.
    pub name: &'static str,
    pub per_robot: bool,
    pub width: usize,
    pub constant: bool,
}

impl TruthColumn {
    #[must_use]
    pub const fn team(name: &'static str, width: usize) -> Self {
        Self {
            name,
            per_robot: false,
            width,
            constant: false,
        }
    }

    #[must_use]
    pub const fn per_robot(name: &'static str, width: usize) -> Self {
        Self {
            name,
            per_robot: true,
            width,
            constant: false,
        }
    }

    /// The same column, recorded once.
    #[must_use]
    pub const fn constant(self) -> Self {
        Self {
            constant: true,
            ..self
        }
    }

    /// Elements of one sample (of the one sample, when constant).
    #[must_use]
    pub fn len(&self, n: usize) -> usize {
        if self.per_robot {
            n * self.width
        } else {
            self.width
        }
    }

    /// The array's shape after `samples` samples.
    #[must_use]
    pub fn shape(&self, samples: usize, n: usize) -> Vec<usize> {
        let mut s = Vec::with_capacity(3);
        if !self.constant {
            s.push(samples);
        }
        if self.per_robot {
            s.push(n);
        }
        s.push(self.width);
        s
    }
}

/// The world at one recorded sample, as the truth sees it: every robot in id order.
pub struct WorldTruth<'a> {
    pub t_s: f64,
    /// Of what the robots move (the payload plus force robots' bodies; the load for
    /// manipulators), as the physics engine has them; inertia about its centre of mass.
    pub mass_kg: f64,
    pub inertia_kg_m2: f64,
    pub load: &'a BodySnapshot,
    /// Each robot's point on the load (manipulators: the tool tip).
    pub points_in_world: &'a [Vector2<f64>],
    pub alive: &'a [bool],
}

/// Computes an algorithm's truth columns, sample by sample.
pub trait TruthSource: Send {
    /// Appends one sample of every column to `out` (one vector per column, in the order of
    /// the algorithm's [`TruthColumn`]s); constant columns only when `first`.
    fn sample(&mut self, world: &WorldTruth<'_>, first: bool, out: &mut [Vec<f64>]);
}

/// One truth column's values after a run, shaped by [`TruthColumn::shape`].
#[derive(Debug, Clone, PartialEq)]
pub struct TruthSeries {
    pub column: TruthColumn,
    pub data: Vec<f64>,
}
