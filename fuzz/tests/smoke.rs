//! Drives the fuzz checks without libFuzzer, on stable: pseudo-random inputs, plus every file
//! in `corpus/<target>/` and `artifacts/<target>/` if those exist (so a crash found by
//! `cargo fuzz` can be replayed here). `COOP_FUZZ_SMOKE_ITERS` sets the number of random inputs
//! per target (default 2000). The `scenario` target's allocation caps hold here too: this test
//! binary runs on the same capped, counting allocator.

use arbitrary::{Arbitrary, Unstructured};
use coop_fuzz::router::{Case, RoundIn, SendIn, Stats};
use std::path::Path;

#[global_allocator]
static ALLOC: coop_fuzz::alloc::Capped = coop_fuzz::alloc::Capped;

fn iters() -> u64 {
    std::env::var("COOP_FUZZ_SMOKE_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

/// xorshift64*: deterministic bytes without a dependency.
fn bytes(seed: u64, len: usize) -> Vec<u8> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..len)
        .map(|_| {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 56) as u8
        })
        .collect()
}

fn saved_inputs(target: &str) -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in ["corpus", "artifacts"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        for e in entries.flatten() {
            if e.path().is_file() {
                out.push(std::fs::read(e.path()).expect("readable input"));
            }
        }
    }
    out
}

fn run_router(data: &[u8], total: &mut Stats) {
    // As libfuzzer-sys does for a typed target: the whole input, taken to its end.
    if let Ok(case) = coop_fuzz::router::Case::arbitrary_take_rest(Unstructured::new(data)) {
        add(total, coop_fuzz::router::run(&case));
    }
}

fn add(total: &mut Stats, s: Stats) {
    total.rounds += s.rounds;
    total.sent += s.sent;
    total.delivered += s.delivered;
    total.dropped += s.dropped;
    total.void_rounds += s.void_rounds;
    total.wire_failures += s.wire_failures;
    total.invalid_channels += s.invalid_channels;
}

fn structured_case(seed: u64) -> Case {
    let b = bytes(seed, 4096);
    let mut at = 0;
    let mut next = || {
        at += 1;
        b[at % b.len()]
    };
    let n = next() % 31;
    let nn = 2 + n % 31;
    let mut edges: Vec<(u8, u8)> = (0..nn).map(|i| (i, (i + 1) % nn)).collect();
    for _ in 0..next() % 8 {
        edges.push((next() % 40, next() % 40));
    }
    let link_failures = (0..next() % 3)
        .map(|_| (next() % nn, next() % nn, next(), next()))
        .collect();
    let crashes = (0..next() % 3).map(|_| (next() % 40, next())).collect();
    let rounds = (0..1 + next() % 40)
        .map(|_| RoundIn {
            gap: next(),
            sends: (0..next() % 24)
                .map(|_| SendIn {
                    from: next(),
                    // Rarely a possibly-non-neighbour, so most rounds are not void.
                    to: if next() < 2 { 255 } else { next() % 248 },
                    extra: u64::from(next()) << (next() % 64),
                    // Now and then a payload that fails to serialize.
                    poison: if next() < 8 { 255 } else { 0 },
                })
                .collect(),
        })
        .collect();
    Case {
        n,
        edges,
        latency: next(),
        drop: next(),
        byte_budget: (next() < 64).then(&mut next),
        link_failures,
        crashes,
        seed: seed ^ 0xC00F,
        parallel: next() < 64,
        wire_roundtrip: next() < 64,
        rounds,
    }
}

/// `good` (a canonical envelope with a one-byte length prefix) made non-canonical: an overlong
/// length prefix, a trailing byte in the payload, and each single-byte varint of the payload
/// written in two bytes.
fn non_canonical(good: &[u8]) -> Vec<Vec<u8>> {
    use coop_core::net::wire::HEADER_BYTES;
    let len = good[HEADER_BYTES];
    assert!(len < 0x80);
    let payload = &good[HEADER_BYTES + 1..];
    let envelope = |p: &[u8], overlong: bool| {
        let mut v = good[..HEADER_BYTES].to_vec();
        if overlong {
            v.extend([p.len() as u8 | 0x80, 0]);
        } else {
            v.push(p.len() as u8);
        }
        v.extend(p);
        v
    };
    let mut out = vec![envelope(payload, true)];
    let mut trailing = payload.to_vec();
    trailing.push(0x45);
    out.push(envelope(&trailing, false));
    for at in 0..payload.len() {
        if payload[at] < 0x80 {
            let mut p = payload[..at].to_vec();
            p.extend([payload[at] | 0x80, 0]);
            p.extend(&payload[at + 1..]);
            out.push(envelope(&p, false));
        }
    }
    out
}

