//! `router`: a random team, graph, channel model and traffic through [`Router<u64>`].
//!
//! The harness keeps its own model of every message (who sent it to whom, in which round, with
//! which per-edge sequence number, and what the channel must or may do with it) and checks the
//! router against it through the public API only:
//!
//! * `CommGraph::from_edges` rejects exactly the edge lists with a self-loop, a duplicate or an
//!   unknown robot, with the error of the first bad edge;
//! * `Outbox::send` to a non-neighbour returns `NotANeighbour`, and `exchange` returns the error
//!   of the lowest robot that made one (its first);
//! * every message in an inbox was sent to that receiver by one of its neighbours, and is seen
//!   for the first time in the first round ≥ send round + latency (never earlier, never later);
//! * per-edge FIFO: along each directed edge, messages are seen in increasing sequence number;
//! * messages the channel must drop (link down, receiver crashed, over the byte budget,
//!   `drop_prob` = 1) never arrive, and with `drop_prob` = 0 every other message does;
//! * after every round, for every robot: `msgs_sent == msgs_delivered + msgs_dropped + (its
//!   messages still in flight)`, each term equal to the model's (bytes too), the sum of in-flight
//!   equal to `Router::in_flight`, and `msgs_received` equal to what its inboxes showed;
//! * conservation: Σ msgs_received == Σ msgs_delivered (see `COOP_FUZZ_ALLOW_DEAD_RECEIVED`);
//! * serial and parallel routers produce identical traces.
//!
//! In-flight per sender is not in the API, so the harness computes it after the fact: it
//! drains the router (rounds without sends until nothing is in flight); a message was in flight
//! after round k iff it was sent at or before k and retired after k.

use crate::flag;
use arbitrary::Arbitrary;
use coop_core::error::{GraphError, RouteError};
use coop_core::graph::CommGraph;
use coop_core::ids::RobotId;
use coop_core::net::{
    ChannelModel, Crash, Inbox, LinkFailure, NetCounters, Outbox, Router, encoded_len, wire,
};
use std::collections::{BTreeSet, HashMap};
use std::sync::OnceLock;

static ALLOW_DEAD_RECEIVED: OnceLock<bool> = OnceLock::new();

/// Robot ids in edge lists and send targets are drawn from `0..ID_SPACE`, so some are unknown.
const ID_SPACE: u8 = 40;
const MAX_ROUNDS: usize = 40;
const MAX_SENDS_PER_ROUND: usize = 64;
/// Seconds per unit of `now`, and per unit of a fault's time fields / 2.
const ROUND_S: f64 = 0.5;
const FAULT_TICK_S: f64 = 0.25;

#[derive(Debug, Clone, Arbitrary)]
pub struct Case {
    /// Team size, mapped to 2..=32.
    pub n: u8,
    /// Raw undirected edges; invalid ones are filtered out before building the graph.
    pub edges: Vec<(u8, u8)>,
    /// Mapped to 1..=4.
    pub latency: u8,
    /// < 128: no loss; otherwise (drop − 128) / 127, so both 0 and 1 are reachable.
    pub drop: u8,
    pub byte_budget: Option<u8>,
    /// (a, b, t0, duration) in fault ticks.
    pub link_failures: Vec<(u8, u8, u8, u8)>,
    /// (robot, t) in fault ticks; robot may be unknown.
    pub crashes: Vec<(u8, u8)>,
    pub seed: u64,
    /// Also run with a parallel router and compare traces.
    pub parallel: bool,
    /// Route through real wire bytes (`Router::wire_roundtrip`).
    pub wire_roundtrip: bool,
    pub rounds: Vec<RoundIn>,
}

#[derive(Debug, Clone, Arbitrary)]
pub struct RoundIn {
    /// `now` advances by 1, or by 2..=3 when `gap` ≥ 224.
    pub gap: u8,
    pub sends: Vec<SendIn>,
}

#[derive(Debug, Clone, Arbitrary)]
pub struct SendIn {
    pub from: u8,
    /// < 248: the (to % degree)-th neighbour of `from` (no send if it has none); otherwise
    /// robot `to % ID_SPACE`, which may or may not be a neighbour.
    pub to: u8,
    /// High bits of the payload (they change its varint size, hence its wire bytes).
    pub extra: u64,
}

/// The payload carries (from, to, seq) so the harness can identify every message it sees.
const SEQ_BITS: u32 = 20;
const ID_BITS: u32 = 5;
const LOW_BITS: u32 = SEQ_BITS + 2 * ID_BITS;

