//! Estimator building blocks shared by the algorithms. Each is pure and small, and tested
//! against the property its paper proves.

pub mod centroid;
pub mod consensus;
pub mod dynamic_consensus;
pub mod filtered_lls;
pub mod finite_time;
pub mod lowpass;
pub mod noise_level;
pub mod pi_consensus;
pub mod push_sum;
pub mod zc_observer;