#[test]
fn wire_decode_smoke() {
    for s in saved_inputs("wire_decode") {
        coop_fuzz::wire::run(&s);
    }
    // Valid envelopes with random tails, so decoding gets past the header.
    let good = [
        coop_core::net::wire::encode(3, 4, 5, 6, &1.5f64).unwrap(),
        coop_core::net::wire::encode(
            1,
            2,
            300,
            7,
            &coop_core::blocks::consensus::ConsensusMsg {
                value: -2.0,
                degree: 3,
            },
        )
        .unwrap(),
        coop_core::net::wire::encode(0, 9, 0, 0, &vec![1.0f64, f64::NAN, 3.0]).unwrap(),
    ];
    for g in &good {
        coop_fuzz::wire::run(g);
    }
    // Non-canonical forms of valid envelopes, which the decoder must refuse.
    for g in &good {
        for bad in non_canonical(g) {
            coop_fuzz::wire::run(&bad);
        }
    }
    for i in 0..iters() {
        let b = bytes(i, (i % 64) as usize);
        coop_fuzz::wire::run(&b);
        let mut v = good[(i % 3) as usize].clone();
        let cut = (i as usize * 7) % v.len();
        v.truncate(cut.max(1));
        v.extend(bytes(i + 1_000_000, (i % 9) as usize));
        coop_fuzz::wire::run(&v);
    }
}

#[test]
fn router_smoke() {
    let mut total = Stats::default();
    for s in saved_inputs("router") {
        run_router(&s, &mut total);
    }
    for i in 0..iters() {
        run_router(&bytes(i, 64 + (i % 1024) as usize), &mut total);
    }
    // Random bytes spend most of themselves on the first collections; also build cases
    // directly, with a ring plus chords, few faults and many rounds of traffic.
    for i in 0..iters() / 4 {
        let case = structured_case(i);
        add(&mut total, coop_fuzz::router::run(&case));
    }
    eprintln!("router smoke: {total:?}");
    // Random bytes must reach every path, or the smoke test proves nothing.
    assert!(
        total.rounds > 0 && total.sent > 0 && total.delivered > 0,
        "{total:?}"
    );
    assert!(
        total.dropped > 0
            && total.void_rounds > 0
            && total.wire_failures > 0
            && total.invalid_channels > 0,
        "{total:?}"
    );
}

/// The scenario files in `examples/` (the seed corpus is a few of them).
fn example_scenarios() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("examples/")
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
        .map(|e| {
            let p = e.path();
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).expect("readable"),
            )
        })
        .collect();
    out.sort();
    out.into_iter().map(|(_, t)| t).collect()
}

/// Where each number token of `text` starts and ends.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit() || b[i] == b'-')
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'));
        if starts {
            let j = (i + 1..b.len())
                .find(|&j| !(b[j].is_ascii_digit() || b".eE+-_".contains(&b[j])))
                .unwrap_or(b.len());
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// Values that are wrong somewhere: non-finite, negative, zero, huge, tiny, wrong types.
const ODD_VALUES: [&str; 18] = [
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "-0.0",
    "1e308",
    "1e-320",
    "18446744073709551616",
    "4294967296",
    "4294967295",
    "100000",
    "\"x\"",
    "[]",
    "{}",
    "true",
    "0.5",
    "2",
];

/// `text` with one structured change chosen by `seed`: a number replaced by an odd value, a
/// line deleted or duplicated, a cut, or random bytes spliced in.
fn mutate(text: &str, seed: u64) -> Vec<u8> {
    let r = bytes(seed, 16);
    let pick = |k: usize, n: usize| {
        (u64::from_le_bytes(r[k..k + 8].try_into().unwrap()) % n.max(1) as u64) as usize
    };
    let lines: Vec<&str> = text.lines().collect();
    match r[0] % 6 {
        0 | 1 => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.as_bytes().to_vec();
            }
            let (a, b) = spans[pick(0, spans.len())];
            let v = ODD_VALUES[pick(8, ODD_VALUES.len())];
            format!("{}{v}{}", &text[..a], &text[b..]).into_bytes()
        }
        2 => {
            let k = pick(0, lines.len());
            let mut l = lines.clone();
            l.remove(k);
            l.join("\n").into_bytes()
        }
        3 => {
            let k = pick(0, lines.len());
            let mut l = lines.clone();
            l.insert(k, lines[k]);
            l.join("\n").into_bytes()
        }
        4 => text.as_bytes()[..pick(0, text.len())].to_vec(),
        _ => {
            let at = pick(0, text.len());
            let mut v = text.as_bytes()[..at].to_vec();
            v.extend(bytes(seed ^ 0x5CE, 1 + pick(8, 12)));
            v.extend(&text.as_bytes()[at..]);
            v
        }
    }
}

