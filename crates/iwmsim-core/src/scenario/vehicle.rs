//! The vehicle the corners make (`[vehicle]`): the quarter car of the paper, one corner under a
//! body that heaves; the half car, the pitch plane of one side of a symmetric car: a front and a
//! rear corner, each with its in-wheel machine, under a body that heaves and pitches; or the full
//! vehicle, four corners under a body that moves in the plane, yaws, heaves, pitches and rolls.
//!
//! The half car carries half the car: its sprung mass is that of two of the scenario's quarter
//! cars (`2 m_b`), shared between the axles by the centre of mass's position (the front corner
//! carries `2 m_b b / L`, the rear `2 m_b a / L`); its frontal area is two corners' `aero.area`.
//! Each corner is the scenario's quarter-car corner (its suspension structure, unsprung masses,
//! tyre, brake and machine) with that share of the body above it, except where its axle's
//! section (`[vehicle.front]`, `[vehicle.rear]`) gives its own `quarter_car`, `suspension`,
//! `brake` or `motor.eccentricity`. A scenario file gives only what differs there: the loader
//! lays the axle's keys over the scenario's section (the resolved scenario then spells the
//! whole section out).
//!
//! The full vehicle carries the whole car, `M_s = 4 m_b`: each front corner `M_s b / (2L)`,
//! each rear one `M_s a / (2L)`. Its corners' sections are laid in order: the scenario's, the
//! axle's (`[vehicle.front]`), the corner's own (`[vehicle.front_left]`), and a side's road
//! surface (`vehicle.left_surface`, for a split-μ road). The left wheels run on the scenario's
//! road profile; the right ones on their own track of the same class (`roads =
//! "independent"`, seeded by the scenario's seed XOR [`RIGHT_TRACK_SEED`]) or on the left's
//! (`"same"`).

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::motor::srm::Eccentricity;
use crate::params::{check, invalid};
use crate::plant::TireParams;
use crate::scenario::{BrakeConfig, ResolvedScenario, Scenario, SuspensionConfig};
use crate::suspension::QuarterCar;

/// What the right wheels' road seed differs from the scenario's by, bit for bit (XOR), with
/// independent left and right tracks.
pub const RIGHT_TRACK_SEED: u64 = 0x9E37_79B9_7F4A_7C15;

/// What one axle's (or one corner's) corner has of its own (None: the section beneath).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AxleConfig {
    /// The axle's quarter-car parameters (its `m_b` is the vehicle's share, not given here).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quarter_car: Option<QuarterCar>,
    /// The axle's vertical structure and its parameters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension: Option<SuspensionConfig>,
    /// The axle's brake: controller (a constant torque sets the axle's share) and actuator.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub brake: Option<BrakeConfig>,
    /// The axle's machine: its eccentricity (the machine itself is the scenario's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor: Option<AxleMotor>,
    /// The axle's tyre (its friction model, combined-slip ratio, rolling resistance).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire: Option<TireParams>,
}

/// An axle's machine settings of its own.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AxleMotor {
    /// The axle's air-gap eccentricity.
    pub eccentricity: Eccentricity,
}

impl AxleConfig {
    /// Whether it gives nothing of its own (not written into a resolved scenario).
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// The vehicle (module docs).
// A scenario is described once per run: the half car's size beside the quarter car's nothing
// costs nothing, and a box would cost `Copy`.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleConfig {
    /// One corner under a body that heaves: the paper's quarter car.
    #[default]
    Quarter,
    /// A front and a rear corner under a body that heaves and pitches.
    Half(HalfCar),
    /// Four corners under a body that moves in the plane, yaws, heaves, pitches and rolls.
    Full(FullCar),
}

/// Refuses a lateral relaxation length (`tire.relaxation.lateral_length`) among `tires` (each
/// under its prefix) on `vehicle`, a vehicle without lateral slip.
pub(super) fn refuse_lateral_relaxation(tires: &[(&str, Option<&TireParams>)], vehicle: &str) -> Result<()> {
    for (prefix, tire) in tires {
        if let Some(length) = tire.and_then(|t| t.relaxation.lateral_length) {
            return Err(invalid(
                &format!("{prefix}.relaxation.lateral_length"),
                length,
                format!(
                    "no lateral relaxation length on {vehicle}, which has no lateral slip: it applies to a full vehicle's tyres (vehicle.kind = \"full\")"
                ),
            ));
        }
    }
    Ok(())
}

