//! The vehicle's linear vertical model ([`VehicleLinearModel`]) against the plant it
//! linearises: its stiffness and damping matrices are the plant's derivative, taken numerically
//! coordinate by coordinate, for a half car and a full vehicle with a structure per axle,
//! unequal tracks and anti-roll bars.

use iwmsim_core::plant::{Inputs, Plant, PlantState, VehicleLinearModel};
use iwmsim_core::road::ProfileSpec;
use iwmsim_core::suspension::Structure;
use iwmsim_core::*;

/// The plant state `s0` moved by `h` along coordinate `j` of `lm` (a position when `velocity`
/// is false, its rate otherwise).
fn perturbed<const N: usize>(lm: &VehicleLinearModel, s0: &PlantState<N>, j: usize, h: f64, velocity: bool) -> PlantState<N> {
    let mut s = *s0;
    let body: [(&mut f64, &mut f64); 3] =
        [(&mut s.body.z, &mut s.body.vz), (&mut s.body.theta, &mut s.body.q), (&mut s.body.phi, &mut s.body.p)];
    let names = ["z_b", "pitch", "roll"];
    if j < lm.body_dofs {
        let k = names.iter().position(|n| *n == lm.dofs[j]).unwrap();
        let (x, v) = body.into_iter().nth(k).unwrap();
        *if velocity { v } else { x } += h;
        return s;
    }
    let (c, corner) = lm.corners.iter().enumerate().find(|(_, c)| c.bodies.contains(&j)).unwrap();
    let i = corner.bodies.iter().position(|b| *b == j).unwrap();
    s.corners[c].vertical[i + if velocity { corner.bodies.len() } else { 0 }] += h;
    s
}

/// The accelerations of `lm`'s coordinates in the plant's rates `ds`.
fn accelerations<const N: usize>(lm: &VehicleLinearModel, ds: &PlantState<N>) -> Vec<f64> {
    let mut a: Vec<f64> = lm.dofs[..lm.body_dofs]
        .iter()
        .map(|d| match *d {
            "z_b" => ds.body.vz,
            "pitch" => ds.body.q,
            _ => ds.body.p,
        })
        .collect();
    for (c, corner) in lm.corners.iter().enumerate() {
        let n = corner.bodies.len();
        a.extend((0..n).map(|i| ds.corners[c].vertical[n + i]));
    }
    a
}

/// `M⁻¹ K` and `M⁻¹ C` of `lm` against the plant's −∂q̈/∂q and −∂q̈/∂q̇ by central differences
/// (the plant is linear there, so the differences are exact to rounding): every entry within
/// 1e-6 of its column's largest.
// A matrix's columns against the plant's: index loops say it plainest.
#[allow(clippy::needless_range_loop)]
fn check<const N: usize>(sim: &Simulation, what: &str) {
    let corners: [_; N] = std::array::from_fn(|c| sim.corners()[c].clone());
    let mut plant = Plant::new(sim.body().clone(), corners);
    let models: Vec<_> = plant.corners().iter().map(|c| c.suspension().linear_model()).collect();
    let lm = VehicleLinearModel::new(plant.body(), &models, corner_suffixes(N));
    let s0: PlantState<N> = plant.initial_state(20.0);
    let u = [Inputs { hold_speed: true, ..Inputs::default() }; N];
    let accel = |s: &PlantState<N>| {
        let mut ds = PlantState::default();
        plant.derivative(s, &u, &mut ds);
        accelerations(&lm, &ds)
    };
    for (matrix, velocity, h) in [(&lm.k, false, 1e-6), (&lm.c, true, 1e-5)] {
        for j in 0..lm.len() {
            let (up, down) = (accel(&perturbed(&lm, &s0, j, h, velocity)), accel(&perturbed(&lm, &s0, j, -h, velocity)));
            let plant_col: Vec<f64> = (0..lm.len()).map(|i| -(up[i] - down[i]) / (2.0 * h)).collect();
            let model_col: Vec<f64> = (0..lm.len()).map(|i| matrix[i][j] / lm.m[i]).collect();
            let scale = model_col.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(scale > 0.0, "{what}: column {} is empty", lm.dofs[j]);
            for i in 0..lm.len() {
                assert!(
                    (plant_col[i] - model_col[i]).abs() < 1e-6 * scale,
                    "{what} {} ({}, {}): plant {} vs model {}",
                    if velocity { "C" } else { "K" },
                    lm.dofs[i],
                    lm.dofs[j],
                    plant_col[i],
                    model_col[i]
                );
            }
        }
    }
    for i in 0..lm.len() {
        for j in 0..lm.len() {
            assert_eq!((lm.k[i][j], lm.c[i][j]), (lm.k[j][i], lm.c[j][i]), "{what}: K and C symmetric");
        }
    }
    plant.ensure_roads(1.0);
}

fn flat() -> Scenario {
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Flat;
    s.motor.enabled = false;
    s
}

#[test]
fn the_half_cars_linear_model_is_its_plants_derivative() {
    let mut s = flat();
    let mut h = HalfCar { cg_to_front: Some(1.1), ..HalfCar::default() };
    h.rear.suspension = Some(SuspensionConfig { structure: Structure::Dvas, ..s.suspension });
    s.vehicle = VehicleConfig::Half(h);
    let sim = s.build().unwrap();
    check::<2>(&sim, "half car");
}

#[test]
fn the_full_vehicles_linear_model_is_its_plants_derivative() {
    let mut s = flat();
    let mut f = FullCar { cg_to_front: Some(1.15), track_front: 1.60, track_rear: 1.50, ..FullCar::default() };
    f.front.suspension = Some(SuspensionConfig { structure: Structure::Dvas, ..s.suspension });
    let mut stiff = s.quarter_car;
    stiff.k_s *= 1.3;
    f.rear_right.quarter_car = Some(stiff);
    s.vehicle = VehicleConfig::Full(f);
    let sim = s.build().unwrap();
    check::<4>(&sim, "full vehicle");
    // Locked pitch and roll leave the heave and the corners.
    if let VehicleConfig::Full(f) = &mut s.vehicle {
        f.lock_pitch = true;
        f.lock_roll = true;
    }
    let sim = s.build().unwrap();
    let models: Vec<_> = sim.corners().iter().map(|c| c.suspension().linear_model()).collect();
    let lm = VehicleLinearModel::new(sim.body(), &models, corner_suffixes(4));
    assert_eq!((lm.body_dofs, &lm.dofs[..2]), (1, &["z_b", "z_s1_fl"][..]));
    check::<4>(&sim, "full vehicle, pitch and roll locked");
}