/// A team far larger than any input libFuzzer writes (the memory estimate and the caps must
/// hold), written as TOML.
fn big_team(n: usize, graph: &str, extra: &str) -> String {
    let mut s = format!(
        "duration_s = 1.0\ndt_s = 0.01\n{extra}\n[payload]\nmass_kg = 1.0\nshape = {{ kind = \"disc\", radius_m = 1.0 }}\n[graph]\n{graph}\n[algorithm]\nkind = \"consensus\"\n"
    );
    for i in 0..n {
        let a = i as f64 * std::f64::consts::TAU / n as f64;
        s += &format!("[[robots]]\nattach_m = [{}, {}]\n", a.cos(), a.sin());
    }
    s
}

#[test]
fn scenario_smoke() {
    let mut total = coop_fuzz::scenario::Stats::default();
    for s in saved_inputs("scenario") {
        total.add(coop_fuzz::scenario::run(&s));
    }
    let examples = example_scenarios();
    assert!(!examples.is_empty());
    let mut texts = Vec::new();
    for t in &examples {
        let st = coop_fuzz::scenario::run(t.as_bytes());
        assert_eq!(
            st.plans, 1,
            "an example scenario does not build: {st:?}\n{t}"
        );
        total.add(st);
        // The same scenario as JSON.
        let spec = coop_core::scenario::from_toml_str(t).unwrap();
        let j = serde_json::to_string_pretty(&spec).unwrap();
        let st = coop_fuzz::scenario::run(j.as_bytes());
        assert_eq!(
            st.plans, 1,
            "an example scenario as JSON does not build: {st:?}"
        );
        total.add(st);
        texts.push(t.clone());
        texts.push(j);
    }
    for i in 0..iters() {
        let t = &texts[(i % texts.len() as u64) as usize];
        let mut m = mutate(t, i);
        // Now and then a second change on top.
        if i % 3 == 0 {
            m = mutate(&String::from_utf8_lossy(&m), i + 7_000_000);
        }
        total.add(coop_fuzz::scenario::run(&m));
        total.add(coop_fuzz::scenario::run(&bytes(i, (i % 256) as usize)));
    }
    // Big teams: built or refused, under the allocation caps either way.
    let before = coop_fuzz::alloc::peak();
    for (n, graph, extra) in [
        (3000, "kind = \"complete\"", ""),
        (20_000, "kind = \"k_nearest\"\nk = 4", ""),
        (
            20_000,
            "kind = \"ring\"",
            "[execution]\nmax_memory_bytes = 1\nthreads = 20000",
        ),
        (
            5000,
            "kind = \"ring\"",
            "[record]\nevery = 1\n[execution]\nlocality = \"graph\"",
        ),
    ] {
        let st = coop_fuzz::scenario::run(big_team(n, graph, extra).as_bytes());
        assert_eq!(st.parsed, 1, "{st:?}");
        total.add(st);
    }
    eprintln!(
        "scenario smoke: {total:?}; peak heap {} MiB (was {} MiB before the big teams)",
        coop_fuzz::alloc::peak() >> 20,
        before >> 20
    );
    assert!(
        total.parse_errors > 0 && total.parsed > 0 && total.invalid > 0 && total.plans > 0,
        "{total:?}"
    );
}
