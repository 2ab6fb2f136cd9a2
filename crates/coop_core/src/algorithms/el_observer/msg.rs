//! What an `el_observer` robot tells its neighbours each step: its estimate of the whole
//! team's state ⁱx̂ (3N numbers) and of the reference, ⁱζ and ⁱζ̇ (m each: 3N in the kinematic
//! case, 3 in the interaction case). Nothing about forces or parameters travels; one flag says the team has stopped. The size
//! grows with N — the paper's observer is distributed (one-hop) but not decentralized.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElObserverMsg {
    pub x_hat: Vec<f64>,
    pub zeta: Vec<f64>,
    pub zeta_dot: Vec<f64>,
    /// The sender has stopped the team (it heard a neighbour fall silent, or a neighbour that
    /// had): every robot that hears it stops too.
    pub stop: bool,
}
