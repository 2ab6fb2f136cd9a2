//! `router`: a random team, graph, channel model and traffic through [`Router<Payload>`].
//!
//! The harness keeps its own model of every message (who sent it to whom, in which round, with
//! which per-edge sequence number, and what the channel must or may do with it) and checks the
//! router against it through the public API only:
//!
//! * `CommGraph::from_edges` rejects exactly the edge lists with a self-loop, a duplicate or an
//!   unknown robot, with the error of the first bad edge;
//! * `Router::new` refuses exactly the channel models with latency 0 or `drop_prob` outside
//!   [0, 1] or NaN, with `InvalidChannel`; the run continues only with valid ones;
//! * `exchange` calls the agent function exactly for the robots alive at `t_s` (`Router::alive`),
//!   each with its own id and neighbours;
//! * `Outbox::send` to a non-neighbour returns `NotANeighbour`, and `exchange` returns the error
//!   of the lowest robot that made one (its first). That round is void: nothing written in it,
//!   by any robot, is ever sent or counted; the next `exchange` succeeds unless it has its own
//!   bad send (the run goes on after a void round);
//! * every message in an inbox was sent to that receiver by one of its neighbours, carries the
//!   payload it was sent with, and is seen exactly once: in the first round ≥ send round +
//!   latency (never earlier, never later);
//! * per-edge FIFO: along each directed edge, messages are seen in increasing sequence number;
//! * messages the channel must drop (link down, receiver crashed, over the byte budget,
//!   `drop_prob` = 1, failed to encode in wire round-trip mode) never arrive; with
//!   `drop_prob` = 0 every other message arrives unless its receiver crashes before it is due;
//! * in wire round-trip mode, a payload that fails to serialize makes `deliver_and_send` of that
//!   round return a `WireError::Payload`, and only that round's (the next round is clean unless
//!   it has its own failure), and is counted sent and
//!   dropped, using no byte budget;
//! * after every round, for every robot: `msgs_sent == msgs_delivered + msgs_dropped +
//!   in_flight_from(i)`, Σ `in_flight_from` == `in_flight`, `msgs_received`/`bytes_received`
//!   equal to what its inboxes showed, and Σ received == Σ delivered (msgs and bytes);
//! * after the run, per robot and round: sent and delivered (msgs and bytes) equal the model's;
//!   dropped and in flight too, up to the messages whose fate the model cannot know (random
//!   loss undecided because the receiver crashed before they were due);
//! * serial and parallel routers produce identical traces.
//!
//! Whether a randomly lost message was dropped at send or was in flight is learnt only when it
//! comes due (an alive receiver sees it, or not), so the exact per-round checks run after the
//! router has been drained (rounds without sends until nothing is in flight).

use arbitrary::Arbitrary;
use coop_core::error::{GraphError, RouteError, WireError};
use coop_core::graph::CommGraph;
use coop_core::ids::RobotId;
use coop_core::net::{
    ChannelModel, Crash, Inbox, LinkFailure, NetCounters, Outbox, Router, encoded_len, wire,
};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::{BTreeSet, HashMap};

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
    /// 255: latency 0 (refused); otherwise mapped to 1..=4.
    pub latency: u8,
    /// See [`map_drop`]: 0, (0, 1), 1, −0.0, and invalid values (NaN, ±out of range).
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
    /// 255: the payload fails to serialize (see [`Payload`]).
    pub poison: u8,
}

/// The payload carries (from, to, seq) so the harness can identify every message it sees.
const SEQ_BITS: u32 = 20;
const ID_BITS: u32 = 5;
const LOW_BITS: u32 = SEQ_BITS + 2 * ID_BITS;
/// The bit above (from, to, seq): a payload with it set refuses to serialize.
const POISON: u64 = 1 << LOW_BITS;

/// The message type of the harness: a `u64` on the wire, except that one with the [`POISON`]
/// bit fails to serialize, so wire round-trip mode sees encode failures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Payload(pub u64);

impl Serialize for Payload {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0 & POISON != 0 {
            Err(serde::ser::Error::custom("poisoned payload"))
        } else {
            s.serialize_u64(self.0)
        }
    }
}

