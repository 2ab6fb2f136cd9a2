//! Memory roofline of this machine, measured in the same `cargo bench` run as `scaling`.
//!
//! `scaling` reports ns per robot-step; per-robot state is ~0.1–2 KB. This file answers the
//! question "how fast can any code stream or fetch that much state here?", so a target ns per
//! robot-step can be judged reachable or not. Nothing here touches coop_core.
//!
//! Groups (working set = all bytes the kernel touches; buffers are allocated and initialised
//! outside the timed closure, only for sizes that pass the filter, and freed before the next):
//! * `roofline/triad_1t`: STREAM triad `a[i] = b[i] + s*c[i]` over f64, one thread, working set
//!   256 KiB, 2 MiB, 16 MiB, 128 MiB, 1 GiB. Throughput counts 24 B/element (read b, read c,
//!   write a); with write-allocate the hardware actually moves 32 B/element, so DRAM bandwidth
//!   is ~4/3 of the reported figure at the largest sizes. 256 KiB is in L2 (2 MiB per core),
//!   2 MiB at its edge; on the 2-vCPU dev VM the usable last-level cache is far smaller than
//!   lscpu's L3 (load latency is DRAM-like from ~12 MiB), so 16 MiB is already mostly memory.
//! * `roofline/triad_2t`: the same, the arrays split in halves over 2 threads
//!   (`std::thread::scope`), at 16 MiB, 128 MiB, 1 GiB. 2t/1t says whether one core can
//!   saturate the memory system or whether a second thread buys bandwidth.
//! * `roofline/copy_stream_1t`: a sweep over 1 KiB records (a stand-in for per-robot state):
//!   each record is read in full (16 cache lines), a few fields in its first line are updated
//!   and written back; 10³, 10⁵, 10⁶ records (≈1 MB, 100 MB, 1 GB). Throughput is records:
//!   ns per record is the floor for one robot-step that has to read 1 KiB of its own state at
//!   that team size. Scale linearly for other state sizes (bandwidth-bound: ~ns/KiB).
//! * `roofline/pointer_chase`: dependent loads, one per 64 B line, following a random single
//!   cycle (Sattolo's algorithm, splitmix64 seeded), working set 256 KiB … 1 GiB. Throughput is
//!   loads: ns per load is the latency of a cache/DRAM miss that no prefetcher can hide
//!   (4 KiB pages — THP is `madvise` here and plain `Vec`s don't ask for it — so at the big
//!   sizes it includes TLB misses, as the simulation's own allocations would).
//!
//! * `roofline/libm`: the transcendentals an estimator pays per robot-step, through the same libm
//!   calls the simulation makes (`f64::sin_cos`, `f64::atan2`): a dependent chain (latency, as
//!   inside one robot's update) and independent calls (throughput), ns per call. franchi's
//!   pair trackers need 2 `sin_cos` and 1 `atan2` per neighbour per step, plus one `sin_cos`
//!   for the turn of the body.
//!
//! Reading it against `scaling`: if a robot-step at n robots costs about the copy_stream
//! ns/record for the same total state size (scaled by bytes per robot), the step is bandwidth
//! bound and only less traffic helps; far above it, the cost is compute or latency (compare
//! with pointer_chase: each data-dependent, unprefetchable access such as a neighbour lookup
//! into a large array costs about that ns/load). triad_2t bounds what `threads = 2` can gain
//! for a memory-bound step.
//!
//! Run on an otherwise idle machine: with other processes busy, ns/load rose up to ~1.7× and
//! triad_2t fell below triad_1t here.
//!
//! Built with the workspace's default target (no `target-cpu=native`, so SSE2 vectors), like the
//! simulation itself: in-cache triad numbers are partly instruction-bound, not a cache limit.

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use std::hint::black_box;
use std::time::Duration;

const KIB: usize = 1 << 10;
const MIB: usize = 1 << 20;
const GIB: usize = 1 << 30;