/// The half car's geometry and pitch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HalfCar {
    /// L — wheelbase \[m\]. Assumption (default: 2.7, a mid-size car's).
    pub wheelbase: f64,
    /// a — distance from the front axle back to the sprung mass's centre of mass \[m\], inside
    /// the wheelbase (default: L/2, the axles equally loaded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cg_to_front: Option<f64>,
    /// h — height of the sprung mass's centre of mass above the ground \[m\]. Assumption
    /// (default: 0.55).
    pub cg_height: f64,
    /// I_y — pitch inertia of the half car's sprung mass about its centre of mass \[kg·m²\]
    /// (default: M_s a b, a dynamic index of 1: the axles' bounce uncoupled).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_inertia: Option<f64>,
    /// Hold the pitch at zero (the body then only heaves; default: false).
    pub lock_pitch: bool,
    /// The front axle's own sections.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub front: AxleConfig,
    /// The rear axle's own sections.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub rear: AxleConfig,
}

impl Default for HalfCar {
    fn default() -> Self {
        Self {
            wheelbase: 2.7,
            cg_to_front: None,
            cg_height: 0.55,
            pitch_inertia: None,
            lock_pitch: false,
            front: AxleConfig::default(),
            rear: AxleConfig::default(),
        }
    }
}

impl VehicleConfig {
    /// The paper's quarter car (the default, not written into a resolved scenario).
    pub fn is_quarter(&self) -> bool {
        matches!(self, Self::Quarter)
    }

    /// Its `kind`, as a scenario names it.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Quarter => "quarter",
            Self::Half(_) => "half",
            Self::Full(_) => "full",
        }
    }

    /// Number of corners.
    pub fn corners(&self) -> usize {
        match self {
            Self::Quarter => 1,
            Self::Half(_) => 2,
            Self::Full(_) => 4,
        }
    }
}

impl HalfCar {
    /// a — front axle to the centre of mass \[m\] (its default filled in).
    pub fn a(&self) -> f64 {
        self.cg_to_front.unwrap_or(0.5 * self.wheelbase)
    }

    /// b = L − a — the centre of mass to the rear axle \[m\].
    pub fn b(&self) -> f64 {
        self.wheelbase - self.a()
    }

    /// The sprung mass each axle's corner carries, (front, rear) \[kg\], of a sprung mass
    /// `m_s` \[kg\]: `m_s b / L` and `m_s a / L` (each exactly `m_s / 2` with the centre of mass
    /// midway).
    pub fn shares(&self, m_s: f64) -> (f64, f64) {
        let l = self.wheelbase;
        (m_s * (self.b() / l), m_s * (self.a() / l))
    }

    /// The half car with its derived defaults filled in, for a sprung mass `m_s` \[kg\].
    pub(crate) fn resolved(&self, m_s: f64) -> Self {
        let (a, b) = (self.a(), self.b());
        Self { cg_to_front: Some(a), pitch_inertia: Some(self.pitch_inertia.unwrap_or(m_s * a * b)), ..self.clone() }
    }

    /// Validates: a geometry that can stand, errors named under `vehicle`.
    pub(crate) fn validate(&self) -> Result<()> {
        validate_pitch_plane(self.wheelbase, self.cg_to_front, self.cg_height, self.pitch_inertia)
    }
}

/// Checks a wheelbase, centre of mass and pitch inertia that can stand.
fn validate_pitch_plane(wheelbase: f64, cg_to_front: Option<f64>, cg_height: f64, pitch_inertia: Option<f64>) -> Result<()> {
    check("vehicle.wheelbase", wheelbase)?;
    check("vehicle.cg_height", cg_height)?;
    if let Some(a) = cg_to_front
        && !(a.is_finite() && a > 0.0 && a < wheelbase)
    {
        return Err(invalid(
            "vehicle.cg_to_front",
            a,
            format!("a distance inside the wheelbase, in (0, {wheelbase}) m: a centre of mass outside the axles cannot stand on them"),
        ));
    }
    if let Some(i) = pitch_inertia {
        check("vehicle.pitch_inertia", i)?;
    }
    Ok(())
}