impl<'de> Deserialize<'de> for Payload {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        u64::deserialize(d).map(Payload)
    }
}

fn payload(from: RobotId, to: RobotId, seq: u64, extra: u64, poisoned: bool) -> Payload {
    Payload(
        (extra & !((POISON << 1) - 1))
            | if poisoned { POISON } else { 0 }
            | (u64::from(to) << (SEQ_BITS + ID_BITS))
            | (u64::from(from) << SEQ_BITS)
            | seq,
    )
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
    /// Whether `exchange` called the agent function for it this round.
    called: bool,
    sends: Vec<(RobotId, Payload)>,
    results: Vec<Result<(), RouteError>>,
    view: Vec<(RobotId, u64)>,
    inbox_len: usize,
    inbox_empty: bool,
    me: RobotId,
    neighbors: Vec<RobotId>,
}

/// What the channel must do with a message, decided when it is sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fate {
    MustDrop(&'static str),
    /// Unless its receiver crashes before it is due.
    MustArrive,
    Either,
}

/// What became of a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    /// Written in a void round: never sent, never counted.
    Voided,
    /// Dropped by the channel when sent.
    DroppedAtSend,
    /// Seen by its receiver, and retired as delivered, in this round index.
    Delivered(usize),
    /// Came due in this round index with its receiver crashed: retired as dropped then if it
    /// was in flight. With fate `Either` it may instead have been dropped at send.
    DeadReceiver(usize),
}

#[derive(Debug, Clone)]
struct MsgModel {
    from: RobotId,
    to: RobotId,
    seq: u64,
    payload: Payload,
    poisoned: bool,
    /// Round index in which it was written.
    written: usize,
    /// Round index (not `now`) and `now` of the `deliver_and_send` that committed it.
    commit: Option<(usize, u64)>,
    bytes: u64,
    fate: Fate,
    /// Round index in which its receiver saw it.
    seen: Option<usize>,
    end: Option<End>,
}

/// Everything observable about one run, compared between serial and parallel routers.
#[derive(Debug, PartialEq)]
pub struct Trace {
    views: Vec<Vec<Vec<(RobotId, u64)>>>,
    exchange: Vec<Result<(), RouteError>>,
    deliver: Vec<Result<(), WireError>>,
    counters: Vec<Vec<NetCounters>>,
    in_flight_from: Vec<Vec<usize>>,
    in_flight: Vec<usize>,
}

/// The channel and graph a case describes, after mapping its raw fields.
struct Setup {
    n: u32,
    graph: CommGraph,
    model: ChannelModel,
    latency: u64,
    crash_s: Vec<f64>,
}

/// < 128: no loss; 128..=250: (raw − 128) / 122, so both 0 and 1 are reachable; then −0.0
/// (valid) and four invalid values.
fn map_drop(raw: u8) -> f64 {
    match raw {
        0..=127 => 0.0,
        128..=250 => f64::from(raw - 128) / 122.0,
        251 => -0.0,
        252 => f64::NAN,
        253 => 1.0 + f64::EPSILON,
        254 => -f64::from_bits(1),
        255 => f64::INFINITY,
    }
}

/// Why `Router::new` must refuse `model`, if it must.
fn invalid_channel(model: &ChannelModel) -> Option<&'static str> {
    let p = model.drop_prob;
    if model.latency_rounds == 0 {
        Some("latency_rounds = 0")
    } else if p.is_nan() {
        Some("drop_prob is NaN")
    } else if !(0.0..=1.0).contains(&p) {
        Some("drop_prob outside [0, 1]")
    } else {
        None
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
        latency_rounds: if case.latency == u8::MAX {
            0
        } else {
            1 + u32::from(case.latency % 4)
        },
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
    /// Rounds voided by a send to a non-neighbour.
    pub void_rounds: u64,
    /// Rounds whose `deliver_and_send` reported a payload that failed to encode.
    pub wire_failures: u64,
    /// Cases whose channel model `Router::new` refused.
    pub invalid_channels: u64,
}

