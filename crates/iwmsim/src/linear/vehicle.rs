//! The linear analysis of a half car or a full vehicle: its vertical structure linearised
//! ([`VehicleLinearModel`]: the body's heave, pitch and roll over every corner's bodies, the
//! anti-roll bars between them), each corner's machine entering, if asked, as its own averaged
//! UEMF stiffness across its bearing; and its modes, each named by what moves most.
//!
//! # Names of the modes
//!
//! A mode's kinetic-energy distribution `m_i |φ_i|²` over the coordinates names it: a body
//! coordinate that holds the largest share gives `bounce`, `pitch` or `roll`. Otherwise the
//! corners hold it, and the corner with the largest share decides what kind of motion it is:
//! `bearing` where its stator and rotor move against each other (their difference larger than
//! either), else `absorber` where a DVAS corner's stator and rotor hold more of its energy than
//! its knuckle, else `wheel hop`. The label adds the corners that hold at least a tenth of that
//! corner's share (`front axle`, `all corners`, or their names) and how they move against each
//! other: the sign of each one's amplitude of that kind against the first's (`in phase`,
//! `opposed`, and for four corners `front against rear`, `left against right`, `diagonal`). So
//! `wheel hop, front axle, opposed` is the front axle's tramp.

use iwmsim_core::plant::{VehicleLinearModel, corner_names};
use iwmsim_core::suspension::Structure;
use iwmsim_core::units::kmh_to_ms;
use iwmsim_core::{FloquetChopping, ResolvedScenario, corner_suffixes};
use nalgebra::Complex;

use super::{Mode, modes_of, system_matrix_of};
use crate::error::{Error, Result};

/// One corner of a [`LinearisedVehicle`].
#[derive(Debug, Clone, PartialEq)]
pub struct LinearisedCorner {
    /// Its name (`front left`, …; `front`, `rear` for a half car).
    pub name: &'static str,
    /// Its structure's name (`traditional` or `dvas`).
    pub structure: &'static str,
    /// k_e — its machine's averaged UEMF stiffness in the model \[N/m\] (0 without).
    pub uemf_stiffness: f64,
    /// Its bearing stiffness k_sa or k_b \[N/m\].
    pub bearing_stiffness: f64,
    /// Where on its road it stands when the vehicle starts \[m\]: the front axle's corners a
    /// wheelbase ahead of the rear's.
    pub road_ahead: f64,
    /// Whether it runs on the left track (a half car's both corners; a full vehicle's left
    /// ones).
    pub left: bool,
}

/// A half car's or a full vehicle's vertical structure, linearised (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearisedVehicle {
    /// The vehicle's name (`half car` or `full vehicle`).
    pub kind: &'static str,
    /// The linear model.
    pub model: VehicleLinearModel,
    /// Its corners, in the plant's order.
    pub corners: Vec<LinearisedCorner>,
}

/// The vertical structure of `resolved`'s half car or full vehicle, linearised with every tire
/// on the ground, and with each corner's averaged UEMF stiffness at `uemf_speed_kmh` if given
/// (the mean k_e of its machine's chopping steady state over a rotor pole pitch, as for the
/// quarter car).
pub fn linearise_vehicle(resolved: &ResolvedScenario, uemf_speed_kmh: Option<f64>) -> Result<LinearisedVehicle> {
    if resolved.vehicle.is_quarter() {
        return Err(Error::Input("a vehicle's linear model needs vehicle.kind = \"half\" or \"full\"".into()));
    }
    let mut sc = resolved.scenario().clone();
    if let Some(v) = uemf_speed_kmh {
        if !(v.is_finite() && (1.0..=300.0).contains(&v)) {
            return Err(Error::Input(format!("invalid --speed-kmh {v}: expected a speed in [1, 300] km/h")));
        }
        if !resolved.motor.enabled {
            return Err(Error::Input("the UEMF stiffness needs the motor: the scenario has motor.enabled = false".into()));
        }
        sc.motor.allow_unstable = true; // the linearisation is wanted even where a run would be refused
    }
    let sim = sc.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    let n = sim.corners().len();
    let (names, suffixes) = (corner_names(n), corner_suffixes(n));
    let mut models = Vec::with_capacity(n);
    let mut corners = Vec::with_capacity(n);
    for (c, corner) in sim.corners().iter().enumerate() {
        let suspension = corner.suspension();
        let k_b = suspension.bearing_stiffness();
        let k_e = match uemf_speed_kmh {
            Some(v) => {
                let f = sim.floquet_of(c, kmh_to_ms(v), FloquetChopping::Braking).ok_or_else(|| {
                    Error::Input(format!("the {} corner has no current chopper to linearise (an SRM is needed)", names[c]))
                })?;
                f.mean_stiffness_ratio * k_b
            }
            None => 0.0,
        };
        let lm = suspension.linear_model();
        models.push(if k_e != 0.0 { lm.with_uemf_stiffness(k_e) } else { lm });
        corners.push(LinearisedCorner {
            name: names[c],
            structure: match suspension.structure() {
                Structure::Traditional => "traditional",
                Structure::Dvas => "dvas",
            },
            uemf_stiffness: k_e,
            bearing_stiffness: k_b,
            road_ahead: corner.road_position(0.0),
            left: n == 2 || c % 2 == 0,
        });
    }
    let model = VehicleLinearModel::new(sim.body(), &models, suffixes);
    let kind = if n == 2 { "half car" } else { "full vehicle" };
    Ok(LinearisedVehicle { kind, model, corners })
}