/// Whether the right wheels run on their own track or on the left's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tracks {
    /// Independent left and right tracks of the same class (module docs).
    #[default]
    Independent,
    /// Both sides on the same track (no roll from the road).
    Same,
}

/// Who steers the full vehicle's front wheels.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Driver {
    /// Nobody: the open-loop angle `steer_deg` (module docs of [`crate::control::steer`]).
    #[default]
    None,
    /// A pure-pursuit driver that holds the path `path_radius` gives.
    Path,
}

/// The full vehicle's geometry, inertias, anti-roll bars, steering and corners (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FullCar {
    /// L — wheelbase \[m\]. Assumption (default: 2.7).
    pub wheelbase: f64,
    /// a — front axle to the sprung mass's centre of mass \[m\] (default: L/2).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cg_to_front: Option<f64>,
    /// h — height of the sprung mass's centre of mass \[m\]. Assumption (default: 0.55).
    pub cg_height: f64,
    /// t_f — front track \[m\]. Assumption (default: 1.55).
    pub track_front: f64,
    /// t_r — rear track \[m\]. Assumption (default: 1.55).
    pub track_rear: f64,
    /// I_y — pitch inertia of the sprung mass \[kg·m²\] (default: M_s a b).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_inertia: Option<f64>,
    /// I_x — roll inertia of the sprung mass \[kg·m²\] (default: M_s (0.4 t̄)², t̄ the mean
    /// track: a roll radius of gyration of 0.4 of the track).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roll_inertia: Option<f64>,
    /// I_z — yaw inertia of the whole vehicle about its centre of mass \[kg·m²\] (default:
    /// the sprung mass's M_s a b and the unsprung masses at their wheels, moved to the vehicle's
    /// centre of mass).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_inertia: Option<f64>,
    /// K_φ,f — the front anti-roll bar's roll stiffness \[N·m/rad\]. Assumption (default:
    /// 40 000; with the rear's, a roll gradient of about 5 °/g over the paper's soft springs).
    pub anti_roll_front: f64,
    /// K_φ,r — the rear anti-roll bar's roll stiffness \[N·m/rad\]. Assumption (default:
    /// 20 000).
    pub anti_roll_rear: f64,
    /// Hold the pitch at zero (default: false).
    pub lock_pitch: bool,
    /// Hold the roll at zero (default: false).
    pub lock_roll: bool,
    /// The right wheels' road (default: independent).
    pub roads: Tracks,
    /// δ — the front wheels' steering angle after the ramp, left positive \[deg\] (default: 0).
    pub steer_deg: f64,
    /// When the steering ramp starts, from the window's start \[s\] (default: 0).
    pub steer_start: f64,
    /// How long the ramp from 0 to `steer_deg` takes \[s\] (default: 0, a step).
    pub steer_ramp: f64,
    /// Who steers (default: none, the open-loop angle).
    pub driver: Driver,
    /// The driver's path: 0 the start's heading, a straight line; otherwise the radius of the
    /// circle through the start, tangent to its heading \[m\] (a left turn positive).
    pub path_radius: f64,
    /// T_p — the driver's look-ahead time \[s\] (the look-ahead distance v T_p, at least 2 m).
    /// Assumption (default: 1).
    pub driver_lookahead: f64,
    /// The left wheels' road surface (default: the scenario's `road.surface`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub left_surface: Option<String>,
    /// The right wheels' road surface (default: the scenario's `road.surface`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub right_surface: Option<String>,
    /// The front axle's own sections.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub front: AxleConfig,
    /// The rear axle's own sections.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub rear: AxleConfig,
    /// The front left corner's own sections, over the front axle's.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub front_left: AxleConfig,
    /// The front right corner's.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub front_right: AxleConfig,
    /// The rear left corner's.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub rear_left: AxleConfig,
    /// The rear right corner's.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub rear_right: AxleConfig,
}

