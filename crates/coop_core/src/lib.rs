pub mod agent;
pub mod error;
pub mod graph;
pub mod ids;
pub mod net;
pub mod plant;