/// The damped modes of a vehicle's linear model, by ascending natural frequency, each named by
/// what moves most (module docs).
pub fn vehicle_modes(v: &LinearisedVehicle) -> Vec<Mode> {
    let lm = &v.model;
    let mut modes = modes_of(&lm.dofs, system_matrix_of(&lm.m, |i, j| lm.c[i][j], |i, j| lm.k[i][j]));
    for mode in &mut modes {
        mode.label = label(v, mode);
    }
    modes
}

/// The name of `mode` of `v` (module docs).
fn label(v: &LinearisedVehicle, mode: &Mode) -> String {
    let lm = &v.model;
    let x: Vec<Complex<f64>> = mode.components.iter().map(|(re, im)| Complex::new(*re, *im)).collect();
    let energy: Vec<f64> = x.iter().zip(&lm.m).map(|(x, m)| m * x.norm_sqr()).collect();
    let top = (0..energy.len()).max_by(|&i, &j| energy[i].total_cmp(&energy[j])).unwrap_or(0);
    if top < lm.body_dofs {
        return match lm.dofs[top] {
            "z_b" => "bounce",
            "pitch" => "pitch",
            _ => "roll",
        }
        .into();
    }
    let share: Vec<f64> = lm.corners.iter().map(|c| c.bodies.iter().map(|b| energy[*b]).sum()).collect();
    let first = (0..share.len()).max_by(|&i, &j| share[i].total_cmp(&share[j])).unwrap_or(0);
    let c = &lm.corners[first];
    type Measure = fn(&[Complex<f64>], &iwmsim_core::plant::LinearCorner) -> Complex<f64>;
    let (stator, rotor) = (x[c.stator], x[c.rotor]);
    let (kind, measure): (&str, Measure) = if (stator - rotor).norm() > stator.norm().max(rotor.norm()) {
        ("bearing", |x, c| x[c.stator] - x[c.rotor])
    } else if c.rotor != c.tire && energy[c.tire] < energy[c.stator] + energy[c.rotor] {
        ("absorber", |x, c| x[c.stator])
    } else {
        ("wheel hop", |x, c| x[c.tire])
    };
    let which: Vec<usize> = (0..share.len()).filter(|&k| share[k] >= 0.1 * share[first]).collect();
    let names: Vec<&str> = which.iter().map(|&k| v.corners[k].name).collect();
    let place = match (lm.corners.len(), &which[..]) {
        (2, [_, _]) => "both axles".to_string(),
        (4, [_, _, _, _]) => "all corners".to_string(),
        (4, [0, 1]) => "front axle".to_string(),
        (4, [2, 3]) => "rear axle".to_string(),
        _ => names.join(", "),
    };
    // How the corners move against each other: the sign of each one's measure against the first's.
    let reference = measure(&x, &lm.corners[which[0]]);
    let sign: Vec<bool> = which.iter().map(|&k| (measure(&x, &lm.corners[k]) / reference).re > 0.0).collect();
    let phase = match (which.len(), &sign[..]) {
        (1, _) => "",
        (_, s) if s.iter().all(|x| *x) => ", in phase",
        (2, _) => ", opposed",
        (4, [_, fr, rl, rr]) if *fr && !rl && !rr => ", front against rear",
        (4, [_, fr, rl, rr]) if !fr && *rl && !rr => ", left against right",
        (4, [_, fr, rl, rr]) if !fr && !rl && *rr => ", diagonal",
        _ => "",
    };
    format!("{kind}, {place}{phase}")
}