/// Runs every check on `case`.
pub fn run(case: &Case) -> Stats {
    let setup = build_setup(case);
    let why = invalid_channel(&setup.model);
    let got = Router::<Payload>::new(setup.graph.clone(), &setup.model, case.seed).map(|_| ());
    match (&got, why) {
        (Ok(()), None) => {}
        (Err(RouteError::InvalidChannel(msg)), Some(_)) => {
            assert!(!msg.is_empty(), "InvalidChannel without a reason");
            return Stats {
                invalid_channels: 1,
                ..Stats::default()
            };
        }
        _ => panic!(
            "Router::new with latency_rounds {} and drop_prob {:?} ({}) returned {got:?}",
            setup.model.latency_rounds,
            setup.model.drop_prob,
            why.unwrap_or("valid")
        ),
    }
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
        void_rounds: serial.exchange.iter().filter(|r| r.is_err()).count() as u64,
        wire_failures: serial.deliver.iter().filter(|r| r.is_err()).count() as u64,
        invalid_channels: 0,
    }
}

fn link_down(model: &ChannelModel, a: RobotId, b: RobotId, t_s: f64) -> bool {
    model.link_failures.iter().any(|f| {
        ((f.a == a && f.b == b) || (f.a == b && f.b == a)) && f.t0_s <= t_s && t_s <= f.t1_s
    })
}

/// The harness's bookkeeping of messages, shared by the phases of a round.
struct Book {
    msgs: Vec<MsgModel>,
    index: HashMap<(RobotId, RobotId, u64), usize>,
    /// Last sequence number seen per directed edge, for FIFO.
    last_seen: HashMap<(RobotId, RobotId), u64>,
}

