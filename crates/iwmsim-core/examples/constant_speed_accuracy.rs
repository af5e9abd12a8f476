//! Accuracy study of the constant-speed engine's multirate current update against RK4, the
//! reference (docs/MODEL.md §8, "The constant-speed engine"): the engine behind the Fig. 5 map
//! and the Floquet analysis, at the same 10 µs step, with the chopper sampling every step.
//!
//! 1. The Fig. 5 map (θ_on 22–34°, θ_off 52–60° at 1°, 117 cells) at 10, 40 and 80 km/h: the
//!    mean braking torque, its standard deviation and the peak phase current of each cell against
//!    the reference, with the window's criterion: within max(10⁻⁴ |reference|, 2 × floor), the
//!    floor being the reference's own change when the current limit moves by ±10⁻⁵ A. A cell
//!    beyond it is printed with the reference's change for ±10⁻⁴ A beside it and its ratio to
//!    the documented exception's tolerance, max(10⁻⁴ |reference|, 2 × that change).
//! 2. The Floquet scan of both structures over 5–220 km/h every 0.5 km/h, and of the traditional
//!    structure with the undamped bearing and the paper's Eq. (14) strength (k_u = 1, c_sa = 0),
//!    whose bands are wide: the largest relative difference of the multiplier ρ and of the mean
//!    and peak stiffness ratios, and the speeds whose stability (the sign of ln ρ) differs.
//!
//! Run: `cargo run --release -p iwmsim-core --example constant_speed_accuracy`

use iwmsim_core::analysis::{TorqueStats, constant_speed_torque};
use iwmsim_core::motor::srm::{ChoppingParams, Srm};
use iwmsim_core::suspension::Structure;
use iwmsim_core::{Integrator, Scenario};

/// One statistic's difference in units of its tolerance, and the floor it was judged with.
fn ratio(m: f64, r: f64, floor: f64) -> f64 {
    (m - r).abs() / (1e-4 * r.abs()).max(2.0 * floor)
}

/// The reference's largest change of (mean, std, peak current) when the current limit moves by
/// ±`delta` \[A\].
fn floor(srm: &Srm, c: &ChoppingParams, omega: f64, r: &TorqueStats, delta: f64) -> [f64; 3] {
    let mut f = [0.0f64; 3];
    for d in [-delta, delta] {
        let cd = ChoppingParams { current_limit: c.current_limit + d, ..*c };
        let x = constant_speed_torque(srm, &cd, omega, 1e-5, 2, 4, Integrator::Reference);
        for (fi, (a, b)) in f.iter_mut().zip([(x.mean, r.mean), (x.std, r.std), (x.peak_current, r.peak_current)]) {
            *fi = fi.max((a - b).abs());
        }
    }
    f
}

fn fig5(speed_kmh: f64) {
    let s = Scenario::default();
    let srm = Srm::new(&s.motor.srm, Default::default(), s.motor.longitudinal_uemf);
    let omega = speed_kmh / 3.6 / s.quarter_car.r_e;
    let mut worst = [0.0f64; 3];
    let mut beyond = 0;
    for on in 22..=34 {
        for off in 52..=60 {
            let c = ChoppingParams { theta_on_deg: Some(on.into()), theta_off_deg: Some(off.into()), ..s.motor.control };
            let r = constant_speed_torque(&srm, &c, omega, 1e-5, 2, 4, Integrator::Reference);
            let m = constant_speed_torque(&srm, &c, omega, 1e-5, 2, 4, Integrator::Multirate);
            let f = floor(&srm, &c, omega, &r, 1e-5);
            let q = [ratio(m.mean, r.mean, f[0]), ratio(m.std, r.std, f[1]), ratio(m.peak_current, r.peak_current, f[2])];
            for (w, qi) in worst.iter_mut().zip(q) {
                *w = w.max(qi);
            }
            if q.iter().any(|&qi| qi > 1.0) {
                beyond += 1;
                let f4 = floor(&srm, &c, omega, &r, 1e-4);
                println!(
                    "  {on}°/{off}°: |difference| mean {:.2e} std {:.2e} peak current {:.2e}; ±1e-4 A change {:.2e} {:.2e} {:.2e}; ratios to the exception's tolerance (twice that change) {:.2} {:.2} {:.2}",
                    (m.mean - r.mean).abs(),
                    (m.std - r.std).abs(),
                    (m.peak_current - r.peak_current).abs(),
                    f4[0],
                    f4[1],
                    f4[2],
                    ratio(m.mean, r.mean, f4[0]),
                    ratio(m.std, r.std, f4[1]),
                    ratio(m.peak_current, r.peak_current, f4[2]),
                );
            }
        }
    }
    println!(
        "Fig. 5 at {speed_kmh} km/h: worst ratio to the tolerance: mean {:.2}, std {:.2}, peak current {:.2}; {beyond} of 117 cells beyond it",
        worst[0], worst[1], worst[2]
    );
}

fn floquet(label: &str, scenario: impl Fn() -> Scenario) {
    let sim = |integrator: Integrator| {
        let mut s = scenario();
        s.simulation.integrator = integrator;
        s.build().unwrap()
    };
    let (reference, multirate) = (sim(Integrator::Reference), sim(Integrator::Multirate));
    let (mut rho, mut mean, mut peak) = ((0.0f64, 0.0), (0.0f64, 0.0), (0.0f64, 0.0));
    let mut flipped = Vec::new();
    let mut unstable = 0;
    for step in 0..=430 {
        let kmh = 5.0 + 0.5 * f64::from(step);
        let (r, m) = (reference.floquet(kmh / 3.6).unwrap(), multirate.floquet(kmh / 3.6).unwrap());
        let rel = |a: f64, b: f64| if a == b { 0.0 } else { (a - b).abs() / b.abs() };
        for (w, d) in [
            (&mut rho, rel(m.multiplier, r.multiplier)),
            (&mut mean, rel(m.mean_stiffness_ratio, r.mean_stiffness_ratio)),
            (&mut peak, rel(m.peak_stiffness_ratio, r.peak_stiffness_ratio)),
        ] {
            if d > w.0 {
                *w = (d, kmh);
            }
        }
        unstable += usize::from(r.growth_rate > 0.0);
        if (r.growth_rate > 0.0) != (m.growth_rate > 0.0) {
            flipped.push(kmh);
        }
    }
    println!(
        "Floquet, {label}: largest relative difference: ρ {:.1e} ({} km/h), mean stiffness {:.1e} ({} km/h), peak stiffness {:.1e} ({} km/h); {unstable} of 431 speeds unstable in the reference, stability differs at {flipped:?}",
        rho.0, rho.1, mean.0, mean.1, peak.0, peak.1
    );
}

fn main() {
    for speed_kmh in [10.0, 40.0, 80.0] {
        fig5(speed_kmh);
    }
    for structure in [Structure::Traditional, Structure::Dvas] {
        floquet(&format!("{structure:?}"), || {
            let mut s = Scenario::default();
            s.suspension.structure = structure;
            s
        });
    }
    floquet("Traditional, k_u = 1, c_sa = 0", || {
        let mut s = Scenario::default();
        s.suspension.traditional.c_sa = 0.0;
        s.motor.srm.uemf_scale = 1.0;
        s
    });
}
