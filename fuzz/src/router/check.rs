//! The invariants the `router` target checks, through the public API only:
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
//!
//! The checks of the graph are in `case.rs` (where it is built), those of encoding and of
//! messages that must have arrived in `model.rs` (as messages are committed and retired), and
//! the comparison of exchange results, wire errors and serial against parallel traces in the
//! driver (`mod.rs`); the rest is here.

use super::case::Setup;
use super::model::{Book, End, Fate, MsgModel, Payload, unpack};
use super::{Bot, Trace};
use coop_core::error::RouteError;
use coop_core::graph::CommGraph;
use coop_core::ids::RobotId;
use coop_core::net::{NetCounters, Router};

/// What robot `i` did and saw in the `exchange` of round index `k` (at `now`, `t_s`): whether it
/// was called, what its outbox and inbox said, the results of its sends, and its inbox.
#[allow(clippy::too_many_arguments)]
pub(super) fn check_exchanged(
    i: usize,
    bot: &Bot,
    s: &Setup,
    book: &mut Book,
    k: usize,
    now: u64,
    prev_now: Option<u64>,
    t_s: f64,
) {
    let graph = &s.graph;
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
    check_view(me, bot, graph, book, k, now, prev_now, s.latency);
}

/// The invariants of the API alone, after round `now`, given what each robot's inboxes showed
/// so far (`received`: msgs, bytes). Returns the counters, `in_flight_from` and `in_flight`.
pub(super) fn check_round(
    router: &Router<Payload>,
    s: &Setup,
    now: u64,
    received: &[(u64, u64)],
) -> (Vec<NetCounters>, Vec<usize>, usize) {
    let n = s.n as usize;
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
    (counters, from, in_flight)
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

/// After draining: per robot and round index, the router's counters against the model's.
pub(super) fn check_accounting(s: &Setup, msgs: &[MsgModel], trace: &Trace) {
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
