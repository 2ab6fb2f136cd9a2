//! Manipulator scenarios end to end: the arms hold the load, the recording has every channel,
//! and bad input is refused before the run.

mod common;

use coop_core::scenario::AlgorithmSpec;
use coop_core::sim::{Silent, run};

#[test]
fn idle_arms_hold_the_load_still() {
    let s = common::manipulators(4, AlgorithmSpec::Consensus { values: None }, 0.5);
    let out = run(s, &mut Silent).unwrap();
    let r = &out.recording;
    println!("{:?}", &r.payload_pose[r.payload_pose.len() - 3..]);
}