impl Default for FullCar {
    fn default() -> Self {
        Self {
            wheelbase: 2.7,
            cg_to_front: None,
            cg_height: 0.55,
            track_front: 1.55,
            track_rear: 1.55,
            pitch_inertia: None,
            roll_inertia: None,
            yaw_inertia: None,
            anti_roll_front: 40_000.0,
            anti_roll_rear: 20_000.0,
            lock_pitch: false,
            lock_roll: false,
            roads: Tracks::Independent,
            steer_deg: 0.0,
            steer_start: 0.0,
            steer_ramp: 0.0,
            driver: Driver::None,
            path_radius: 0.0,
            driver_lookahead: 1.0,
            left_surface: None,
            right_surface: None,
            front: AxleConfig::default(),
            rear: AxleConfig::default(),
            front_left: AxleConfig::default(),
            front_right: AxleConfig::default(),
            rear_left: AxleConfig::default(),
            rear_right: AxleConfig::default(),
        }
    }
}

/// The full vehicle's corners in their order: (name, axle, side, front).
pub const FULL_CORNERS: [(&str, &str, &str, bool); 4] = [
    ("front_left", "front", "left", true),
    ("front_right", "front", "right", true),
    ("rear_left", "rear", "left", false),
    ("rear_right", "rear", "right", false),
];

impl FullCar {
    /// a — front axle to the centre of mass \[m\].
    pub fn a(&self) -> f64 {
        self.cg_to_front.unwrap_or(0.5 * self.wheelbase)
    }

    /// b = L − a \[m\].
    pub fn b(&self) -> f64 {
        self.wheelbase - self.a()
    }

    /// Corner `c`'s wheel centre relative to the centre of mass: (x_c, y_c) \[m\], forward and
    /// to the left.
    pub fn place(&self, c: usize) -> (f64, f64) {
        let (_, _, side, front) = FULL_CORNERS[c];
        let (x, t) = if front { (self.a(), self.track_front) } else { (-self.b(), self.track_rear) };
        (x, if side == "left" { 0.5 * t } else { -0.5 * t })
    }

    /// The front wheels' steering: the open-loop angle, or the driver aiming the rear axle,
    /// `to_rear` \[m\] behind the vehicle's centre of mass.
    pub fn steering(&self, to_rear: f64) -> crate::control::Steering {
        use crate::control::{OpenLoopSteer, Path, PathDriver, Steering};
        match self.driver {
            Driver::None => Steering::OpenLoop(OpenLoopSteer {
                angle: crate::units::deg_to_rad(self.steer_deg),
                start: self.steer_start,
                ramp: self.steer_ramp,
            }),
            Driver::Path => Steering::Driver(PathDriver {
                path: if self.path_radius == 0.0 { Path::Line } else { Path::Circle(self.path_radius) },
                wheelbase: self.wheelbase,
                to_rear,
                lookahead_time: self.driver_lookahead,
                lookahead_min: 2.0,
                max_angle: crate::units::deg_to_rad(crate::control::steer::MAX_STEER_DEG),
            }),
        }
    }

    /// The full vehicle with its derived defaults filled in, for a sprung mass `m_s` \[kg\] over
    /// corners whose unsprung masses are `unsprung` \[kg\] (in the corners' order).
    pub(crate) fn resolved(&self, m_s: f64, unsprung: [f64; 4]) -> Self {
        let (a, b) = (self.a(), self.b());
        let t = 0.5 * (self.track_front + self.track_rear);
        // The vehicle's centre of mass from the sprung mass's, and the yaw inertia about it: the
        // sprung mass's M_s a b and each unsprung mass at its wheel, by parallel axes.
        let total = m_s + unsprung.iter().sum::<f64>();
        let places: Vec<(f64, f64)> = (0..4).map(|c| self.place(c)).collect();
        let (gx, gy) = places.iter().zip(&unsprung).fold((0.0, 0.0), |(x, y), (p, m)| (x + m * p.0, y + m * p.1));
        let (gx, gy) = (gx / total, gy / total);
        let wheels: f64 = places.iter().zip(&unsprung).map(|(p, m)| m * ((p.0 - gx).powi(2) + (p.1 - gy).powi(2))).sum();
        let yaw = m_s * a * b + m_s * (gx * gx + gy * gy) + wheels;
        Self {
            cg_to_front: Some(a),
            pitch_inertia: Some(self.pitch_inertia.unwrap_or(m_s * a * b)),
            roll_inertia: Some(self.roll_inertia.unwrap_or(m_s * (0.4 * t).powi(2))),
            yaw_inertia: Some(self.yaw_inertia.unwrap_or(yaw)),
            ..self.clone()
        }
    }