fn simulate(case: &Case, s: &Setup, parallel: bool) -> Trace {
    let n = s.n as usize;
    let graph = &s.graph;
    let mut router: Router<Payload> = Router::new(graph.clone(), &s.model, case.seed)
        .expect("a valid channel model is accepted")
        .parallel(parallel)
        .wire_roundtrip(case.wire_roundtrip);
    let mut bots: Vec<Bot> = (0..n).map(|_| Bot::default()).collect();
    let mut book = Book {
        msgs: Vec::new(),
        index: HashMap::new(),
        last_seen: HashMap::new(),
    };
    let mut next_seq: HashMap<(RobotId, RobotId), u64> = HashMap::new();
    // Per robot: messages written to its outbox this round, in order.
    let mut pending: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut received: Vec<(u64, u64)> = vec![(0, 0); n];
    let mut trace = Trace {
        views: Vec::new(),
        exchange: Vec::new(),
        deliver: Vec::new(),
        counters: Vec::new(),
        in_flight_from: Vec::new(),
        in_flight: Vec::new(),
    };

    let rounds: Vec<&RoundIn> = case.rounds.iter().take(MAX_ROUNDS).collect();
    let mut now: u64 = 0;
    let mut prev_now: Option<u64> = None;
    let mut k = 0usize; // round index
    let mut drained = 0u64;
    // Whether a payload failed to encode in an earlier round.
    loop {
        // After the input's rounds, drain: rounds without sends.
        let input = rounds.get(k).copied();
        if input.is_none() {
            if router.in_flight() == 0 {
                break;
            }
            drained += 1;
            assert!(
                drained <= s.latency,
                "router still has {} messages in flight after {} drain rounds, latency {}",
                router.in_flight(),
                drained - 1,
                s.latency
            );
        }
        if k > 0 {
            now += match input {
                Some(r) if r.gap >= 224 => 2 + u64::from(r.gap % 2),
                _ => 1,
            };
        }
        let t_s = now as f64 * ROUND_S;

        // Plan this round's sends. Crashed robots do not send.
        for (i, bot) in bots.iter_mut().enumerate() {
            bot.alive = router.alive(i as RobotId, t_s);
            assert_eq!(bot.alive, t_s < s.crash_s[i], "Router::alive disagrees");
            bot.called = false;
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
                    let poisoned = snd.poison == u8::MAX;
                    let p = payload(from, to, *seq, snd.extra, poisoned);
                    book.index.insert((from, to, *seq), book.msgs.len());
                    book.msgs.push(MsgModel {
                        from,
                        to,
                        seq: *seq,
                        payload: p,
                        poisoned,
                        written: k,
                        commit: None,
                        bytes: 0,
                        fate: Fate::Either,
                        seen: None,
                        end: None,
                    });
                    pending[from as usize].push(book.msgs.len() - 1);
                    *seq += 1;
                    p
                } else {
                    Payload(snd.extra)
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
            t_s,
            &mut bots,
            |i, bot: &mut Bot, inbox: &Inbox<'_, Payload>, out: &mut Outbox<'_, Payload>| {
                bot.called = true;
                bot.me = out.me();
                bot.neighbors = out.neighbors().to_vec();
                bot.view.extend(inbox.iter().map(|(j, m)| (j, m.0)));
                bot.inbox_len = inbox.len();
                bot.inbox_empty = inbox.is_empty();
                debug_assert_eq!(bot.me, i);
                for &(to, m) in &bot.sends {
                    bot.results.push(out.send(to, m));
                }
            },
        );
        let mut views = Vec::with_capacity(n);
        for (i, bot) in bots.iter().enumerate() {
            let me = i as RobotId;
            assert_eq!(
                bot.called, bot.alive,
                "exchange at t = {t_s} s: robot {me} (crash time {} s) called = {}",
                s.crash_s[i], bot.called
            );
            if bot.called {
                assert_eq!(bot.me, me, "Outbox::me");
                assert_eq!(bot.neighbors, graph.neighbors(me), "Outbox::neighbors");
                assert_eq!(bot.inbox_len, bot.view.len(), "Inbox::len");
                assert_eq!(bot.inbox_empty, bot.view.is_empty(), "Inbox::is_empty");
                assert_eq!(bot.results.len(), bot.sends.len());
            }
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
            check_view(me, bot, graph, &mut book, k, now, prev_now, s.latency);
            received[i].0 += bot.view.len() as u64;
            received[i].1 += bot
                .view
                .iter()
                .map(|&(_, m)| book.msgs[book.index[&unpack(m)]].bytes)
                .sum::<u64>();
            views.push(bot.view.clone());
        }
        trace.views.push(views);
        prev_now = Some(now);
        assert_eq!(
            result,
            expect_err.clone().map_or(Ok(()), Err),
            "exchange result at round {now}"
        );
        trace.exchange.push(result.clone());

        // Commit what was written, unless the round is void.
        let mut expect_wire_error = false;
        for (i, list) in pending.iter_mut().enumerate() {
            let from = i as RobotId;
            let mut used: HashMap<RobotId, u64> = HashMap::new();
            for idx in list.drain(..) {
                let msg = &mut book.msgs[idx];
                if result.is_err() {
                    msg.end = Some(End::Voided);
                    continue;
                }
                let bytes = wire::envelope_len(encoded_len(&msg.payload)) as u64;
                match wire::encode(from, msg.to, now, msg.seq, &msg.payload) {
                    Ok(enc) => {
                        assert!(!msg.poisoned, "a poisoned payload encoded");
                        assert_eq!(
                            enc.len() as u64,
                            bytes,
                            "envelope_len disagrees with encode"
                        );
                    }
                    Err(e) => {
                        assert!(msg.poisoned, "{:?} failed to encode: {e}", msg.payload);
                        assert!(matches!(e, WireError::Payload(_)), "{e:?}");
                    }
                }
                msg.commit = Some((k, now));
                msg.bytes = bytes;
                if case.wire_roundtrip && msg.poisoned {
                    // Never on the wire: uses no budget.
                    expect_wire_error = true;
                    msg.fate = Fate::MustDrop("it failed to encode");
                    msg.end = Some(End::DroppedAtSend);
                    continue;
                }
                let u = used.entry(msg.to).or_insert(0);
                *u += bytes;
                let over_budget = s.model.byte_budget_per_round.is_some_and(|b| *u > b);
                msg.fate = if link_down(&s.model, from, msg.to, t_s) {
                    Fate::MustDrop("the link was down")
                } else if t_s >= s.crash_s[msg.to as usize] {
                    Fate::MustDrop("the receiver had crashed")
                } else if over_budget {
                    Fate::MustDrop("it was over the byte budget")
                } else if s.model.drop_prob >= 1.0 {
                    Fate::MustDrop("drop_prob = 1")
                } else if s.model.drop_prob <= 0.0 {
                    Fate::MustArrive
                } else {
                    Fate::Either
                };
                if matches!(msg.fate, Fate::MustDrop(_)) {
                    msg.end = Some(End::DroppedAtSend);
                }
            }
        }

        // Phase two: retire what was seen (void round or not), enqueue what was committed.
        let delivered = router.deliver_and_send(now, t_s);
        if expect_wire_error {
            assert!(
                matches!(delivered, Err(WireError::Payload(_))),
                "deliver_and_send at round {now} with a payload that fails to encode: \
                 {delivered:?}"
            );
        } else {
            assert_eq!(
                delivered,
                Ok(()),
                "deliver_and_send at round {now}: no payload of this round failed to encode \
                 (a wire error of an earlier round must not be reported again)"
            );
        }
        trace.deliver.push(delivered);

        // Messages due now: seen (delivered), receiver crashed (dropped), or lost at send.
        for msg in &mut book.msgs {
            let Some((_, sent_now)) = msg.commit else {
                continue;
            };
            if msg.end.is_some() || sent_now + s.latency > now {
                continue;
            }
            msg.end = Some(if msg.seen == Some(k) {
                End::Delivered(k)
            } else if t_s >= s.crash_s[msg.to as usize] {
                End::DeadReceiver(k)
            } else {
                assert!(
                    msg.fate != Fate::MustArrive,
                    "{} -> {} seq {}: sent in round {sent_now} with drop_prob = 0 and no fault, \
                     not delivered in round {now}",
                    msg.from,
                    msg.to,
                    msg.seq
                );
                End::DroppedAtSend
            });
        }

        // Invariants of the API alone, after every round.
        let counters: Vec<NetCounters> = (0..n).map(|i| router.counters(i as RobotId)).collect();
        let from: Vec<usize> = (0..n)
            .map(|i| router.in_flight_from(i as RobotId))
            .collect();
        let in_flight = router.in_flight();
        assert_eq!(
            from.iter().sum::<usize>(),
            in_flight,
            "Σ in_flight_from != in_flight after round {now}: {from:?}"
        );
        for (i, c) in counters.iter().enumerate() {
            assert_eq!(
                c.msgs_sent,
                c.msgs_delivered + c.msgs_dropped + from[i] as u64,
                "robot {i} after round {now}: msgs_sent != delivered + dropped + in_flight_from \
                 ({}): {c:?}",
                from[i]
            );
            assert_eq!(
                (c.msgs_received, c.bytes_received),
                received[i],
                "robot {i} after round {now}: received != what its inboxes showed: {c:?}"
            );
        }
        let sum = |f: fn(&NetCounters) -> u64| counters.iter().map(f).sum::<u64>();
        assert_eq!(
            (sum(|c| c.msgs_received), sum(|c| c.bytes_received)),
            (sum(|c| c.msgs_delivered), sum(|c| c.bytes_delivered)),
            "after round {now}: Σ received != Σ delivered (msgs, bytes); crash times {:?}",
            s.crash_s
        );
        trace.counters.push(counters);
        trace.in_flight_from.push(from);
        trace.in_flight.push(in_flight);
        k += 1;
    }

    // The router holds nothing: what has not come due was lost at send.
    for msg in &mut book.msgs {
        if msg.end.is_none() {
            assert!(
                msg.commit.is_some(),
                "a message written in round index {} was neither committed nor voided",
                msg.written
            );
            assert!(
                msg.fate != Fate::MustArrive,
                "{} -> {} seq {}: sent with drop_prob = 0 and no fault, but the router has \
                 nothing in flight before it is due",
                msg.from,
                msg.to,
                msg.seq
            );
            msg.end = Some(End::DroppedAtSend);
        }
    }
    check_accounting(s, &book.msgs, &trace);
    trace
}

