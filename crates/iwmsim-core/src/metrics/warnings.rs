//! What is physically implausible about a result, or outside a model's validity: flagged with
//! the outcome, never silently reported ([`Warning`]), and the checks a finished run makes.

use super::{FitTally, Metrics};
use crate::control::DriveDemand;

/// A result that is physically implausible or outside a model's validity, flagged with the
/// outcome (never silently reported).
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// The vehicle sped up during a braking window.
    AcceleratedUnderBraking {
        /// v0 \[m/s\].
        v0: f64,
        /// The largest speed reached \[m/s\].
        peak_speed: f64,
        /// Mean of F_ul over the window \[N\].
        f_ul_mean: f64,
        /// ∫ F_ul v dt over the window \[J\].
        uemf_work: f64,
    },
    /// The drive could not hold a cruise's speed: its speed loop sat at the machine's torque
    /// limit for a share of the window.
    DriveSaturated {
        /// Time at the limit \[s\].
        saturated_s: f64,
        /// Length of the window \[s\].
        window_s: f64,
        /// The cruise speed \[m/s\].
        target: f64,
        /// The smallest speed in the window \[m/s\].
        min_speed: f64,
        /// The largest speed in the window \[m/s\].
        peak_speed: f64,
    },
    /// In a driven window, the longitudinal UEMF did a sizeable share of the work that moves the
    /// vehicle (the `paper` path, where F_ul is an outside force on the vehicle): the motor's
    /// torque, work and energy per km are then understated by a force no source supplies.
    UemfPropulsion {
        /// ∫ F_ul v dt over the window \[J\].
        uemf_work: f64,
        /// ∫ T_m ω dt over the window \[J\].
        motor_work: f64,
        /// Mean of F_ul over the window \[N\].
        f_ul_mean: f64,
    },
    /// The vehicle rolled backwards: it could not hold its manoeuvre (a climb steeper than its
    /// traction or its machine can take).
    RolledBack {
        /// The smallest speed reached \[m/s\] (negative: backwards).
        min_speed: f64,
    },
    /// The tyre left the range its Magic Formula file was fitted over (its load or its slip).
    TireBeyondFit {
        /// The time, range and extremes.
        tally: FitTally,
        /// Length of the window \[s\].
        window_s: f64,
    },
    /// A phase current left the range the magnetics were fitted over.
    CurrentBeyondFit {
        /// The largest phase current \[A\].
        peak_current: f64,
        /// The top of the fitted range \[A\].
        fitted_max: f64,
    },
    /// One of a vehicle's corners' warnings, named by its corner (the quarter car's are bare).
    AtCorner {
        /// The corner's name (`front left`, `rear`).
        corner: &'static str,
        /// What it is.
        warning: Box<Warning>,
    },
}

