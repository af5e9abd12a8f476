//! The steering of a vehicle's front wheels: an open-loop road-wheel angle, held at zero until
//! `start` and ramped linearly to `angle` over `ramp` (a step when `ramp` is zero).

/// An open-loop steering angle over the window (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OpenLoopSteer {
    /// δ — the road-wheel angle after the ramp, left positive \[rad\].
    pub angle: f64,
    /// When the ramp starts, from the window's start \[s\].
    pub start: f64,
    /// How long it takes \[s\] (0: a step).
    pub ramp: f64,
}

impl OpenLoopSteer {
    /// δ at time `t` \[s\] from the window's start (zero before it).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        if t < self.start {
            0.0
        } else if self.ramp > 0.0 {
            self.angle * ((t - self.start) / self.ramp).min(1.0)
        } else {
            self.angle
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Zero before the start, linear over the ramp, held after; a step without a ramp.
    #[test]
    fn ramps_from_the_start_and_holds() {
        let s = OpenLoopSteer { angle: 0.1, start: 0.5, ramp: 0.2 };
        assert_eq!(s.at(0.0), 0.0);
        assert_eq!(s.at(0.49), 0.0);
        assert!((s.at(0.6) - 0.05).abs() < 1e-15);
        assert!((s.at(0.7) - 0.1).abs() < 1e-15);
        assert_eq!(s.at(5.0), 0.1);
        let step = OpenLoopSteer { ramp: 0.0, ..s };
        assert_eq!(step.at(0.5), 0.1);
        assert_eq!(step.at(0.4), 0.0);
    }
}
