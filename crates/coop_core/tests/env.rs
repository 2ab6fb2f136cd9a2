//! The step API against the loop: a policy that computes what a built-in agent computes, fed
//! only its observations, reproduces the built-in run bit for bit — forces without messages
//! (transport_pi) and messages through a lossy, delayed channel with a crash (consensus).

mod common;

use coop_core::algorithms::python::PythonSpec;
use coop_core::net::{ChannelModel, Crash, LinkDirection, LinkFailure};
use coop_core::record::Col;
use coop_core::scenario::{AlgorithmSpec, GraphSpec, NoiseSpec, Plan, ScenarioSpec};
use coop_core::sim::env::{Actions, Buffers, EnvBatch, Messages, Observations, StepInfo};
use coop_core::sim::{Silent, run};

/// The batch's own buffers, split for a call.
struct Bufs(Buffers);

impl Bufs {
    fn new(env: &EnvBatch) -> Self {
        Self(Buffers::new(env.num_copies(), &env.shape()))
    }
    fn split(&mut self) -> (Observations<'_>, StepInfo<'_>) {
        self.0.views()
    }
}

impl std::ops::Deref for Bufs {
    type Target = Buffers;
    fn deref(&self) -> &Buffers {
        &self.0
    }
}

fn python(spec: &ScenarioSpec, message_width: u32) -> ScenarioSpec {
    let mut s = spec.clone();
    s.algorithm = AlgorithmSpec::Python(PythonSpec {
        message_width,
        ..PythonSpec::default()
    });
    s
}

fn env(spec: ScenarioSpec, copies: usize, record: bool, autoreset: bool, threads: u32) -> EnvBatch {
    EnvBatch::new(
        Plan::build(spec).unwrap(),
        copies,
        record,
        autoreset,
        threads,
    )
    .unwrap()
}

/// transport_pi's eq. (39), written from the observation alone.
#[test]
fn a_transport_pi_policy_reproduces_the_built_in_run() {
    let spec = common::berman(&[0.0, 60.0, 150.0, 200.0, 290.0], 2.0, 0.5, 2.0)
        .with_noise(NoiseSpec {
            velocity_std_m_s: 0.002,
            force_std_n: 0.01,
            ..NoiseSpec::default()
        })
        .with_seed(11);
    let built_in = run(spec.clone(), &mut Silent).unwrap();
    let mut e = env(python(&spec, 0), 1, true, false, 1);
    let sh = e.shape();
    assert_eq!((sh.n, sh.sensor_width, sh.command_width), (5, 4, 2));
    let (k, k_i, dt) = (2.0, 0.5, spec.dt_s);
    let mut integral = vec![[0.0f64; 2]; sh.n];
    let mut command = vec![0.0; sh.n * 2];
    let mut b = Bufs::new(&e);
    let (o, i) = b.split();
    e.reset(None, o, i).unwrap();
    while e.running(0) {
        for r in 0..sh.n {
            for c in 0..2 {
                let v = b.sensors[r * 4 + c];
                let err = [0.1, 0.0][c] - v;
                integral[r][c] += err * dt;
                command[r * 2 + c] = k * err + k_i * integral[r][c];
            }
        }
        let act = Actions {
            command: &command,
            messages: Messages::None,
        };
        let (o, i) = b.split();
        e.step(act, o, i).unwrap();
    }
    let mine = e.finish(0).unwrap();
    for col in [
        Col::PayloadPose,
        Col::PayloadTwist,
        Col::RobotForce,
        Col::RobotVel,
    ] {
        let (a, z) = (&built_in.recording[col], &mine.recording[col]);
        assert_eq!(a.len(), z.len(), "{col:?}");
        assert!(
            a.iter().zip(z).all(|(x, y)| x.to_bits() == y.to_bits()),
            "{col:?} differs"
        );
    }
    assert_eq!(built_in.recording.t_s, mine.recording.t_s);
    assert!(
        built_in.recording[Col::PayloadPose][3 * 200] > 0.05,
        "the load moved"
    );
}