impl Warning {
    /// A short stable code (`accelerated_under_braking`, `current_beyond_fit`, `drive_saturated`,
    /// `rolled_back`, `tire_beyond_fit`, `uemf_propulsion`).
    pub fn code(&self) -> &'static str {
        match self {
            Warning::AcceleratedUnderBraking { .. } => "accelerated_under_braking",
            Warning::CurrentBeyondFit { .. } => "current_beyond_fit",
            Warning::DriveSaturated { .. } => "drive_saturated",
            Warning::RolledBack { .. } => "rolled_back",
            Warning::TireBeyondFit { .. } => "tire_beyond_fit",
            Warning::UemfPropulsion { .. } => "uemf_propulsion",
            Warning::AtCorner { warning, .. } => warning.code(),
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Warning::AtCorner { corner, ref warning } => write!(f, "{corner} corner: {warning}"),
            Warning::AcceleratedUnderBraking { v0, peak_speed, f_ul_mean, uemf_work } => write!(
                f,
                "the vehicle accelerated under braking, from {v0:.2} to {peak_speed:.2} m/s: the longitudinal UEMF (mean {f_ul_mean:.0} N) \
                 outweighed the braking force. In the `paper` path F_ul acts on the vehicle as an outside force, and it injected \
                 {uemf_work:.0} J that no source in the model supplies. This is not a physical stop: lower \
                 motor.eccentricity.static_x, or set motor.longitudinal_uemf = \"none\" (F_ul as an internal force)"
            ),
            // Overspeed beyond underspeed: the regeneration was pinned at its limit (downhill).
            Warning::DriveSaturated { saturated_s, window_s, target, min_speed, peak_speed }
                if peak_speed - target > target - min_speed =>
            {
                write!(
                    f,
                    "the drive was at the machine's generating (regenerative) torque limit for {saturated_s:.2} of the {window_s:.2} s \
                     cruise: the motor cannot hold {:.1} km/h on this descent (the speed rose to {:.1} km/h), so this is not a cruise \
                     at that speed. Lower the slope, raise motor.drive.current_max, add friction braking, or use a stronger machine",
                    target * 3.6,
                    peak_speed * 3.6
                )
            }
            Warning::DriveSaturated { saturated_s, window_s, target, min_speed, peak_speed: _ } => write!(
                f,
                "the drive was at the machine's torque limit for {saturated_s:.2} of the {window_s:.2} s cruise: the motor cannot \
                 hold {:.1} km/h against this road load (the speed fell to {:.1} km/h), so this is not a cruise at that speed. \
                 Lower the speed or the slope, raise motor.drive.current_max, or use a stronger machine",
                target * 3.6,
                min_speed * 3.6
            ),
            Warning::UemfPropulsion { uemf_work, motor_work, f_ul_mean } => write!(
                f,
                "the longitudinal UEMF (mean {f_ul_mean:.1} N) did {uemf_work:.0} J of work on the vehicle beside the motor's \
                 {motor_work:.0} J: in the `paper` path F_ul is an outside force on the vehicle, so part of the propulsion came \
                 from no source in the model, and the motor torque, efficiency and energy per km understate what the road load \
                 needs. For the drive's energy set motor.longitudinal_uemf = \"none\" (F_ul as an internal force)"
            ),
            Warning::RolledBack { min_speed } => write!(
                f,
                "the vehicle rolled backwards (its speed fell to {min_speed:.2} m/s): it could not hold this manoeuvre, so its \
                 metrics are not those of the manoeuvre asked for. Lower road.slope_deg, or give the machine more torque \
                 (motor.drive.current_max, a stronger machine) or the tire more grip"
            ),
            Warning::TireBeyondFit { tally, window_s } => {
                let FitTally { range, load_s, slip_s, load_seen, slip_seen, slip_angle_s, slip_angle_seen } = tally;
                let mut parts = Vec::new();
                if load_s > 0.0 {
                    parts.push(format!(
                        "the load for {load_s:.3} s (it ranged over {:.0}–{:.0} N; the file's FZMIN–FZMAX is {:.0}–{:.0} N)",
                        load_seen.0, load_seen.1, range.load.0, range.load.1
                    ));
                }
                if slip_s > 0.0 {
                    parts.push(format!(
                        "the slip ratio for {slip_s:.3} s (λ over {:.3}–{:.3}; the file's KPUMIN–KPUMAX is λ {:.3}–{:.3})",
                        slip_seen.0, slip_seen.1, range.slip.0, range.slip.1
                    ));
                }
                if slip_angle_s > 0.0 {
                    parts.push(format!(
                        "the slip angle for {slip_angle_s:.3} s (α over {:.2}°–{:.2}°; the file's ALPMIN–ALPMAX is {:.2}°–{:.2}°)",
                        slip_angle_seen.0.to_degrees(),
                        slip_angle_seen.1.to_degrees(),
                        range.slip_angle.0.to_degrees(),
                        range.slip_angle.1.to_degrees()
                    ));
                }
                write!(
                    f,
                    "the tyre left the range its Magic Formula file was fitted over in {} of the {window_s:.3} s window: the forces \
                     there are the formula's extrapolation, not the fit (nothing is clamped)",
                    parts.join(" and ")
                )
            }
            Warning::CurrentBeyondFit { peak_current, fitted_max } => write!(
                f,
                "a phase current reached {peak_current:.1} A, past the {fitted_max:.1} A the magnetics were fitted over: the flux \
                 there is the tangent continuation, an extrapolation, so torque and UEMF are uncertain (soft chopping does not \
                 limit a braking current; consider motor.control.mode = \"hard\" or a lower current limit)"
            ),
        }
    }
}