#[allow(clippy::too_many_arguments)]
fn check_view(
    me: RobotId,
    bot: &Bot,
    graph: &CommGraph,
    book: &mut Book,
    k: usize,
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
        assert_eq!(
            (from, to),
            (j, me),
            "message {m:#x} delivered to the wrong robot"
        );
        let idx = *book
            .index
            .get(&key)
            .unwrap_or_else(|| panic!("robot {me} got {m:#x}, which nobody sent"));
        let msg = &mut book.msgs[idx];
        assert_eq!(
            msg.payload.0, m,
            "{from} -> {me} seq {seq}: payload changed"
        );
        assert!(
            msg.end != Some(End::Voided),
            "{from} -> {me} seq {seq}, written in void round index {}, was delivered",
            msg.written
        );
        let (_, sent_now) = msg
            .commit
            .unwrap_or_else(|| panic!("robot {me} got {m:#x} before it was committed"));
        if let Fate::MustDrop(why) = msg.fate {
            panic!("{from} -> {me} seq {seq} arrived although {why}");
        }
        assert!(
            msg.seen.is_none(),
            "{from} -> {me} seq {seq} seen again in round {now}"
        );
        let due = sent_now + latency;
        assert!(
            now >= due,
            "{from} -> {me} seq {seq}: sent in round {sent_now}, seen in round {now}, latency {latency}"
        );
        if let Some(p) = prev_now {
            assert!(
                p < due,
                "{from} -> {me} seq {seq}: sent in round {sent_now}, due {due}, but not seen in round {p}"
            );
        }
        msg.seen = Some(k);
        // Grouped by neighbour in id order, oldest first.
        if let Some((lj, ls)) = last {
            assert!(
                lj < j || (lj == j && ls < seq),
                "inbox of {me} out of order: ({lj}, {ls}) before ({j}, {seq})"
            );
        }
        last = Some((j, seq));
        let prev = book.last_seen.insert((from, to), seq);
        assert!(
            prev.is_none_or(|l| l < seq),
            "FIFO broken on {from} -> {to}: seq {seq} after {prev:?}"
        );
    }
}

