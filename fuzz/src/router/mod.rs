//! `router`: a random team, graph, channel model and traffic through [`Router<Payload>`].
//!
//! The harness keeps its own model of every message (who sent it to whom, in which round, with
//! which per-edge sequence number, and what the channel must or may do with it) and checks the
//! router against it through the public API only; the invariants are listed in `check.rs`.
//!
//! * `case.rs`: the input ([`Case`]) and the team, graph and channel model it maps to;
//! * `model.rs`: the message type ([`Payload`]) and the model of every message;
//! * `check.rs`: the invariant checks, after each exchange, after each round and after draining;
//! * here: the entry point ([`run`]) and the driver loop, which plays the input's rounds, then
//!   drains the router (rounds without sends until nothing is in flight).

mod case;
mod check;
mod model;

pub use case::{Case, RoundIn, SendIn};
pub use model::Payload;

use case::{
    ID_SPACE, MAX_ROUNDS, MAX_SENDS_PER_ROUND, ROUND_S, Setup, build_setup, invalid_channel,
};
use check::{check_accounting, check_exchanged, check_round};
use coop_core::error::{RouteError, WireError};
use coop_core::ids::RobotId;
use coop_core::net::{Inbox, NetCounters, Outbox, Router};
use model::{Book, unpack};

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

fn simulate(case: &Case, s: &Setup, parallel: bool) -> Trace {
    let n = s.n as usize;
    let graph = &s.graph;
    let mut router: Router<Payload> = Router::new(graph.clone(), &s.model, case.seed)
        .expect("a valid channel model is accepted")
        .parallel(parallel)
        .wire_roundtrip(case.wire_roundtrip);
    let mut bots: Vec<Bot> = (0..n).map(|_| Bot::default()).collect();
    let mut book = Book::new(n);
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
                    book.write(from, to, snd, k)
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
            check_exchanged(i, bot, s, &mut book, k, now, prev_now, t_s);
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
        let expect_wire_error = book.commit(result.is_err(), k, now, t_s, s, case.wire_roundtrip);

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
        book.retire_due(k, now, t_s, s);

        // Invariants of the API alone, after every round.
        let (counters, from, in_flight) = check_round(&router, s, now, &received);
        trace.counters.push(counters);
        trace.in_flight_from.push(from);
        trace.in_flight.push(in_flight);
        k += 1;
    }

    // The router holds nothing: what has not come due was lost at send.
    book.finish();
    check_accounting(s, &book.msgs, &trace);
    trace
}