const TRIAD_1T_SIZES: [usize; 5] = [256 * KIB, 2 * MIB, 16 * MIB, 128 * MIB, GIB];
const TRIAD_2T_SIZES: [usize; 3] = [16 * MIB, 128 * MIB, GIB];
const RECORD_COUNTS: [usize; 3] = [1_000, 100_000, 1_000_000];
const CHASE_SIZES: [usize; 5] = [256 * KIB, 2 * MIB, 16 * MIB, 128 * MIB, GIB];

/// Triad bytes moved per iteration, at least: small sizes repeat the pass so an iteration is
/// long enough (and the 2-thread spawn cost, ~tens of µs, stays ~1%).
const TRIAD_MIN_BYTES: usize = 256 * MIB;
/// Dependent loads per pointer-chase iteration (the walk resumes where the last one stopped).
const CHASE_LOADS: usize = 1 << 18;

fn label(bytes: usize) -> String {
    if bytes >= GIB {
        format!("{}GiB", bytes / GIB)
    } else if bytes >= MIB {
        format!("{}MiB", bytes / MIB)
    } else {
        format!("{}KiB", bytes / KIB)
    }
}

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

// ---- triad -------------------------------------------------------------------------------

fn triad(a: &mut [f64], b: &[f64], c: &[f64], s: f64) {
    for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
        *a = b + s * c;
    }
}

/// `passes` triad passes; `black_box` between passes so none is skipped or merged.
fn triad_passes(a: &mut [f64], b: &[f64], c: &[f64], passes: usize) {
    for _ in 0..passes {
        triad(
            black_box(&mut *a),
            black_box(b),
            black_box(c),
            black_box(3.0),
        );
    }
}

/// Element count for a working set of `bytes` over three arrays, and passes per iteration.
fn triad_shape(bytes: usize) -> (usize, usize) {
    let n = bytes / (3 * size_of::<f64>());
    (n, TRIAD_MIN_BYTES.div_ceil(bytes).max(1))
}

fn triad_arrays(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    // Filled with non-zero values so every page is faulted in before timing.
    (vec![0.5; n], vec![1.0; n], vec![2.0; n])
}

fn triad_group(c: &mut Criterion, name: &str, sizes: &[usize], threads: usize) {
    let mut g = c.benchmark_group(name);
    g.sampling_mode(SamplingMode::Flat);
    for &bytes in sizes {
        let (n, passes) = triad_shape(bytes);
        let mut arrays = None;
        // 24 B/element/pass counted (read b, read c, write a); real traffic is 32 B with
        // write-allocate (a's line is read before it is written).
        g.throughput(Throughput::Bytes((24 * n * passes) as u64));
        g.bench_function(BenchmarkId::from_parameter(label(bytes)), |bench| {
            let (a, b, cc) = arrays.get_or_insert_with(|| triad_arrays(n));
            bench.iter(|| {
                if threads == 1 {
                    triad_passes(a, b, cc, passes);
                } else {
                    let h = n / 2;
                    let (a0, a1) = a.split_at_mut(h);
                    let (b0, b1) = b.split_at(h);
                    let (c0, c1) = cc.split_at(h);
                    std::thread::scope(|sc| {
                        sc.spawn(|| triad_passes(a1, b1, c1, passes));
                        triad_passes(a0, b0, c0, passes);
                    });
                }
            })
        });
    }
    g.finish();
}

fn triad_1t(c: &mut Criterion) {
    triad_group(c, "roofline/triad_1t", &TRIAD_1T_SIZES, 1);
}

fn triad_2t(c: &mut Criterion) {
    triad_group(c, "roofline/triad_2t", &TRIAD_2T_SIZES, 2);
}

// ---- record sweep ------------------------------------------------------------------------

/// 1 KiB of per-robot state; `f[..8]` (the first 64 B line) holds the hot fields.
#[derive(Clone)]
#[repr(C, align(64))]
struct Record {
    f: [f64; 128],
}

const _: () = assert!(size_of::<Record>() == 1024);

