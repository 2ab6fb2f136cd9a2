//! What a `franchi` robot reports each sample (both modes write the same row, so results of
//! `ideal` and `estimated` runs compare column by column).

use crate::agent::ProbeSpec;
use nalgebra::Vector2;

pub const PROBES: &[ProbeSpec] = &[
    ProbeSpec {
        name: "phase",
        width: 1,
    },
    ProbeSpec {
        name: "omega",
        width: 1,
    },
    ProbeSpec {
        name: "z_i",
        width: 2,
    },
    ProbeSpec {
        name: "z_c",
        width: 2,
    },
    ProbeSpec {
        name: "v_c",
        width: 2,
    },
    ProbeSpec {
        name: "m",
        width: 1,
    },
    ProbeSpec {
        name: "J",
        width: 1,
    },
    ProbeSpec {
        name: "S",
        width: 1,
    },
    ProbeSpec {
        name: "n",
        width: 1,
    },
    ProbeSpec {
        name: "valid",
        width: 1,
    },
    ProbeSpec {
        name: "zc_excitation",
        width: 1,
    },
    ProbeSpec {
        name: "zc_bound",
        width: 1,
    },
    ProbeSpec {
        name: "noise_std",
        width: 1,
    },
];

/// Bits of the `valid` probe: which estimates the robot considers valid at that sample.
pub mod valid {
    /// ω̂ and every ẑ_ij (hence ẑ_i) are available.
    pub const KINEMATICS: u32 = 1;
    /// n̂ and Σ‖z_i‖² frozen at the end of the spin phase.
    pub const SUM_Z2: u32 = 2;
    pub const INERTIA: u32 = 4;
    /// The observer of z_C has been excited (∫ω²‖f̄‖² dt above threshold).
    pub const Z_C: u32 = 8;
    pub const MASS: u32 = 16;
    /// Tracking with every estimate available.
    pub const TRACKING: u32 = 32;
    pub const ALL: u32 = 63;
}

/// One robot's probe values; NaN where the estimate does not exist yet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeRow {
    pub phase: f64,
    pub omega: f64,
    pub z_i: Vector2<f64>,
    pub z_c: Vector2<f64>,
    pub v_c: Vector2<f64>,
    pub m: f64,
    pub j: f64,
    pub s: f64,
    pub n: f64,
    pub valid: f64,
    pub zc_excitation: f64,
    /// The z_C observer's certified error bound (m; `ZcObserver::error_bound`).
    pub zc_bound: f64,
    /// The robot's estimate of its velocity noise per component (m/s; `blocks::noise_level`).
    pub noise_std: f64,
}

impl Default for ProbeRow {
    fn default() -> Self {
        let nan2 = Vector2::repeat(f64::NAN);
        Self {
            phase: 0.0,
            omega: f64::NAN,
            z_i: nan2,
            z_c: nan2,
            v_c: nan2,
            m: f64::NAN,
            j: f64::NAN,
            s: f64::NAN,
            n: f64::NAN,
            valid: 0.0,
            zc_excitation: 0.0,
            zc_bound: f64::NAN,
            noise_std: f64::NAN,
        }
    }
}

impl ProbeRow {
    /// Writes the row in the order of [`PROBES`].
    pub fn write(&self, out: &mut [f64]) {
        let v = [
            self.phase,
            self.omega,
            self.z_i.x,
            self.z_i.y,
            self.z_c.x,
            self.z_c.y,
            self.v_c.x,
            self.v_c.y,
            self.m,
            self.j,
            self.s,
            self.n,
            self.valid,
            self.zc_excitation,
            self.zc_bound,
            self.noise_std,
        ];
        out[..v.len()].copy_from_slice(&v);
    }
}