/// What a finished run's checks need beyond its metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RunFacts {
    /// v0 \[m/s\].
    pub v0: f64,
    /// Whether the window was a braking one.
    pub braking: bool,
    /// Whether the window was a cruise.
    pub cruise: bool,
}

/// What a finished run's checks need of each corner beyond its metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CornerFacts {
    /// The drive's demand and the time it spent saturated \[s\], in a driven window.
    pub drive: Option<(DriveDemand, f64)>,
    /// The top of the range the machine's magnetics were fitted over \[A\], for an SRM.
    pub fitted_current_max: Option<f64>,
    /// The time outside the tyre's fit range, for a Magic Formula tyre.
    pub tire_fit: Option<FitTally>,
}

/// The warnings of a finished run with metrics `m`, in the order they are checked: the
/// vehicle's, then each corner's.
pub(crate) fn check(run: RunFacts, m: &Metrics, corners: &[CornerFacts]) -> Vec<Warning> {
    let mut warnings = Vec::new();
    let v = &m.vehicle;
    let v0 = run.v0;
    // A braking window whose speed rose by more than 1 % of v0 (or 0.05 m/s): the motor's
    // first milliseconds may lift it by a hair before the brake builds up, never by this.
    if run.braking && v.peak_speed_m_s > v0 + (0.01 * v0).max(0.05) {
        // Summed from the first corner's (one corner's are its own, to the bit).
        let (first, rest) = m.corners.split_first().expect("a plant has at least one corner");
        let (f_ul_mean, uemf_work) = rest.iter().fold((first.uemf_longitudinal_mean_n, first.uemf_longitudinal_work_j), |(a, b), c| {
            (a + c.uemf_longitudinal_mean_n, b + c.uemf_longitudinal_work_j)
        });
        warnings.push(Warning::AcceleratedUnderBraking { v0, peak_speed: v.peak_speed_m_s, f_ul_mean, uemf_work });
    }
    // Backwards by more than the 0.05 m/s a stop's last step may undershoot by.
    if v.min_speed_m_s < -0.05 {
        warnings.push(Warning::RolledBack { min_speed: v.min_speed_m_s });
    }
    let names = crate::plant::corner_names(m.corners.len());
    for (k, (c, facts)) in m.corners.iter().zip(corners).enumerate() {
        let from = warnings.len();
        if let Some((demand, saturated_s)) = facts.drive
            && run.cruise
            && saturated_s > 0.05 * v.window_duration_s
            && let DriveDemand::Speed(target) = demand
        {
            warnings.push(Warning::DriveSaturated {
                saturated_s,
                window_s: v.window_duration_s,
                target,
                min_speed: v.min_speed_m_s,
                peak_speed: v.peak_speed_m_s,
            });
        }
        // F_ul's work beside the motor's: 5 % of the propulsion is far above any zero-mean
        // fluctuation's residue and well below the static ε_x = 0.4 case's nineteen twentieths.
        let (w_ul, w_m) = (c.uemf_longitudinal_work_j, c.motor_work_j);
        if facts.drive.is_some() && w_ul.abs() > 0.05 * (w_ul.abs() + w_m.abs()) {
            warnings.push(Warning::UemfPropulsion { uemf_work: w_ul, motor_work: w_m, f_ul_mean: c.uemf_longitudinal_mean_n });
        }
        if let Some(tally) = facts.tire_fit
            && (tally.load_s > 0.0 || tally.slip_s > 0.0 || tally.slip_angle_s > 0.0)
        {
            warnings.push(Warning::TireBeyondFit { tally, window_s: v.window_duration_s });
        }
        if let (Some(fitted_max), Some(peak_current)) = (facts.fitted_current_max, c.peak_phase_current_a)
            && peak_current > fitted_max
        {
            warnings.push(Warning::CurrentBeyondFit { peak_current, fitted_max });
        }
        // A vehicle's corner names its own (the same check at four corners reads four times).
        if m.corners.len() > 1 {
            for w in &mut warnings[from..] {
                *w = Warning::AtCorner { corner: names[k], warning: Box::new(w.clone()) };
            }
        }
    }
    warnings
}