fn payload(from: RobotId, to: RobotId, seq: u64, extra: u64) -> u64 {
    (extra & !((1u64 << LOW_BITS) - 1))
        | (u64::from(to) << (SEQ_BITS + ID_BITS))
        | (u64::from(from) << SEQ_BITS)
        | seq
}

fn unpack(p: u64) -> (RobotId, RobotId, u64) {
    let mask = (1u64 << ID_BITS) - 1;
    (
        ((p >> SEQ_BITS) & mask) as RobotId,
        ((p >> (SEQ_BITS + ID_BITS)) & mask) as RobotId,
        p & ((1u64 << SEQ_BITS) - 1),
    )
}

/// One robot's slot in `Router::exchange`: what it will send and what it saw.
#[derive(Debug, Default)]
struct Bot {
    alive: bool,
    sends: Vec<(RobotId, u64)>,
    results: Vec<Result<(), RouteError>>,
    view: Vec<(RobotId, u64)>,
    inbox_len: usize,
    inbox_empty: bool,
    me: RobotId,
    neighbors: Vec<RobotId>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fate {
    MustDrop(&'static str),
    MustArrive,
    Either,
}

#[derive(Debug, Clone)]
struct MsgModel {
    from: RobotId,
    to: RobotId,
    seq: u64,
    payload: u64,
    /// Round index (not `now`) and `now` of the `deliver_and_send` that committed it.
    commit: Option<(usize, u64)>,
    bytes: u64,
    fate: Fate,
    first_seen_now: Option<u64>,
    /// Round index that retired it, and whether its receiver was alive then.
    retired: Option<(usize, bool)>,
}

/// Everything observable about one run, compared between serial and parallel routers.
#[derive(Debug, PartialEq)]
pub struct Trace {
    views: Vec<Vec<Vec<(RobotId, u64)>>>,
    counters: Vec<Vec<NetCounters>>,
    in_flight: Vec<usize>,
    error: Option<RouteError>,
}

/// The channel and graph a case describes, after mapping its raw fields.
struct Setup {
    n: u32,
    graph: CommGraph,
    model: ChannelModel,
    latency: u64,
    crash_s: Vec<f64>,
}

fn map_drop(raw: u8) -> f64 {
    if raw < 128 {
        0.0
    } else {
        f64::from(raw - 128) / 127.0
    }
}

fn build_setup(case: &Case) -> Setup {
    let n = 2 + u32::from(case.n) % 31;
    let raw: Vec<(RobotId, RobotId)> = case
        .edges
        .iter()
        .take(256)
        .map(|&(a, b)| (u32::from(a % ID_SPACE), u32::from(b % ID_SPACE)))
        .collect();
    // Predict what from_edges says about the raw list: the first bad edge decides.
    let mut seen = BTreeSet::new();
    let mut valid = Vec::new();
    let mut expected_err = None;
    for &(a, b) in &raw {
        let err = if a >= n || b >= n {
            Some(GraphError::UnknownRobot {
                a,
                b,
                bad: if a >= n { a } else { b },
                n,
            })
        } else if a == b {
            Some(GraphError::SelfLoop { a })
        } else if !seen.insert((a.min(b), a.max(b))) {
            Some(GraphError::DuplicateEdge { a, b })
        } else {
            valid.push((a, b));
            None
        };
        if expected_err.is_none() {
            expected_err = err;
        }
    }
    match (CommGraph::from_edges(n, &raw), expected_err) {
        (Ok(_), None) => {}
        (Err(got), Some(want)) => assert_eq!(got, want, "from_edges rejected {raw:?}"),
        (got, want) => panic!("from_edges({n}, {raw:?}) = {got:?}, expected error {want:?}"),
    }
    let graph = CommGraph::from_edges(n, &valid).expect("filtered edges are valid");
    assert_eq!(graph.n(), n);
    assert_eq!(graph.edge_count(), valid.len());
    let want: Vec<_> = seen.iter().copied().collect();
    assert_eq!(graph.edges(), want);
    for i in 0..n {
        let nb = graph.neighbors(i);
        assert!(nb.windows(2).all(|w| w[0] < w[1]), "unsorted neighbours");
        for (slot, &j) in nb.iter().enumerate() {
            assert_eq!(graph.slot_of(i, j), Some(slot));
            assert!(graph.neighbors(j).contains(&i), "asymmetric adjacency");
        }
    }

    let model = ChannelModel {
        latency_rounds: 1 + u32::from(case.latency % 4),
        drop_prob: map_drop(case.drop),
        byte_budget_per_round: case.byte_budget.map(u64::from),
        link_failures: case
            .link_failures
            .iter()
            .take(16)
            .map(|&(a, b, t0, d)| {
                let t0_s = f64::from(t0 % 64) * FAULT_TICK_S;
                LinkFailure {
                    a: u32::from(a % ID_SPACE),
                    b: u32::from(b % ID_SPACE),
                    t0_s,
                    t1_s: t0_s + f64::from(d % 16) * FAULT_TICK_S,
                }
            })
            .collect(),
        crashes: case
            .crashes
            .iter()
            .take(16)
            .map(|&(r, t)| Crash {
                robot: u32::from(r % ID_SPACE),
                t_s: f64::from(t % 64) * FAULT_TICK_S,
            })
            .collect(),
    };
    let crash_s = (0..n)
        .map(|i| model.crash_time(i).unwrap_or(f64::INFINITY))
        .collect();
    Setup {
        n,
        graph,
        latency: u64::from(model.latency_rounds),
        model,
        crash_s,
    }
}

/// What a case exercised, for the smoke test to check that inputs reach the interesting paths.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Stats {
    pub rounds: u64,
    pub sent: u64,
    pub delivered: u64,
    pub dropped: u64,
    pub refused: u64,
}

/// Runs every check on `case`.
pub fn run(case: &Case) -> Stats {
    let setup = build_setup(case);
    let serial = simulate(case, &setup, false);
    if case.parallel {
        let parallel = simulate(case, &setup, true);
        assert_eq!(serial, parallel, "serial and parallel routers differ");
    }
    let last = serial.counters.last();
    let total = |f: fn(&NetCounters) -> u64| last.map_or(0, |c| c.iter().map(f).sum());
    Stats {
        rounds: serial.counters.len() as u64,
        sent: total(|c| c.msgs_sent),
        delivered: total(|c| c.msgs_delivered),
        dropped: total(|c| c.msgs_dropped),
        refused: u64::from(serial.error.is_some()),
    }
}

fn link_down(model: &ChannelModel, a: RobotId, b: RobotId, t_s: f64) -> bool {
    model.link_failures.iter().any(|f| {
        ((f.a == a && f.b == b) || (f.a == b && f.b == a)) && f.t0_s <= t_s && t_s <= f.t1_s
    })
}

fn simulate(case: &Case, s: &Setup, parallel: bool) -> Trace {
    let n = s.n as usize;
    let graph = &s.graph;
    let mut router: Router<u64> = Router::new(graph.clone(), &s.model, case.seed)
        .parallel(parallel)
        .wire_roundtrip(case.wire_roundtrip);
    let mut bots: Vec<Bot> = (0..n).map(|_| Bot::default()).collect();
    let mut msgs: Vec<MsgModel> = Vec::new();
    let mut index: HashMap<(RobotId, RobotId, u64), usize> = HashMap::new();
    let mut next_seq: HashMap<(RobotId, RobotId), u64> = HashMap::new();
    let mut last_retired_seq: HashMap<(RobotId, RobotId), u64> = HashMap::new();
    // Per robot: messages written to its outbox but not yet committed by deliver_and_send.
    let mut pending: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut received: Vec<(u64, u64)> = vec![(0, 0); n];
    let mut received_snap: Vec<Vec<(u64, u64)>> = Vec::new();
    let mut trace = Trace {
        views: Vec::new(),
        counters: Vec::new(),
        in_flight: Vec::new(),
        error: None,
    };

    let rounds: Vec<&RoundIn> = case.rounds.iter().take(MAX_ROUNDS).collect();
    let mut now: u64 = 0;
    let mut prev_now: Option<u64> = None;
    let mut k = 0usize; // round index
    let mut drained = 0u64;
    loop {
        // After the input's rounds (or its first routing error), drain: rounds without sends.
        let input = if trace.error.is_none() {
            rounds.get(k).copied()
        } else {
            None
        };
        if input.is_none() {
            if router.in_flight() == 0 && pending.iter().all(Vec::is_empty) {
                break;
            }
            drained += 1;
            assert!(
                drained <= s.latency + 2,
                "router still has {} messages in flight after {drained} drain rounds",
                router.in_flight()
            );
        }
        if k > 0 {
            now += match input {
                Some(r) if r.gap >= 224 => 2 + u64::from(r.gap % 2),
                _ => 1,
            };
        }
        let t_s = now as f64 * ROUND_S;

        // Plan this round's sends. Crashed robots do not send (as in the sim loop).
        for (i, bot) in bots.iter_mut().enumerate() {
            bot.alive = router.alive(i as RobotId, t_s);
            assert_eq!(bot.alive, t_s < s.crash_s[i], "Router::alive disagrees");
            bot.sends.clear();
            bot.results.clear();
            bot.view.clear();
        }
        if let Some(r) = input {
            for snd in r.sends.iter().take(MAX_SENDS_PER_ROUND) {
                let from = u32::from(snd.from) % s.n;
                if !bots[from as usize].alive {
                    continue;
                }
                let nb = graph.neighbors(from);
                let to = if snd.to >= 248 {
                    u32::from(snd.to % ID_SPACE)
                } else if nb.is_empty() {
                    continue;
                } else {
                    nb[snd.to as usize % nb.len()]
                };
                let p = if graph.slot_of(from, to).is_some() {
                    let seq = next_seq.entry((from, to)).or_insert(0);
                    let p = payload(from, to, *seq, snd.extra);
                    index.insert((from, to, *seq), msgs.len());
                    msgs.push(MsgModel {
                        from,
                        to,
                        seq: *seq,
                        payload: p,
                        commit: None,
                        bytes: 0,
                        fate: Fate::Either,
                        first_seen_now: None,
                        retired: None,
                    });
                    pending[from as usize].push(msgs.len() - 1);
                    *seq += 1;
                    p
                } else {
                    snd.extra
                };
                bots[from as usize].sends.push((to, p));
            }
        }
        // exchange reports the first refused send of the lowest robot that made one.
        let expect_err = bots.iter().enumerate().find_map(|(i, b)| {
            let from = i as RobotId;
            b.sends
                .iter()
                .find(|&&(to, _)| graph.slot_of(from, to).is_none())
                .map(|&(to, _)| RouteError::NotANeighbour { from, to })
        });

        // Phase one.
        let result = router.exchange(
            now,
            &mut bots,
            |i, bot: &mut Bot, inbox: &Inbox<'_, u64>, out: &mut Outbox<'_, u64>| {
                bot.me = out.me();
                bot.neighbors = out.neighbors().to_vec();
                bot.view.extend(inbox.iter().map(|(j, &m)| (j, m)));
                bot.inbox_len = inbox.len();
                bot.inbox_empty = inbox.is_empty();
                debug_assert_eq!(bot.me, i);
                if bot.alive {
                    let sends = std::mem::take(&mut bot.sends);
                    for &(to, m) in &sends {
                        let r = out.send(to, m);
                        bot.results.push(r);
                    }
                    bot.sends = sends;
                }
            },
        );
        let mut views = Vec::with_capacity(n);
        for (i, bot) in bots.iter().enumerate() {
            let me = i as RobotId;
            assert_eq!(bot.me, me, "Outbox::me");
            assert_eq!(bot.neighbors, graph.neighbors(me), "Outbox::neighbors");
            assert_eq!(bot.inbox_len, bot.view.len(), "Inbox::len");
            assert_eq!(bot.inbox_empty, bot.view.is_empty(), "Inbox::is_empty");
            for (&(to, _), r) in bot.sends.iter().zip(&bot.results) {
                if graph.slot_of(me, to).is_some() {
                    assert_eq!(r, &Ok(()), "send {me} -> neighbour {to} refused");
                } else {
                    assert_eq!(
                        r,
                        &Err(RouteError::NotANeighbour { from: me, to }),
                        "send {me} -> non-neighbour {to}"
                    );
                }
            }
            assert_eq!(bot.results.len(), bot.sends.len());
            check_view(
                me,
                bot,
                graph,
                &mut msgs,
                &index,
                now,
                prev_now,
                s.latency,
            );
            received[i].0 += bot.view.len() as u64;
            received[i].1 += bot
                .view
                .iter()
                .map(|&(_, m)| msgs[index[&unpack(m)]].bytes)
                .sum::<u64>();
            views.push(bot.view.clone());
        }
        trace.views.push(views);
        prev_now = Some(now);

        if input.is_some() {
            assert_eq!(
                result, expect_err.clone().map_or(Ok(()), Err),
                "exchange result at round {now}"
            );
        }
        if let (Some(_), Err(e)) = (input, &result) {
            // The sim stops here without moving messages; so do we, then drain. Writes of
            // this round stay in the outboxes and go out with the next deliver_and_send.
            trace.error = Some(e.clone());
            k += 1;
            trace.counters.push((0..n).map(|i| router.counters(i as RobotId)).collect());
            trace.in_flight.push(router.in_flight());
            received_snap.push(received.clone());
            // Not retired: these stay visible next round. Forget we saw them.
            for bot in &bots {
                for &(_, m) in &bot.view {
                    let idx = index[&unpack(m)];
                    if msgs[idx].first_seen_now == Some(now) {
                        msgs[idx].first_seen_now = None;
                    }
                }
            }
            prev_now = None;
            continue;
        }

        // Phase two: retire what was seen, commit what was written.
        for (j, bot) in bots.iter().enumerate() {
            let alive = t_s < s.crash_s[j];
            for &(_, m) in &bot.view {
                let idx = index[&unpack(m)];
                let msg = &mut msgs[idx];
                assert!(msg.retired.is_none(), "message {m:#x} retired twice");
                msg.retired = Some((k, alive));
                let last = last_retired_seq.insert((msg.from, msg.to), msg.seq);
                assert!(
                    last.is_none_or(|l| l < msg.seq),
                    "FIFO broken on {} -> {}: seq {} after {:?}",
                    msg.from,
                    msg.to,
                    msg.seq,
                    last
                );
            }
        }
        for (i, list) in pending.iter_mut().enumerate() {
            let from = i as RobotId;
            let mut used: HashMap<RobotId, u64> = HashMap::new();
            for idx in list.drain(..) {
                let msg = &mut msgs[idx];
                let p = msg.payload;
                let bytes = wire::envelope_len(encoded_len(&p)) as u64;
                let enc = wire::encode(from, msg.to, now, msg.seq, &p).expect("encode u64");
                assert_eq!(enc.len() as u64, bytes, "envelope_len disagrees with encode");
                msg.commit = Some((k, now));
                msg.bytes = bytes;
                let u = used.entry(msg.to).or_insert(0);
                *u += bytes;
                let over_budget = s.model.byte_budget_per_round.is_some_and(|b| *u > b);
                msg.fate = if link_down(&s.model, from, msg.to, t_s) {
                    Fate::MustDrop("link down")
                } else if t_s >= s.crash_s[msg.to as usize] {
                    Fate::MustDrop("receiver crashed")
                } else if over_budget {
                    Fate::MustDrop("over the byte budget")
                } else if s.model.drop_prob >= 1.0 {
                    Fate::MustDrop("drop_prob = 1")
                } else if s.model.drop_prob <= 0.0 {
                    Fate::MustArrive
                } else {
                    Fate::Either
                };
            }
        }
        router
            .deliver_and_send(now, t_s)
            .expect("u64 messages survive the wire");
        trace.counters.push((0..n).map(|i| router.counters(i as RobotId)).collect());
        trace.in_flight.push(router.in_flight());
        received_snap.push(received.clone());
        k += 1;
    }

    check_accounting(s, &msgs, &trace, &received_snap);
    trace
}

#[allow(clippy::too_many_arguments)]
fn check_view(
    me: RobotId,
    bot: &Bot,
    graph: &CommGraph,
    msgs: &mut [MsgModel],
    index: &HashMap<(RobotId, RobotId, u64), usize>,
    now: u64,
    prev_now: Option<u64>,
    latency: u64,
) {
    let mut last: Option<(RobotId, u64)> = None;
    for &(j, m) in &bot.view {
        assert!(
            graph.slot_of(me, j).is_some(),
            "robot {me} got a message from {j}, not a neighbour"
        );
        let key = unpack(m);
        let (from, to, seq) = key;
        assert_eq!((from, to), (j, me), "message {m:#x} delivered to the wrong robot");
        let idx = *index
            .get(&key)
            .unwrap_or_else(|| panic!("robot {me} got {m:#x}, which nobody sent"));
        let msg = &mut msgs[idx];
        let (_, sent_now) = msg
            .commit
            .unwrap_or_else(|| panic!("robot {me} got {m:#x} before it was committed"));
        assert!(
            now >= sent_now + latency,
            "{from} -> {me} seq {seq}: sent in round {sent_now}, seen in round {now}, latency {latency}"
        );
        if msg.first_seen_now.is_none() {
            if let Some(p) = prev_now {
                assert!(
                    p < sent_now + latency,
                    "{from} -> {me} seq {seq}: sent in round {sent_now}, due {}, but not seen in round {p}",
                    sent_now + latency
                );
            }
            msg.first_seen_now = Some(now);
        }
        // Grouped by neighbour in id order, oldest first.
        if let Some((lj, ls)) = last {
            assert!(
                lj < j || (lj == j && ls < seq),
                "inbox of {me} out of order: ({lj}, {ls}) before ({j}, {seq})"
            );
        }
        last = Some((j, seq));
    }
}

fn check_accounting(
    s: &Setup,
    msgs: &[MsgModel],
    trace: &Trace,
    received_snap: &[Vec<(u64, u64)>],
) {
    let n = s.n as usize;
    for m in msgs {
        let arrived = m.retired.is_some();
        assert!(m.commit.is_some(), "a written message was never committed");
        match m.fate {
            Fate::MustDrop(why) => assert!(
                !arrived,
                "{} -> {} seq {} arrived although {why}",
                m.from, m.to, m.seq
            ),
            Fate::MustArrive => assert!(
                arrived,
                "{} -> {} seq {} was lost with drop_prob = 0 and no fault",
                m.from, m.to, m.seq
            ),
            Fate::Either => {}
        }
    }
    let allow_dead = flag("COOP_FUZZ_ALLOW_DEAD_RECEIVED", &ALLOW_DEAD_RECEIVED);
    for (k, counters) in trace.counters.iter().enumerate() {
        // Model counters after round index k.
        let mut sent = vec![(0u64, 0u64); n];
        let mut delivered = vec![(0u64, 0u64); n];
        let mut dropped = vec![(0u64, 0u64); n];
        let mut in_flight = vec![(0u64, 0u64); n];
        for m in msgs {
            let Some((ck, _)) = m.commit else { continue };
            if ck > k {
                continue;
            }
            let f = m.from as usize;
            add(&mut sent[f], m.bytes);
            match m.retired {
                Some((rk, alive)) if rk <= k => {
                    if alive {
                        add(&mut delivered[f], m.bytes);
                    } else {
                        add(&mut dropped[f], m.bytes);
                    }
                }
                Some(_) => add(&mut in_flight[f], m.bytes),
                None => add(&mut dropped[f], m.bytes),
            }
        }
        for i in 0..n {
            let c = &counters[i];
            let ctx = format!("robot {i} after round index {k}: {c:?}");
            assert_eq!(
                c.msgs_sent,
                c.msgs_delivered + c.msgs_dropped + in_flight[i].0,
                "msgs_sent != delivered + dropped + in flight ({}), {ctx}",
                in_flight[i].0
            );
            assert_eq!(
                c.bytes_sent,
                c.bytes_delivered + c.bytes_dropped + in_flight[i].1,
                "bytes_sent != delivered + dropped + in flight ({}), {ctx}",
                in_flight[i].1
            );
            assert_eq!((c.msgs_sent, c.bytes_sent), sent[i], "sent, {ctx}");
            assert_eq!(
                (c.msgs_delivered, c.bytes_delivered),
                delivered[i],
                "delivered, {ctx}"
            );
            assert_eq!((c.msgs_dropped, c.bytes_dropped), dropped[i], "dropped, {ctx}");
            assert_eq!(
                (c.msgs_received, c.bytes_received),
                received_snap[k][i],
                "received, {ctx}"
            );
        }
        let total_in_flight: u64 = in_flight.iter().map(|x| x.0).sum();
        assert_eq!(
            trace.in_flight[k] as u64, total_in_flight,
            "Router::in_flight after round index {k}"
        );
        if !allow_dead && trace.error.is_none() {
            let recv: u64 = counters.iter().map(|c| c.msgs_received).sum();
            let deliv: u64 = counters.iter().map(|c| c.msgs_delivered).sum();
            assert_eq!(
                recv,
                deliv,
                "after round index {k}: robots counted {recv} messages received but senders \
                 counted {deliv} delivered; crashed robots count as received what their \
                 senders count as dropped (crash times {:?})",
                s.crash_s
            );
        }
    }
}

fn add(acc: &mut (u64, u64), bytes: u64) {
    acc.0 += 1;
    acc.1 += bytes;
}