/// Reads all 1 KiB (16 independent accumulators, so the sum is not an add-latency chain),
/// then updates position, velocity and a summary in the first line.
fn sweep(records: &mut [Record], dt: f64) {
    for r in records.iter_mut() {
        let mut acc = [0.0f64; 16];
        for chunk in r.f.chunks_exact(16) {
            for (a, x) in acc.iter_mut().zip(chunk) {
                *a += x;
            }
        }
        let sum: f64 = acc.iter().sum();
        r.f[0] += dt * r.f[2];
        r.f[1] += dt * r.f[3];
        r.f[7] = sum;
    }
}

fn copy_stream_1t(c: &mut Criterion) {
    let mut g = c.benchmark_group("roofline/copy_stream_1t");
    g.sampling_mode(SamplingMode::Flat);
    for &n in &RECORD_COUNTS {
        let mut records = None;
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(BenchmarkId::from_parameter(n), |bench| {
            let records = records.get_or_insert_with(|| vec![Record { f: [1e-3; 128] }; n]);
            bench.iter(|| sweep(black_box(records), black_box(1e-6)))
        });
    }
    g.finish();
}

// ---- pointer chase -----------------------------------------------------------------------

/// One node per cache line; `next` is the index of the following node.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Line {
    next: u64,
    _pad: [u64; 7],
}

/// Nodes linked into one random cycle through all of them (Sattolo: `i -> perm[i]` is a
/// single n-cycle), so each load's address depends on the previous load.
fn chase_buffer(bytes: usize, seed: u64) -> Vec<Line> {
    let n = bytes / size_of::<Line>();
    let mut perm: Vec<u32> = (0..n as u32).collect();
    let mut state = seed;
    for i in (1..n).rev() {
        let j = ((splitmix64(&mut state) as u128 * i as u128) >> 64) as usize; // j in [0, i)
        perm.swap(i, j);
    }
    perm.iter()
        .map(|&p| Line {
            next: p as u64,
            _pad: [0; 7],
        })
        .collect()
}

fn chase(lines: &[Line], mut at: usize, loads: usize) -> usize {
    for _ in 0..loads {
        at = lines[at].next as usize;
    }
    at
}

fn pointer_chase(c: &mut Criterion) {
    let mut g = c.benchmark_group("roofline/pointer_chase");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(CHASE_LOADS as u64));
    for &bytes in &CHASE_SIZES {
        let mut lines = None;
        let mut at = 0usize;
        g.bench_function(BenchmarkId::from_parameter(label(bytes)), |bench| {
            let lines =
                lines.get_or_insert_with(|| chase_buffer(bytes, 0x5EED_0000 + bytes as u64));
            bench.iter(|| {
                at = chase(black_box(lines), at, CHASE_LOADS);
                black_box(at)
            })
        });
    }
    g.finish();
}

fn libm(c: &mut Criterion) {
    const CALLS: usize = 1 << 14;
    let mut g = c.benchmark_group("roofline/libm");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(CALLS as u64));
    // Angles as an unwrapped tracker holds them: growing slowly through tens of radians.
    let angles: Vec<f64> = (0..CALLS).map(|i| 0.37 + 0.0029 * i as f64).collect();
    g.bench_function("sin_cos_chain", |b| {
        b.iter(|| {
            let mut a = black_box(0.3f64);
            for _ in 0..CALLS {
                let (s, c) = a.sin_cos();
                a = 0.5 * (a + s + c) + 0.001;
            }
            a
        });
    });
    g.bench_function("sin_cos_independent", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &a in black_box(&angles) {
                let (s, c) = a.sin_cos();
                acc += s + c;
            }
            acc
        });
    });
    g.bench_function("atan2_independent", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &a in black_box(&angles) {
                acc += (a * 0.01).atan2(1.0 - a * 0.001);
            }
            acc
        });
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1200));
    targets = triad_1t, triad_2t, copy_stream_1t, pointer_chase, libm
}
criterion_main!(benches);