/// Metropolis consensus as a policy: the messages arrive as the built-in agent's do (latency 2
/// rounds, 20 % drops, a link down from 0.2 to 0.6 s, a crash at 0.3 s), so the values agree bit for bit, and so do the message
/// counts (the bytes differ: two f64 against an f64 and a varint).
#[test]
fn a_consensus_policy_reproduces_the_built_in_run_through_a_lossy_channel() {
    let n = 8;
    let values: Vec<f64> = (0..n).map(|i| ((i * 5) % n) as f64 * 0.3).collect();
    let spec = common::consensus(n, GraphSpec::Ring, Some(values.clone()), 120).with_channel(
        ChannelModel {
            latency_rounds: 2,
            drop_prob: 0.2,
            crashes: vec![Crash { robot: 3, t_s: 0.3 }],
            link_failures: vec![LinkFailure {
                a: 1,
                b: 2,
                t0_s: 0.2,
                t1_s: 0.6,
                direction: LinkDirection::Both,
            }],
            ..ChannelModel::default()
        },
    );
    let built_in = run(spec.clone(), &mut Silent).unwrap();
    let mut e = env(python(&spec, 2), 1, true, false, 1);
    let sh = e.shape();
    assert_eq!((sh.slots, sh.message_width), (2, 2));
    let degree = |i: usize| {
        (0..sh.slots)
            .filter(|&s| e.neighbors()[i * sh.slots + s] >= 0)
            .count()
    };
    let deg: Vec<f64> = (0..n).map(|i| degree(i) as f64).collect();
    let mut x = values.clone();
    let mut b = Bufs::new(&e);
    let (o, i) = b.split();
    e.reset(None, o, i).unwrap();
    let mut trace = Vec::new();
    let mut message = vec![0.0; n * 2];
    let command = vec![0.0; n * 2];
    while e.running(0) {
        for r in 0..n {
            if !b.alive[r] {
                continue;
            }
            let xr = x[r];
            let received = (0..sh.slots)
                .filter(|&s| b.inbox_mask[r * sh.slots + s])
                .map(|s| {
                    let m = &b.inbox[(r * sh.slots + s) * 2..(r * sh.slots + s) * 2 + 2];
                    coop_core::blocks::consensus::metropolis_weight(deg[r] as u32, m[1] as u32)
                        * (m[0] - xr)
                });
            let delta: f64 = received.sum();
            x[r] = xr + delta;
            message[r * 2] = x[r];
            message[r * 2 + 1] = deg[r];
        }
        trace.extend((0..n).map(|r| if b.alive[r] { x[r] } else { f64::NAN }));
        let send = b.alive.clone();
        let act = Actions {
            command: &command,
            messages: Messages::Broadcast {
                values: &message,
                send: Some(&send),
            },
        };
        let (o, i) = b.split();
        e.step(act, o, i).unwrap();
    }
    let mine = e.finish(0).unwrap();
    let rust = &built_in.recording.estimates[0].data;
    assert_eq!(rust.len(), trace.len());
    assert!(
        rust.iter()
            .zip(&trace)
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "values differ"
    );
    for (a, z) in built_in.net_totals.iter().zip(&mine.net_totals) {
        assert_eq!(
            (a.msgs_sent, a.msgs_dropped, a.msgs_received),
            (z.msgs_sent, z.msgs_dropped, z.msgs_received)
        );
        assert!(z.bytes_sent > a.bytes_sent || a.msgs_sent == 0);
    }
    assert!(
        built_in.net_totals[0].msgs_dropped > 0,
        "the channel lost messages"
    );
    let alive = mine.recording.alive();
    assert_eq!(alive[alive.len() - n + 3], 0, "robot 3 crashed");
}

/// A batch is its copies: copy 0 is a batch of one, threads change nothing, noise differs
/// between copies, and an ended copy is reset by the next step when asked.
#[test]
fn batches_are_deterministic_and_reset_per_copy() {
    let spec = python(
        &common::berman(&[0.0, 120.0, 240.0], 1.0, 0.0, 0.05).with_noise(NoiseSpec {
            velocity_std_m_s: 0.01,
            ..NoiseSpec::default()
        }),
        0,
    );
    let steps = 5;
    let trace = |copies: usize, threads: u32| {
        let mut e = env(spec.clone(), copies, false, true, threads);
        let mut b = Bufs::new(&e);
        let command: Vec<f64> = (0..copies * 3 * 2).map(|i| (i % 7) as f64 * 0.1).collect();
        let (o, i) = b.split();
        e.reset(Some(42), o, i).unwrap();
        let mut out = vec![(
            b.sensors.clone(),
            b.step.clone(),
            b.truncated.clone(),
            b.reset.clone(),
        )];
        for _ in 0..steps + 2 {
            let act = Actions {
                command: &command,
                messages: Messages::None,
            };
            let (o, i) = b.split();
            e.step(act, o, i).unwrap();
            out.push((
                b.sensors.clone(),
                b.step.clone(),
                b.truncated.clone(),
                b.reset.clone(),
            ));
        }
        out
    };
    let serial = trace(4, 1);
    assert_eq!(serial, trace(4, 2));
    let one = trace(1, 1);
    for (a, z) in serial.iter().zip(&one) {
        assert_eq!(a.0[..12], z.0[..], "copy 0 is a batch of one");
    }
    assert_ne!(
        serial[1].0[..12],
        serial[1].0[12..24],
        "copies draw their own noise"
    );
    // 0.05 s at dt 0.01: steps 0..=5; the observation of step 5 is the last (truncated), the
    // next step resets.
    assert_eq!(serial[steps].1, vec![5; 4]);
    assert!(serial[steps].2.iter().all(|&t| t));
    assert_eq!(serial[steps + 1].1, vec![0; 4]);
    assert!(serial[steps + 1].3.iter().all(|&r| r));
    assert_ne!(
        serial[0].0,
        serial[steps + 1].0,
        "a new episode, a new seed"
    );
}

