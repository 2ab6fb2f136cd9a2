//! Small time-keeping pieces of the franchi agent: the α-β tracker, the rotation of an estimate
//! from one step to another, and step-indexed rings of fixed size (the agent keeps a few steps
//! of history, never a number that grows with time or with the team).

use super::pair::SLOTS;

/// The gains of an α-β tracker of a scalar that changes at a slowly varying rate: with gain
/// a = 1 it returns each measurement; smaller a averages noise while following a constant rate
/// without lag (rate gain a²/(2 − a), the critically damped choice).
#[derive(Debug, Clone, Copy)]
pub(super) struct AlphaBetaGains {
    a: f64,
    b: f64,
    dt_s: f64,
}

impl AlphaBetaGains {
    pub(super) fn new(a: f64, dt_s: f64) -> Self {
        Self {
            a,
            b: a * a / (2.0 - a),
            dt_s,
        }
    }
}

/// The tracker's state: the value and its rate.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct AlphaBeta {
    x: Option<(f64, f64)>,
}

impl AlphaBeta {
    pub(super) fn rate(&self) -> f64 {
        self.x.map_or(0.0, |(_, v)| v)
    }

    pub(super) fn update(&mut self, g: &AlphaBetaGains, z: f64) -> f64 {
        let (x, v) = match self.x {
            None => (z, 0.0),
            Some((x, v)) => {
                let pred = x + v * g.dt_s;
                let r = z - pred;
                (pred + g.a * r, v + g.b * r / g.dt_s)
            }
        };
        self.x = Some((x, v));
        x
    }
}

/// How far the body turns between two steps, from ω̂ at step `at` and its rate: the trapezoid
/// of ω extrapolated linearly. Every rotation of an estimate to another instant goes through
/// here, so all of a robot's estimates move together.
#[derive(Debug, Clone, Copy)]
pub(super) struct Turner {
    pub(super) omega: Option<f64>,
    pub(super) rate: f64,
    pub(super) at: Option<u64>,
    pub(super) dt_s: f64,
}

impl Turner {
    /// The angle from step `from` to step `to` (either order).
    pub(super) fn turn(&self, from: u64, to: u64) -> f64 {
        let (Some(w), Some(s)) = (self.omega, self.at) else {
            return 0.0;
        };
        let t = |k: u64| (k as f64 - s as f64) * self.dt_s;
        let (a, b) = (t(from), t(to));
        (b - a) * (w + 0.5 * self.rate * (a + b))
    }
}

/// The values of the last SLOTS steps of something written at every step, in order (each step
/// once or more, none skipped): a step's value is there iff it is one of the last SLOTS steps
/// written, so no slot needs a tag.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepRing<T> {
    vals: [T; SLOTS],
    /// The first and the last step written (`first > last`: nothing yet).
    first: u64,
    last: u64,
}

impl<T: Copy> StepRing<T> {
    pub(super) fn new(fill: T) -> Self {
        Self {
            vals: [fill; SLOTS],
            first: 1,
            last: 0,
        }
    }

    pub(super) fn get(&self, step: u64) -> Option<T> {
        (self.first <= step && step <= self.last && self.last - step < SLOTS as u64)
            .then(|| self.vals[(step % SLOTS as u64) as usize])
    }

    /// Writes step `step`: the last one again, or a later one. After a gap (steps the robot
    /// skipped, e.g. while it stood still after a membership change) the ring starts afresh:
    /// the steps before the gap are no longer contiguous with the new ones.
    pub(super) fn put(&mut self, step: u64, v: T) {
        if self.first > self.last || step > self.last + 1 {
            self.first = step;
        } else {
            debug_assert!(step == self.last || step == self.last + 1, "steps in order");
        }
        self.last = step;
        self.vals[(step % SLOTS as u64) as usize] = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_after_a_gap_forgets_the_steps_before_it() {
        let mut r = StepRing::new(0.0);
        for k in 10..14u64 {
            r.put(k, k as f64);
        }
        assert_eq!(r.get(12), Some(12.0));
        // Steps 14..20 were skipped: what was kept before them is not handed out as if recent.
        r.put(20, 20.0);
        assert_eq!(r.get(20), Some(20.0));
        assert_eq!(r.get(13), None);
        assert_eq!(r.get(12), None);
    }
}
