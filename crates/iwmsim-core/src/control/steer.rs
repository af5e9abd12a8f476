//! The steering of a vehicle's front wheels: an open-loop road-wheel angle, held at zero until
//! `start` and ramped linearly to `angle` over `ramp` (a step when `ramp` is zero); or a
//! path-following driver that holds a straight line or a circle by pure pursuit.
//!
//! # Pure pursuit
//!
//! The driver aims the rear axle's centre at the point of the path a look-ahead distance
//! `l_d = max(v T_p, l_min)` ahead and steers the front wheels onto the arc through both, the
//! kinematic (low-speed) steering angle of that arc:
//!
//! ```text
//! δ = atan(2 L sin α / l_d),   α = bearing of the look-ahead point − ψ
//! ```
//!
//! For the straight line `Y = 0` the point is `(X_r + l_d, 0)`; for a circle of radius R
//! (left turn positive) through the start, centred at `(0, R)`, it lies on the circle an arc
//! `l_d` beyond the rear axle's projection. The angle is clamped to ±`max_angle`.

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

/// The path a [`PathDriver`] holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Path {
    /// The start's heading, `Y = 0`.
    Line,
    /// The circle of radius `R` \[m\] through the start, tangent to its heading (R > 0 a left
    /// turn, centred at `(0, R)`).
    Circle(f64),
}

/// A pure-pursuit driver (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathDriver {
    /// The path.
    pub path: Path,
    /// L — wheelbase \[m\].
    pub wheelbase: f64,
    /// b_G — from the vehicle's centre of mass back to the rear axle \[m\].
    pub to_rear: f64,
    /// T_p — look-ahead time \[s\].
    pub lookahead_time: f64,
    /// l_min — shortest look-ahead \[m\].
    pub lookahead_min: f64,
    /// The largest steering angle \[rad\].
    pub max_angle: f64,
}

/// The front wheels' largest steering angle \[deg\]: the driver's clamp and the bound of the
/// stepping API's steering input (`vehicle.steer_deg`'s range says the same).
pub const MAX_STEER_DEG: f64 = 45.0;

impl PathDriver {
    /// δ \[rad\] at the vehicle's centre of mass `(x, y)` \[m\], heading `psi` \[rad\] and speed
    /// `v` \[m/s\].
    pub fn steer(&self, x: f64, y: f64, psi: f64, v: f64) -> f64 {
        let (sin, cos) = psi.sin_cos();
        let (xr, yr) = (x - self.to_rear * cos, y - self.to_rear * sin);
        let l_d = (v.abs() * self.lookahead_time).max(self.lookahead_min);
        let (tx, ty) = match self.path {
            Path::Line => (xr + l_d, 0.0),
            Path::Circle(r) => {
                // The rear axle's angle about the centre, then an arc l_d further along.
                let (cx, cy) = (0.0, r);
                let phi = (yr - cy).atan2(xr - cx) + l_d / r;
                (cx + r.abs() * phi.cos(), cy + r.abs() * phi.sin())
            }
        };
        let alpha = (ty - yr).atan2(tx - xr) - psi;
        let alpha = alpha.sin().atan2(alpha.cos());
        let d = (tx - xr).hypot(ty - yr).max(1e-9);
        (2.0 * self.wheelbase * alpha.sin() / d).atan().clamp(-self.max_angle, self.max_angle)
    }
}

/// How a vehicle's front wheels are steered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Steering {
    /// An angle over time.
    OpenLoop(OpenLoopSteer),
    /// A driver that follows a path.
    Driver(PathDriver),
}

impl Steering {
    /// δ \[rad\] at time `t` \[s\] from the window's start with the vehicle's centre of mass at
    /// `(x, y)` \[m\], heading `psi` \[rad\] and speed `v` \[m/s\].
    #[inline]
    pub fn at(&self, t: f64, x: f64, y: f64, psi: f64, v: f64) -> f64 {
        match self {
            Self::OpenLoop(s) => s.at(t),
            Self::Driver(d) => d.steer(x, y, psi, v),
        }
    }

    /// [`Steering::at`] in a run, in the window (`in_window`) or in the lead-in: the open-loop
    /// angle is zero in the lead-in (a step steer starts from straight running); the driver
    /// steers from the lead-in's start, so a constant-radius turn's window starts on its circle.
    #[inline]
    pub fn in_run(&self, in_window: bool, t: f64, x: f64, y: f64, psi: f64, v: f64) -> f64 {
        match self {
            Self::OpenLoop(_) if !in_window => 0.0,
            _ => self.at(t, x, y, psi, v),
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

    /// On its line the driver steers straight; off it, back towards it; with its rear axle on
    /// the circle at the circle's heading, the circle's kinematic angle atan(L/R).
    #[test]
    fn the_driver_steers_back_to_its_path() {
        let d = PathDriver { path: Path::Line, wheelbase: 2.7, to_rear: 1.35, lookahead_time: 1.0, lookahead_min: 2.0, max_angle: 0.6 };
        assert!(d.steer(10.0, 0.0, 0.0, 20.0).abs() < 1e-15);
        assert!(d.steer(10.0, 1.0, 0.0, 20.0) < 0.0, "left of the line: steer right");
        assert!(d.steer(10.0, -1.0, 0.0, 20.0) > 0.0);
        assert!(d.steer(10.0, 0.0, 0.1, 20.0) < 0.0, "heading left: steer right");
        let r = 100.0;
        let c = PathDriver { path: Path::Circle(r), lookahead_time: 0.0, lookahead_min: 2.0, ..d };
        // The rear axle on the circle at angle θ from the start, heading along it: the chord to
        // the look-ahead point gives exactly the circle's kinematic angle atan(L/R).
        let theta: f64 = 0.3;
        let (xr, yr, psi) = (r * theta.sin(), r - r * theta.cos(), theta);
        let (x, y) = (xr + 1.35 * psi.cos(), yr + 1.35 * psi.sin());
        let delta = c.steer(x, y, psi, 5.0);
        let kinematic = (2.7_f64 / r).atan();
        assert!((delta - kinematic).abs() < 1e-9 * kinematic, "{delta} vs {kinematic}");
        let right = PathDriver { path: Path::Circle(-r), ..c };
        assert!((right.steer(x, -y, -psi, 5.0) + delta).abs() < 1e-12, "a right turn mirrors a left one");
    }
}
