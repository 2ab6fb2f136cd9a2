//! The ratios, measured in one run and interleaved: this machine is a VM whose speed
//! drifts by tens of percent over seconds, so configurations timed one after the other (as
//! criterion does) compare different moments. Here every configuration of a workload is timed
//! in turn, round after round, and each keeps its fastest round.
//!
//! `cargo run --release -p coop_core --example ratios [-- --max-n 1000000 --rounds 5]`
//!
//! For each of consensus, transport_pi and franchi (physics off), n = 10³ … 10⁶: ns per
//! robot-step on 1 and 2 threads (each a warmed-up session, stepped for ≈ 0.2 s per round),
//! then the ratios: 10⁵ / 10³ and 10⁶ / 10³ on one thread, 2 threads over 1 at each n.

use coop_core::scenario::Plan;
use coop_core::sim::{Session, Silent};
use coop_core::workloads::{Workload, check, scenario, warmup_steps};
use std::time::Instant;

fn arg(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let max_n = arg("--max-n", 1_000_000);
    let rounds = arg("--rounds", 5);
    for w in [
        Workload::Consensus,
        Workload::TransportPi,
        Workload::FranchiSpin,
    ] {
        let sizes: Vec<usize> = [1_000, 10_000, 100_000, 1_000_000]
            .into_iter()
            .filter(|&n| n <= max_n)
            .collect();
        let budget = if w == Workload::FranchiSpin {
            1.5e6
        } else {
            2.0e7
        };
        let mut sessions: Vec<(usize, Session, u64)> = sizes
            .iter()
            .map(|&n| {
                let plan = Plan::build(scenario(w, n, false, 1)).expect("valid");
                let mut s = Session::new(&plan).expect("builds");
                s.advance(warmup_steps(w), &mut Silent).expect("runs");
                check(w, &s).expect("working");
                let steps = ((budget / n as f64) as u64).max(3);
                (n, s, steps)
            })
            .collect();
        let mut best = vec![[f64::INFINITY; 2]; sessions.len()];
        for _ in 0..rounds {
            for (i, (n, s, steps)) in sessions.iter_mut().enumerate() {
                for (t, threads) in [1u32, 2].into_iter().enumerate() {
                    s.set_threads(threads).expect("threads");
                    let t0 = Instant::now();
                    s.advance(*steps, &mut Silent).expect("runs");
                    let ns = t0.elapsed().as_nanos() as f64 / (*n as f64 * *steps as f64);
                    best[i][t] = best[i][t].min(ns);
                }
            }
        }
        for (n, s, _) in &sessions {
            check(w, s).unwrap_or_else(|e| panic!("{} n = {n}: {e}", w.name()));
        }
        println!("{}:", w.name());
        for ((n, _, _), b) in sessions.iter().zip(&best) {
            println!(
                "  n = {n:>7}: {:7.1} ns (1 thread), {:7.1} ns (2 threads): 2 threads {:.2}x",
                b[0],
                b[1],
                b[0] / b[1]
            );
        }
        let at = |n: usize| sizes.iter().position(|&m| m == n).map(|i| best[i][0]);
        if let (Some(a), Some(b)) = (at(1_000), at(100_000)) {
            println!("  10^5 / 10^3 (1 thread): {:.2}", b / a);
        }
        if let (Some(a), Some(b)) = (at(1_000), at(1_000_000)) {
            println!("  10^6 / 10^3 (1 thread): {:.2}", b / a);
        }
    }
}