    /// Validates: a geometry that can stand, errors named under `vehicle`.
    pub(crate) fn validate(&self) -> Result<()> {
        validate_pitch_plane(self.wheelbase, self.cg_to_front, self.cg_height, self.pitch_inertia)?;
        for (key, value) in [
            ("track_front", Some(self.track_front)),
            ("track_rear", Some(self.track_rear)),
            ("roll_inertia", self.roll_inertia),
            ("yaw_inertia", self.yaw_inertia),
            ("anti_roll_front", Some(self.anti_roll_front)),
            ("anti_roll_rear", Some(self.anti_roll_rear)),
            ("steer_deg", Some(self.steer_deg)),
            ("steer_start", Some(self.steer_start)),
            ("steer_ramp", Some(self.steer_ramp)),
        ] {
            if let Some(value) = value {
                check(&format!("vehicle.{key}"), value)?;
            }
        }
        check("vehicle.driver_lookahead", self.driver_lookahead)?;
        if !self.path_radius.is_finite() || (self.path_radius != 0.0 && self.path_radius.abs() < 2.0 * self.wheelbase) {
            return Err(invalid(
                "vehicle.path_radius",
                self.path_radius,
                format!("0 (a straight line) or a radius of at least 2 L = {} m either way", 2.0 * self.wheelbase),
            ));
        }
        if self.driver == Driver::Path && self.steer_deg != 0.0 {
            return Err(invalid(
                "vehicle.steer_deg",
                self.steer_deg,
                "0 with vehicle.driver = \"path\": the driver steers (or set vehicle.driver = \"none\" for the open-loop angle)",
            ));
        }
        Ok(())
    }
}

