//! Robot identifiers and per-robot deterministic random streams.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A robot's index in `0..n`. Robots know their own id and their neighbours' ids, nothing else.
pub type RobotId = u32;

/// Independent random streams, so adding randomness to one part of the simulation never shifts
/// another's draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    SensorNoise = 1,
    ChannelDrops = 2,
    GraphBuild = 3,
    AgentInit = 4,
}

/// SplitMix64 finaliser: a good bijective mixer for turning (seed, stream, id) into a seed.
#[must_use]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream `stream` of robot `id` under scenario seed `seed`. Each robot owns its
/// streams, so results do not depend on the order in which robots are stepped.
#[must_use]
pub fn rng_for(seed: u64, stream: Stream, id: u64) -> ChaCha8Rng {
    let s = mix64(mix64(seed ^ mix64(stream as u64)) ^ id);
    ChaCha8Rng::seed_from_u64(s)
}
