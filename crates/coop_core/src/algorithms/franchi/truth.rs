//! The truth of every quantity a franchi robot estimates (record channel `truth`), from the
//! world the core integrates, each named as its probe: m and J of the whole system (load plus
//! robots, J about its centre of mass C), Σ‖z_i‖² and n over the robots alive, z_i = p_i − p_G
//! for every robot (p_G: the centroid of the live robots' contact points), z_C = p_G − p_C, ω
//! and v_C. Sums run over robots in id order, as the estimates are read.

use crate::record::{TruthColumn, TruthSource, WorldTruth};
use nalgebra::Vector2;

pub(super) const COLUMNS: &[TruthColumn] = &[
    TruthColumn::team("m", 1).constant(),
    TruthColumn::team("J", 1).constant(),
    TruthColumn::team("S", 1),
    TruthColumn::team("n", 1),
    TruthColumn::per_robot("z_i", 2),
    TruthColumn::team("z_c", 2),
    TruthColumn::team("omega", 1),
    TruthColumn::team("v_c", 2),
];

pub(super) struct FranchiTruth;

impl TruthSource for FranchiTruth {
    fn sample(&mut self, w: &WorldTruth<'_>, first: bool, out: &mut [Vec<f64>]) {
        let [m, j, s, n, z_i, z_c, omega, v_c] = out else {
            unreachable!("one vector per column")
        };
        if first {
            m.push(w.mass_kg);
            j.push(w.inertia_kg_m2);
        }
        let live = w.alive.iter().filter(|&&a| a).count();
        let p_g = w
            .points_in_world
            .iter()
            .zip(w.alive)
            .filter(|(_, a)| **a)
            .map(|(p, _)| *p)
            .sum::<Vector2<f64>>()
            / live.max(1) as f64;
        let mut sum_z2 = 0.0;
        for (p, &a) in w.points_in_world.iter().zip(w.alive) {
            let z = p - p_g;
            z_i.extend([z.x, z.y]);
            if a {
                sum_z2 += z.x * z.x + z.y * z.y;
            }
        }
        s.push(sum_z2);
        n.push(live as f64);
        let c = p_g - w.load.com_in_world;
        z_c.extend([c.x, c.y]);
        omega.push(w.load.omega_rad_s);
        v_c.extend([w.load.v_com_in_world.x, w.load.v_com_in_world.y]);
    }
}