fn check_accounting(s: &Setup, msgs: &[MsgModel], trace: &Trace) {
    let n = s.n as usize;
    for (k, counters) in trace.counters.iter().enumerate() {
        // Model counters after round index k; `maybe` is lost at send or in flight.
        let mut sent = vec![(0u64, 0u64); n];
        let mut delivered = vec![(0u64, 0u64); n];
        let mut dropped = vec![(0u64, 0u64); n];
        let mut in_flight = vec![(0u64, 0u64); n];
        let mut maybe = vec![(0u64, 0u64); n];
        for m in msgs {
            let Some((ck, _)) = m.commit else { continue };
            if ck > k {
                continue;
            }
            let f = m.from as usize;
            add(&mut sent[f], m.bytes);
            match m.end.expect("every message has an end") {
                End::Voided => unreachable!("a voided message was committed"),
                End::DroppedAtSend => add(&mut dropped[f], m.bytes),
                End::Delivered(rk) if rk <= k => add(&mut delivered[f], m.bytes),
                End::DeadReceiver(rk) if rk <= k => add(&mut dropped[f], m.bytes),
                End::DeadReceiver(_) if m.fate == Fate::Either => add(&mut maybe[f], m.bytes),
                End::Delivered(_) | End::DeadReceiver(_) => add(&mut in_flight[f], m.bytes),
            }
        }
        for i in 0..n {
            let c = &counters[i];
            let fl = trace.in_flight_from[k][i] as u64;
            let ctx = format!(
                "robot {i} after round index {k}: {c:?}, in_flight_from {fl}; model: dropped \
                 {:?}, in flight {:?}, either {:?}",
                dropped[i], in_flight[i], maybe[i]
            );
            assert_eq!((c.msgs_sent, c.bytes_sent), sent[i], "sent, {ctx}");
            assert_eq!(
                (c.msgs_delivered, c.bytes_delivered),
                delivered[i],
                "delivered, {ctx}"
            );
            let within = |x: u64, lo: u64, extra: u64| lo <= x && x <= lo + extra;
            assert!(
                within(c.msgs_dropped, dropped[i].0, maybe[i].0)
                    && within(c.bytes_dropped, dropped[i].1, maybe[i].1),
                "dropped, {ctx}"
            );
            assert!(within(fl, in_flight[i].0, maybe[i].0), "in flight, {ctx}");
        }
    }
}

fn add(acc: &mut (u64, u64), bytes: u64) {
    acc.0 += 1;
    acc.1 += bytes;
}
