//! The `ideal` baseline: the slides' partially decentralized law fed with the true values,
//! through the same phases as the estimated team, so that the two runs differ only in what the
//! robots know. It needs no messages (the truth replaces the estimation) and is not
//! decentralized: it is the reference the estimated team is measured against.

use super::control::{Knowledge, hold_torque_n_m, spin_force, tracking_force};
use super::phase::{Phase, common_force_n, inertia_torque_n_m};
use super::probes::{PROBES, ProbeRow, valid};
use super::spec::FranchiSpec;
use crate::agent::{Agent, AgentContext, Command, Local, Oracle, ProbeSpec};
use crate::geom::perp;
use crate::net::{Inbox, Outbox};

#[derive(Debug, Clone)]
pub struct FranchiIdealAgent {
    spec: FranchiSpec,
    t_s: f64,
    truth: Option<Oracle>,
    /// The true ω when the spin phase ended (reference of the spin hold).
    omega_ref: Option<f64>,
    out: ProbeRow,
}

impl FranchiIdealAgent {
    #[must_use]
    pub fn new(_ctx: &AgentContext, spec: &FranchiSpec) -> Self {
        Self {
            spec: *spec,
            t_s: 0.0,
            truth: None,
            omega_ref: None,
            out: ProbeRow::default(),
        }
    }
}

fn knowledge(o: &Oracle) -> Knowledge {
    Knowledge {
        mass_kg: o.mass_kg,
        inertia_kg_m2: o.inertia_kg_m2,
        n: o.n as f64,
        sum_z2_m2: o.sum_z2_m2,
        v_com_in_world: o.v_com_in_world,
        omega_rad_s: o.omega_rad_s,
        z_i_in_world: o.z_i_in_world,
        z_c_in_world: o.z_c_in_world,
    }
}

impl Agent for FranchiIdealAgent {
    type Msg = ();
    type Edge = ();

    fn edge(&self, _neighbor: crate::ids::RobotId) {}
    const PROBES: &'static [ProbeSpec] = PROBES;
    const ORACLE: bool = true;

    fn sense(&mut self, _edges: &mut [()], local: &Local) {
        self.t_s = local.t_s;
        self.truth = local.oracle;
    }

    fn exchange(
        &mut self,
        _edges: &mut [()],
        _round: u32,
        _inbox: &Inbox<'_, ()>,
        _out: &mut Outbox<'_, ()>,
    ) {
    }

    fn act(&mut self, _edges: &mut [()]) -> Command {
        let Some(o) = self.truth else {
            return Command::Idle;
        };
        let (phase, t_in) = Phase::at(&self.spec.phases, self.t_s);
        let x = &self.spec.excitation;
        let n = o.n as f64;
        let f = match phase {
            Phase::Spin => {
                let q = o.omega_rad_s * o.omega_rad_s * o.sum_z2_m2 / n;
                let v_rel = o.omega_rad_s * perp(&o.z_i_in_world);
                spin_force(x.spin_gain_n_s_m, x.spin_speed_m_s, &v_rel, q)
            }
            Phase::Inertia | Phase::Observe | Phase::Mass => {
                let w_ref = *self.omega_ref.get_or_insert(o.omega_rad_s);
                let hold = hold_torque_n_m(x.spin_hold_n_m_s, w_ref, o.omega_rad_s);
                let (tau, common) = if phase == Phase::Inertia {
                    (inertia_torque_n_m(x, t_in), nalgebra::Vector2::zeros())
                } else {
                    (hold, common_force_n(x, t_in) / n)
                };
                common + tau / o.sum_z2_m2 * perp(&o.z_i_in_world)
            }
            Phase::Track => tracking_force(&self.spec.control, &knowledge(&o)),
            // The truth needs no re-identification: the schedule never settles here.
            Phase::Settle => nalgebra::Vector2::zeros(),
        };
        self.out = ProbeRow {
            phase: phase as u8 as f64,
            omega: o.omega_rad_s,
            z_i: o.z_i_in_world,
            z_c: o.z_c_in_world,
            v_c: o.v_com_in_world,
            m: o.mass_kg,
            j: o.inertia_kg_m2,
            s: o.sum_z2_m2,
            n,
            valid: f64::from(valid::ALL),
            zc_excitation: f64::NAN,
            zc_bound: f64::NAN,
            noise_std: f64::NAN,
        };
        Command::Force(f)
    }

    fn probe(&self, _edges: &[()], out: &mut [f64]) {
        self.out.write(out);
    }
}