#[test]
fn bad_actions_and_built_in_algorithms_are_refused() {
    let spec = common::berman(&[0.0, 180.0], 1.0, 0.0, 0.05);
    let e = EnvBatch::new(Plan::build(spec.clone()).unwrap(), 1, false, false, 1);
    let msg = e.err().unwrap().to_string();
    assert!(msg.contains("algorithm.kind"), "{msg}");
    let mut e = env(python(&spec, 0), 2, false, false, 1);
    let mut b = Bufs::new(&e);
    let (o, i) = b.split();
    e.reset(None, o, i).unwrap();
    let mut command = vec![0.0; 2 * 2 * 2];
    command[6] = f64::NAN;
    let (o, i) = b.split();
    let msg = e
        .step(
            Actions {
                command: &command,
                messages: Messages::None,
            },
            o,
            i,
        )
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("actions.command") && msg.contains("copy 1, robot 1"),
        "{msg}"
    );
    let (o, i) = b.split();
    let msg = e
        .step(
            Actions {
                command: &command[..4],
                messages: Messages::None,
            },
            o,
            i,
        )
        .unwrap_err()
        .to_string();
    assert!(msg.contains("needs 2×4 values, got 4"), "{msg}");
    let mut bad = python(&spec, 2);
    bad.rounds_per_step = 0;
    let msg = Plan::build(bad).unwrap_err().to_string();
    assert!(msg.contains("algorithm.message_width"), "{msg}");
}

/// A copy whose robots have all crashed has ended: the next step resets it (autoreset). A copy
/// whose run was taken keeps its last state and refuses to step until a reset.
#[test]
fn a_copy_of_crashed_robots_ends_and_a_taken_run_stays_put() {
    let spec = python(
        &common::berman(&[0.0, 180.0], 1.0, 0.0, 1.0).with_channel(ChannelModel {
            crashes: vec![
                Crash {
                    robot: 0,
                    t_s: 0.02,
                },
                Crash {
                    robot: 1,
                    t_s: 0.03,
                },
            ],
            ..ChannelModel::default()
        }),
        0,
    );
    let mut e = env(spec.clone(), 2, false, true, 1);
    let mut b = Bufs::new(&e);
    let (o, i) = b.split();
    e.reset(None, o, i).unwrap();
    let command = vec![0.1; 2 * 2 * 2];
    let mut seen = Vec::new();
    for _ in 0..5 {
        let (o, i) = b.split();
        e.step(
            Actions {
                command: &command,
                messages: Messages::None,
            },
            o,
            i,
        )
        .unwrap();
        seen.push((b.step[0], b.alive[..2].to_vec(), b.reset[0]));
    }
    assert_eq!(seen[1], (2, vec![false, true], false));
    assert_eq!(seen[2], (3, vec![false, false], false));
    assert_eq!(seen[3], (0, vec![true, true], true), "all crashed: reset");
    let mut e = env(spec, 1, true, false, 1);
    let mut b = Bufs::new(&e);
    let (o, i) = b.split();
    e.reset(None, o, i).unwrap();
    let command = vec![0.1; 2 * 2];
    let act = Actions {
        command: &command,
        messages: Messages::None,
    };
    for _ in 0..2 {
        let (o, i) = b.split();
        e.step(act, o, i).unwrap();
    }
    let (mut pose, mut twist, mut pts, mut cmd) = ([0.0; 3], [0.0; 3], vec![0.0; 4], vec![0.0; 4]);
    e.state(0, &mut pose, &mut twist, &mut pts, &mut cmd)
        .unwrap();
    let out = e.finish(0).unwrap();
    assert_eq!(out.recording.t_s.len(), 2, "steps 0 and 1 were played");
    let before = (pose, twist, pts.clone());
    e.state(0, &mut pose, &mut twist, &mut pts, &mut cmd)
        .unwrap();
    assert_eq!(
        before,
        (pose, twist, pts),
        "the taken copy keeps its last state"
    );
    let (o, i) = b.split();
    assert!(
        e.step(act, o, i)
            .unwrap_err()
            .to_string()
            .contains("reset() first")
    );
    assert!(
        e.finish(0)
            .unwrap_err()
            .to_string()
            .contains("already taken")
    );
    let (o, i) = b.split();
    e.reset(None, o, i).unwrap();
    let (o, i) = b.split();
    e.step(act, o, i).unwrap();
}

/// A team that is all crashed at t = 0 would end every episode before its first step (and
/// autoreset would start the next one forever): refused, naming the field; one robot left
/// running is a team.
#[test]
fn a_team_all_crashed_at_the_start_is_refused() {
    let crashed = |robots: &[u32]| {
        python(
            &common::berman(&[0.0, 180.0], 1.0, 0.0, 1.0).with_channel(ChannelModel {
                crashes: robots
                    .iter()
                    .map(|&robot| Crash { robot, t_s: 0.0 })
                    .collect(),
                ..ChannelModel::default()
            }),
            0,
        )
    };
    let e = EnvBatch::new(Plan::build(crashed(&[0, 1])).unwrap(), 2, false, true, 1);
    let msg = e.err().unwrap().to_string();
    assert!(
        msg.contains("channel.crashes") && msg.contains("t = 0"),
        "{msg}"
    );
    assert!(EnvBatch::new(Plan::build(crashed(&[1])).unwrap(), 2, false, true, 1).is_ok());
}