impl Scenario {
    /// The quarter car of one of a vehicle's corners: the scenario with the `layers`' own
    /// sections laid in order (each named `vehicle.<name>` in its errors), the road surface
    /// `surface` of its side (its value and its key), its share `m_b` \[kg\] of a sprung mass of
    /// `n` quarter_car.m_b, and the road seed `seed`.
    fn resolve_axle(
        &self,
        layers: &[(&AxleConfig, &str)],
        surface: Option<(&str, &str)>,
        m_b: f64,
        n: u32,
        seed: u64,
    ) -> Result<ResolvedScenario> {
        let mut q = self.clone();
        q.vehicle = VehicleConfig::Quarter;
        q.seed = seed;
        // Each section an own layer gave, with the layer that gave it last.
        let mut sections: Vec<(&str, &str)> = Vec::new();
        fn gave<'a>(sections: &mut Vec<(&'a str, &'a str)>, section: &'a str, name: &'a str) {
            sections.retain(|(s, _)| *s != section);
            sections.push((section, name));
        }
        for &(own, name) in layers {
            if let Some(car) = own.quarter_car {
                if car.m_b != self.quarter_car.m_b {
                    return Err(invalid(
                        &format!("vehicle.{name}.quarter_car.m_b"),
                        car.m_b,
                        format!(
                            "quarter_car.m_b = {} kg or unset: the vehicle's sprung mass is {n} quarter_car.m_b, shared between the axles by vehicle.cg_to_front",
                            self.quarter_car.m_b
                        ),
                    ));
                }
                q.quarter_car = car;
                gave(&mut sections, "quarter_car.", name);
            }
            if let Some(suspension) = own.suspension {
                q.suspension = suspension;
                gave(&mut sections, "suspension.", name);
            }
            if let Some(brake) = own.brake {
                q.brake = brake;
                gave(&mut sections, "brake.", name);
            }
            if let Some(motor) = own.motor {
                q.motor.eccentricity = motor.eccentricity;
                gave(&mut sections, "motor.eccentricity.", name);
            }
            if let Some(tire) = &own.tire {
                q.tire = tire.clone();
                gave(&mut sections, "tire.", name);
            }
        }
        let side_key = surface.map(|(value, key)| {
            q.road.surface = value.to_string();
            q.road.friction = None;
            key
        });
        q.quarter_car.m_b = m_b;
        q.resolve_corner().map_err(|e| match e {
            crate::Error::InvalidParameter { name: field, value, unit, expected } => {
                let name = match sections.iter().find(|(p, _)| field.starts_with(p)) {
                    Some((_, layer)) => format!("vehicle.{layer}.{field}"),
                    None if field == "road.surface" && side_key.is_some() => format!("vehicle.{}", side_key.expect("checked")),
                    None => field,
                };
                crate::Error::InvalidParameter { name, value, unit, expected }
            }
            e => e,
        })
    }

    /// The half car (`vehicle.kind = "half"`): its geometry checked and its defaults filled in,
    /// and each axle resolved as the quarter car of its corner, with its share of the sprung
    /// mass (module `vehicle`).
    pub(super) fn resolve_half(&self, half: &HalfCar) -> Result<ResolvedScenario> {
        half.validate()?;
        let m_s = 2.0 * self.quarter_car.m_b;
        let (front, rear) = half.shares(m_s);
        let axles = vec![
            self.resolve_axle(&[(&half.front, "front")], None, front, 2, self.seed)?,
            self.resolve_axle(&[(&half.rear, "rear")], None, rear, 2, self.seed)?,
        ];
        let mut whole = self.resolve_axle(&[], None, self.quarter_car.m_b, 2, self.seed)?;
        whole.scenario.vehicle = VehicleConfig::Half(half.resolved(m_s));
        whole.axles = axles;
        Ok(whole)
    }

    /// The full vehicle (`vehicle.kind = "full"`): its geometry checked and its defaults
    /// filled in, and each corner resolved as its quarter car, with its share of the sprung
    /// mass (module `vehicle`).
    pub(super) fn resolve_full(&self, full: &FullCar) -> Result<ResolvedScenario> {
        full.validate()?;
        let m_s = 4.0 * self.quarter_car.m_b;
        let l = full.wheelbase;
        let mut corners = Vec::with_capacity(4);
        for (name, axle, side, front) in FULL_CORNERS {
            let (own_axle, share) =
                if front { (&full.front, 0.5 * m_s * (full.b() / l)) } else { (&full.rear, 0.5 * m_s * (full.a() / l)) };
            let own = match name {
                "front_left" => &full.front_left,
                "front_right" => &full.front_right,
                "rear_left" => &full.rear_left,
                _ => &full.rear_right,
            };
            let (surface, key) = if side == "left" { (&full.left_surface, "left_surface") } else { (&full.right_surface, "right_surface") };
            let seed = match (side, full.roads) {
                ("right", Tracks::Independent) => self.seed ^ RIGHT_TRACK_SEED,
                _ => self.seed,
            };
            let corner = self.resolve_axle(&[(own_axle, axle), (own, name)], surface.as_deref().map(|s| (s, key)), share, 4, seed)?;
            if corner.scenario.tire.relaxation.kind != Default::default() {
                return Err(invalid(
                    "tire.relaxation.kind",
                    format!("\"{}\" at the {} corner", corner.scenario.tire.relaxation.kind.as_str(), name.replace('_', " ")),
                    "\"off\" on the full vehicle: its tyres relax the lateral slip only (tire.relaxation.lateral_length, docs/MODEL.md §16)",
                ));
            }
            corners.push(corner);
        }
        let unsprung: [f64; 4] = std::array::from_fn(|c| corners[c].suspension().unsprung_masses().iter().sum());
        let mut whole = self.resolve_axle(&[], None, self.quarter_car.m_b, 4, self.seed)?;
        whole.scenario.vehicle = VehicleConfig::Full(full.resolved(m_s, unsprung));
        whole.axles = corners;
        Ok(whole)
    }
}
