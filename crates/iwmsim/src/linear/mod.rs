//! Linear analysis of the vertical structure (`iwmsim modes`, `iwmsim frf`): damped modes and
//! mode shapes, frequency responses from the road and from the stator–rotor force, and the
//! stationary ride RMS on an ISO 8608 road by the band integral of |H|²·PSD.
//!
//! # The linear system
//!
//! With the tire on the ground the structures of paper Eq. (1) and Eq. (3) are linear
//! ([`LinearModel`]: `M ẍ + C ẋ + K x = e_t (k_t z_r + c_t ż_r) + b F_sr`). The motor's
//! unbalanced pull enters, linearised about a centred rotor, as `F_sr = −k_e ε_y`: a negative
//! stiffness `k_e` across the bearing. `k_e` is the mean over one rotor pole pitch of the
//! chopping steady state's `k_e(t)` at the chosen speed, the same samples the Floquet analysis
//! uses (`iwmsim stability`); the mean is the averaged (time-invariant) part of that periodic
//! system, so a mode computed with it is the averaged bearing mode, while the parametric bands
//! need the Floquet analysis.
//!
//! # Modes
//!
//! The eigenvalues λ of the first-order system matrix `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` (2n × 2n),
//! one of each complex-conjugate pair: the natural frequency `|λ|/2π`, the damped frequency
//! `|Im λ|/2π` and the damping ratio `ζ = −Re λ / |λ|` (1 for an overdamped real root, negative
//! for an unstable one). The shape is the displacement part of the eigenvector (by inverse
//! iteration), scaled so that its largest component is 1; `shape` is the real part after that
//! scaling and `phase_deg` each component's phase (0 or 180° for a real, undamped shape).
//!
//! # Frequency responses and the ride RMS
//!
//! At angular frequency ω the response is `X = (K − ω² M + jω C)⁻¹ F`: for a unit road height
//! `F = e_t (k_t + jω c_t)`, for a unit stator–rotor force `F = e_rotor − e_stator`. The outputs
//! are SMA = −ω² X_0, RS = X_0 − X_rattle, TD = X_tire − z_r and ε_y = X_stator − X_rotor.
//!
//! At constant speed `v` the ISO 8608 profile (spatial PSD `G_d(n) = G_d(n0) (n/n0)^−w` on the
//! road's band `[n1, n2]`) excites the temporal frequency `f = n v`; the stationary variance of an
//! output is `σ² = ∫_{n1}^{n2} |H(2π n v)|² G_d(n) dn`, integrated here by Simpson's rule in ln n
//! (8192 panels: the relative panel width 7·10⁻⁴ is far below any resonance's width). The
//! road generator's harmonic sum has the same variance up to its midpoint rule in n, so a long
//! enough cruise reproduces it (tested within 1 %).

use std::f64::consts::TAU;

use iwmsim_core::ResolvedScenario;
use iwmsim_core::suspension::LinearModel;
use iwmsim_core::units::kmh_to_ms;

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{Error, Result};

mod report;
mod ride;
mod vehicle;
mod vehicle_frf;
mod vehicle_report;
use report::frf_settings;
pub use report::{
    FRF_DEFAULT_RANGE, FrfReport, ModesReport, PEAKS, frf_default_out, frf_inputs, frf_report, modes_default_out, modes_inputs,
    modes_report, peak_unit, peaks,
};
pub use ride::{IsoBand, RMS_PANELS, RideRms, parse_class, ride_rms, ride_rms_panels};
pub use vehicle::{LinearisedCorner, LinearisedVehicle, linearise_vehicle, vehicle_modes};
pub use vehicle_frf::{VehicleResponses, outputs as vehicle_outputs, vehicle_response, vehicle_ride_rms, vehicle_ride_rms_panels};
pub use vehicle_report::{VehicleFrfReport, vehicle_frf_report};

/// The vertical structure of a scenario, linearised, with the UEMF stiffness if asked.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearised {
    /// The linear model (with `k_e` already in K when `uemf_stiffness` is non-zero).
    pub model: LinearModel,
    /// The structure's name (`traditional` or `dvas`).
    pub structure: &'static str,
    /// k_e — the linearised UEMF stiffness in the model \[N/m\] (0 without).
    pub uemf_stiffness: f64,
    /// The bearing stiffness k_sa or k_b \[N/m\].
    pub bearing_stiffness: f64,
}

/// The structure of `resolved`, linearised with the tire in contact.
pub fn linearise(resolved: &ResolvedScenario) -> Result<Linearised> {
    crate::quarter_car_only(
        resolved,
        "the quarter car's linear model (`optimize`'s linear objectives; a vehicle's is `linear::linearise_vehicle`)",
    )?;
    let suspension = &resolved.suspension();
    let structure = match suspension.structure() {
        iwmsim_core::suspension::Structure::Traditional => "traditional",
        iwmsim_core::suspension::Structure::Dvas => "dvas",
    };
    Ok(Linearised { model: suspension.linear_model(), structure, uemf_stiffness: 0.0, bearing_stiffness: suspension.bearing_stiffness() })
}

/// The mean linearised UEMF stiffness k_e \[N/m\] of the chopping steady state of `resolved`'s
/// motor at `speed_kmh` (module docs).
pub fn uemf_stiffness(resolved: &ResolvedScenario, speed_kmh: f64) -> Result<f64> {
    if !(speed_kmh.is_finite() && (1.0..=300.0).contains(&speed_kmh)) {
        return Err(Error::Input(format!("invalid --speed-kmh {speed_kmh}: expected a speed in [1, 300] km/h")));
    }
    if !resolved.motor.enabled {
        return Err(Error::Input("the UEMF stiffness needs the motor: the scenario has motor.enabled = false".into()));
    }
    let mut sc = resolved.scenario().clone();
    sc.motor.allow_unstable = true; // the linearisation is wanted even where a run would be refused
    let sim = sc.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    let f = sim.floquet(kmh_to_ms(speed_kmh)).ok_or_else(|| Error::Input("the scenario has no current chopper to linearise".into()))?;
    Ok(f.mean_stiffness_ratio * sim.corners()[0].suspension().bearing_stiffness())
}

impl Linearised {
    /// The same structure with the linearised UEMF stiffness `k_e` \[N/m\] across the bearing.
    pub fn with_uemf(&self, k_e: f64) -> Self {
        Self { model: self.model.with_uemf_stiffness(k_e), uemf_stiffness: k_e, ..self.clone() }
    }
}

/// One mode of the damped structure (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// |λ|/2π — natural frequency \[Hz\].
    pub frequency_hz: f64,
    /// |Im λ|/2π — damped frequency \[Hz\] (0 for an overdamped root).
    pub damped_frequency_hz: f64,
    /// ζ = −Re λ/|λ| \[–\]; negative is unstable.
    pub damping_ratio: f64,
    /// The eigenvalue λ = (re, im) \[1/s\].
    pub eigenvalue: (f64, f64),
    /// The shape: (body displacement, real part after scaling the largest component to 1).
    pub shape: Vec<(&'static str, f64)>,
    /// The phase of each component against the largest \[deg\].
    pub phase_deg: Vec<(&'static str, f64)>,
    /// The scaled shape's components (re, im), in body order.
    pub components: Vec<(f64, f64)>,
    /// What moves most, for a vehicle's mode (`bounce`, `pitch`, `roll`, `wheel hop, front
    /// axle, opposed`, …; [`vehicle_modes`]); empty for the quarter car's.
    pub label: String,
}

impl Mode {
    /// Whether the mode is oscillatory (a complex pair) rather than an overdamped real root.
    pub fn oscillatory(&self) -> bool {
        self.damped_frequency_hz > 0.0
    }
}

/// The first-order system matrix A (2n × 2n) of `lm` (module docs).
pub fn system_matrix(lm: &LinearModel) -> DMatrix<f64> {
    system_matrix_of(&lm.m[..lm.bodies()], |i, j| lm.c[i][j], |i, j| lm.k[i][j])
}

/// The first-order system matrix of the `n` bodies of masses `m`, damping `c` and stiffness `k`.
fn system_matrix_of(m: &[f64], c: impl Fn(usize, usize) -> f64, k: impl Fn(usize, usize) -> f64) -> DMatrix<f64> {
    let n = m.len();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -k(i, j) / m[i];
            a[(n + i, n + j)] = -c(i, j) / m[i];
        }
    }
    a
}

/// The eigenvector of `a` for the eigenvalue `lambda`, by inverse iteration with a shift just off
/// it (three iterations; the shift's relative offset 1e-10 makes each one gain about 10 digits)
/// from `start`, each iterate made orthogonal to the unit vectors `against` (the eigenvectors
/// already found for the same, repeated eigenvalue).
fn eigenvector(
    a: &DMatrix<f64>,
    lambda: Complex<f64>,
    start: DVector<Complex<f64>>,
    against: &[DVector<Complex<f64>>],
) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = lambda + Complex::new(1e-10 * lambda.norm().max(1.0), 1e-10 * lambda.norm().max(1.0));
    let b = DMatrix::from_fn(n, n, |i, j| Complex::new(a[(i, j)], 0.0) - if i == j { shift } else { Complex::new(0.0, 0.0) });
    let lu = b.lu();
    let mut x = start;
    for _ in 0..3 {
        if let Some(mut y) = lu.solve(&x) {
            for u in against {
                let p = u.dotc(&y);
                y -= u * p;
            }
            let norm = y.norm();
            if norm.is_finite() && norm > 0.0 {
                x = y.unscale(norm);
            }
        }
    }
    x
}

/// The damped modes of `lm`, by ascending natural frequency (module docs).
pub fn modes(lm: &LinearModel) -> Vec<Mode> {
    modes_of(lm.dofs, system_matrix(lm))
}

/// The damped modes of the system matrix `a` whose coordinates are `dofs`, by ascending natural
/// frequency.
fn modes_of(dofs: &[&'static str], a: DMatrix<f64>) -> Vec<Mode> {
    let n = dofs.len();
    let eig = a.clone().complex_eigenvalues();
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut out: Vec<Mode> = Vec::new();
    // One of each conjugate pair: keep Im > 0, and real roots (|Im| at rounding level).
    let kept: Vec<Complex<f64>> = eig
        .iter()
        .filter(|l| l.im.abs() <= 1e-9 * scale || l.im > 0.0)
        .map(|l| if l.im.abs() <= 1e-9 * scale { Complex::new(l.re, 0.0) } else { *l })
        .collect();
    // A repeated eigenvalue (a symmetric vehicle's: bounce and pitch at one frequency, an axle's
    // two wheel hops) has as many eigenvectors: each of its modes starts from the heave's unit
    // vector and is kept orthogonal to those found before it.
    let repeated = |l: Complex<f64>| kept.iter().filter(|m| (*m - l).norm() <= 1e-8 * scale).count() > 1;
    let mut found: Vec<(Complex<f64>, DVector<Complex<f64>>)> = Vec::new();
    for &lambda in &kept {
        let real = lambda.im == 0.0;
        let v = if repeated(lambda) {
            let against: Vec<DVector<Complex<f64>>> =
                found.iter().filter(|(m, _)| (*m - lambda).norm() <= 1e-8 * scale).map(|(_, v)| v.clone()).collect();
            let start = DVector::from_fn(2 * n, |i, _| Complex::new(if i == 0 { 1.0 } else { 0.0 }, 0.0));
            let v = eigenvector(&a, lambda, start, &against);
            found.push((lambda, v.clone()));
            v
        } else {
            eigenvector(&a, lambda, DVector::from_fn(2 * n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.05 * i as f64)), &[])
        };
        let largest = (0..n).max_by(|&i, &j| v[i].norm().total_cmp(&v[j].norm())).unwrap_or(0);
        let pivot = v[largest];
        let comps: Vec<Complex<f64>> = (0..n).map(|i| v[i] / pivot).collect();
        let shape = dofs.iter().zip(&comps).map(|(d, c)| (*d, c.re)).collect();
        let phase_deg = dofs.iter().zip(&comps).map(|(d, c)| (*d, if c.norm() > 1e-12 { c.arg().to_degrees() } else { 0.0 })).collect();
        let w = lambda.norm();
        out.push(Mode {
            frequency_hz: w / TAU,
            damped_frequency_hz: if real { 0.0 } else { lambda.im / TAU },
            damping_ratio: if w > 0.0 { -lambda.re / w } else { 0.0 },
            eigenvalue: (lambda.re, lambda.im),
            shape,
            phase_deg,
            components: comps.iter().map(|c| (c.re, c.im)).collect(),
            label: String::new(),
        });
    }
    out.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    out
}

/// `X = (K − ω² M + jω C)⁻¹ F` for the `n × n` system (n ≤ 4) of `m` (diagonal), `c`, `k` at
/// angular frequency `omega` \[rad/s\], by Gaussian elimination with partial pivoting on the
/// stack. `None` where the dynamic stiffness is singular.
pub fn response(m: &[f64], c: &[Vec<f64>], k: &[Vec<f64>], force: &[Complex<f64>], omega: f64) -> Option<Vec<Complex<f64>>> {
    let n = m.len();
    assert!(n <= 4, "at most 4 bodies");
    let mut a = dynamic_stiffness(n, omega, |i| m[i], |i, j| c[i][j], |i, j| k[i][j]);
    for (row, f) in a.iter_mut().zip(force) {
        row[4] = *f;
    }
    solve(&mut a, n)
}

/// `K − ω² M + jω C` (n ≤ 4) in the first `n` columns, the right-hand side column 4 zero.
fn dynamic_stiffness(
    n: usize,
    omega: f64,
    m: impl Fn(usize) -> f64,
    c: impl Fn(usize, usize) -> f64,
    k: impl Fn(usize, usize) -> f64,
) -> [[Complex<f64>; 5]; 4] {
    let mut a = [[Complex::new(0.0, 0.0); 5]; 4];
    for (i, row) in a.iter_mut().enumerate().take(n) {
        for (j, x) in row.iter_mut().enumerate().take(n) {
            *x = Complex::new(k(i, j) - if i == j { omega * omega * m(i) } else { 0.0 }, omega * c(i, j));
        }
    }
    a
}

/// Solves the `n × n` system in the first `n` columns of `a` with the right-hand side in column 4.
// Row operations read one row while writing another: index loops say it plainest.
#[allow(clippy::needless_range_loop)]
fn solve(a: &mut [[Complex<f64>; 5]; 4], n: usize) -> Option<Vec<Complex<f64>>> {
    for col in 0..n {
        let pivot = (col..n).max_by(|&x, &y| a[x][col].norm_sqr().total_cmp(&a[y][col].norm_sqr()))?;
        if a[pivot][col].norm_sqr() == 0.0 || !a[pivot][col].norm_sqr().is_finite() {
            return None;
        }
        a.swap(col, pivot);
        let inv = a[col][col].inv();
        for row in col + 1..n {
            let f = a[row][col] * inv;
            if f.norm_sqr() == 0.0 {
                continue;
            }
            for j in col..n {
                let v = a[col][j];
                a[row][j] -= f * v;
            }
            let v = a[col][4];
            a[row][4] -= f * v;
        }
    }
    let mut x = vec![Complex::new(0.0, 0.0); n];
    for i in (0..n).rev() {
        let mut sum = a[i][4];
        for j in i + 1..n {
            sum -= a[i][j] * x[j];
        }
        x[i] = sum / a[i][i];
    }
    Some(x)
}

/// The responses of the outputs SMA, RS, TD and ε_y at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// SMA per unit input \[(m/s²)/m or (m/s²)/N\].
    pub sma: Complex<f64>,
    /// RS per unit input \[m/m or m/N\].
    pub rs: Complex<f64>,
    /// TD per unit input \[m/m or m/N\].
    pub td: Complex<f64>,
    /// ε_y = stator − rotor per unit input \[m/m or m/N\].
    pub eps_y: Complex<f64>,
}

/// Which input a frequency response is from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// The road height z_r \[m\].
    Road,
    /// The stator–rotor force F_sr = F_uv \[N\] (+ on the rotor, − on the stator).
    Force,
}

/// The responses of `lm` to a unit `input` at `f_hz` (module docs).
pub fn frequency_response(lm: &LinearModel, input: Input, f_hz: f64) -> Outputs {
    let n = lm.bodies();
    let omega = TAU * f_hz;
    let zero = Complex::new(0.0, 0.0);
    let mut a = dynamic_stiffness(n, omega, |i| lm.m[i], |i, j| lm.c[i][j], |i, j| lm.k[i][j]);
    let road = match input {
        Input::Road => {
            a[lm.tire_body][4] = Complex::new(lm.k_t, omega * lm.c_t);
            Complex::new(1.0, 0.0)
        }
        Input::Force => {
            a[lm.rotor_body][4] += 1.0;
            a[lm.stator_body][4] -= 1.0;
            zero
        }
    };
    let nan = Complex::new(f64::NAN, f64::NAN);
    let x = solve(&mut a, n).unwrap_or_else(|| vec![nan; n]);
    Outputs {
        sma: -omega * omega * x[0],
        rs: x[0] - x[lm.rattle_body],
        td: x[lm.tire_body] - road,
        eps_y: x[lm.stator_body] - x[lm.rotor_body],
    }
}

/// `n` frequencies spaced logarithmically from `from` to `to` \[Hz\].
pub fn log_grid(from: f64, to: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    let (a, b) = (from.ln(), to.ln());
    (0..n).map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp()).collect()
}

/// The largest value of `gain` over `[from, to]` \[Hz\] and where it is: a logarithmic grid of
/// 2000 points, then golden-section refinement around the best grid point (to 1e-10 relative in
/// frequency).
pub fn peak(gain: impl Fn(f64) -> f64, from: f64, to: f64) -> (f64, f64) {
    let grid = log_grid(from, to, 2000);
    let values: Vec<f64> = grid.iter().map(|f| gain(*f)).collect();
    let best = (0..grid.len()).max_by(|&i, &j| values[i].total_cmp(&values[j])).unwrap_or(0);
    let (mut a, mut b) = (grid[best.saturating_sub(1)].ln(), grid[(best + 1).min(grid.len() - 1)].ln());
    let g = |u: f64| gain(u.exp());
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (b - r * (b - a), a + r * (b - a));
    let (mut g1, mut g2) = (g(x1), g(x2));
    while (b - a) > 1e-10 {
        if g1 < g2 {
            a = x1;
            x1 = x2;
            g1 = g2;
            x2 = a + r * (b - a);
            g2 = g(x2);
        } else {
            b = x2;
            x2 = x1;
            g2 = g1;
            x1 = b - r * (b - a);
            g1 = g(x1);
        }
    }
    let (f_grid, v_grid) = (grid[best], values[best]);
    let (f_ref, v_ref) = if g1 >= g2 { (x1.exp(), g1) } else { (x2.exp(), g2) };
    if v_ref >= v_grid { (v_ref, f_ref) } else { (v_grid, f_grid) }
}

#[cfg(test)]
mod tests {
    use iwmsim_core::road::IsoClass;

    use super::*;

    /// A two-mass quarter car (body on k_s, c_s over a wheel on the tire k_t) as a LinearModel.
    fn two_mass(m_b: f64, m_w: f64, k_s: f64, c_s: f64, k_t: f64) -> LinearModel {
        LinearModel {
            dofs: &["z_b", "z_w"],
            m: [m_b, m_w, 0.0, 0.0],
            c: [[c_s, -c_s, 0.0, 0.0], [-c_s, c_s, 0.0, 0.0], [0.0; 4], [0.0; 4]],
            k: [[k_s, -k_s, 0.0, 0.0], [-k_s, k_s + k_t, 0.0, 0.0], [0.0; 4], [0.0; 4]],
            k_t,
            c_t: 0.0,
            tire_body: 1,
            rattle_body: 1,
            stator_body: 0,
            rotor_body: 1,
        }
    }

    /// The two-mass transmissibility in closed form: with D(ω) = (k_s − ω² m_b + jωc_s)(k_s + k_t
    /// − ω² m_w + jωc_s) − (k_s + jωc_s)², X_b/z_r = (k_s + jωc_s) k_t / D.
    fn closed_form_body(m_b: f64, m_w: f64, k_s: f64, c_s: f64, k_t: f64, omega: f64) -> Complex<f64> {
        let j = Complex::new(0.0, 1.0);
        let ks = k_s + j * omega * c_s;
        let d = (ks - omega * omega * m_b) * (ks + k_t - omega * omega * m_w) - ks * ks;
        ks * k_t / d
    }

    #[test]
    fn two_mass_transmissibility_matches_closed_form_at_dc_and_resonance() {
        let (m_b, m_w, k_s, c_s, k_t) = (300.0, 40.0, 16_000.0, 1000.0, 200_000.0);
        let lm = two_mass(m_b, m_w, k_s, c_s, k_t);
        // At DC the whole car follows the road: X_b = X_w = z_r, so SMA, RS and TD vanish.
        let dc = frequency_response(&lm, Input::Road, 1e-6);
        assert!(dc.sma.norm() < 1e-9 && dc.rs.norm() < 1e-9 && dc.td.norm() < 1e-9, "{dc:?}");
        // Undamped, the body response is singular exactly at the natural frequencies
        // ω² = roots of m_b m_w ω⁴ − (m_b (k_s + k_t) + m_w k_s) ω² + k_s k_t = 0.
        let (a, b, c) = (m_b * m_w, -(m_b * (k_s + k_t) + m_w * k_s), k_s * k_t);
        let w2 = [(-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a), (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)];
        let undamped = two_mass(m_b, m_w, k_s, 0.0, k_t);
        let ev = modes(&undamped);
        for (mode, w2) in ev.iter().zip(w2) {
            assert!((mode.frequency_hz / (w2.sqrt() / TAU) - 1.0).abs() < 1e-10, "{mode:?}");
            assert!(mode.damping_ratio.abs() < 1e-10);
            let near = frequency_response(&undamped, Input::Road, mode.frequency_hz * (1.0 + 1e-7));
            assert!(near.sma.norm() > 1e6, "resonance: {near:?}");
        }
        // Damped: the body transmissibility equals the closed form at the body resonance and
        // at the wheel hop.
        for f in [w2[0].sqrt() / TAU, w2[1].sqrt() / TAU, 3.3] {
            let o = frequency_response(&lm, Input::Road, f);
            let omega = TAU * f;
            let xb = closed_form_body(m_b, m_w, k_s, c_s, k_t, omega);
            assert!(((-o.sma / (omega * omega)) - xb).norm() < 1e-12 * xb.norm().max(1.0), "{f} Hz");
        }
    }

    #[test]
    fn modes_of_a_single_oscillator_are_its_closed_form() {
        // One body on the tire spring and a damper: ω_n = sqrt(k/m), ζ = c / (2 sqrt(k m)).
        let (m, k, c) = (40.0, 200_000.0, 900.0);
        let lm = LinearModel {
            dofs: &["z"],
            m: [m, 0.0, 0.0, 0.0],
            c: [[c, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 4], [0.0; 4]],
            k: [[k, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 4], [0.0; 4]],
            k_t: k,
            c_t: c,
            tire_body: 0,
            rattle_body: 0,
            stator_body: 0,
            rotor_body: 0,
        };
        let ev = modes(&lm);
        assert_eq!(ev.len(), 1);
        let zeta = c / (2.0 * (k * m).sqrt());
        assert!((ev[0].frequency_hz - (k / m).sqrt() / TAU).abs() < 1e-9 * ev[0].frequency_hz);
        assert!((ev[0].damping_ratio - zeta).abs() < 1e-12);
        assert!((ev[0].damped_frequency_hz - (k / m).sqrt() * (1.0 - zeta * zeta).sqrt() / TAU).abs() < 1e-9);
        assert_eq!(ev[0].shape, vec![("z", 1.0)]);
    }

    /// The quadrature's convergence: 8192 panels against 4 × as many, both structures, at 10 and
    /// 150 km/h (the bearing modes inside the band at the higher speed): 1e-8 relative (the largest measured, 3e-9, is ε_y
    /// at the traditional bearing mode).
    #[test]
    fn ride_rms_quadrature_is_converged() {
        use iwmsim_core::Scenario;
        use iwmsim_core::suspension::{Structure, Suspension};
        let d = Scenario::default();
        let band = IsoBand { class: IsoClass::C, g_n0: 256e-6, waviness: 2.0, n_min: 0.011, n_max: 2.83 };
        for st in [Structure::Traditional, Structure::Dvas] {
            let lm = Suspension::new(st, d.quarter_car, d.suspension.traditional, d.suspension.dvas).linear_model();
            for v in [10.0 / 3.6, 150.0 / 3.6] {
                let (a, b) = (ride_rms(&lm, &band, v), ride_rms_panels(&lm, &band, v, 4 * RMS_PANELS));
                for (x, y) in [(a.sma_m_s2, b.sma_m_s2), (a.rs_m, b.rs_m), (a.td_m, b.td_m), (a.eps_y_m, b.eps_y_m)] {
                    assert!((x / y - 1.0).abs() < 1e-8, "{st:?} {v} m/s: {x} vs {y}");
                }
            }
        }
    }

    #[test]
    fn peak_finds_a_known_maximum() {
        let (p, f) = peak(|f| 1.0 / ((f - 7.3).powi(2) + 0.01), 0.1, 100.0);
        assert!((f - 7.3).abs() < 1e-6 && (p - 100.0).abs() < 1e-6, "{p} at {f}");
    }

    #[test]
    fn ride_rms_of_a_flat_gain_is_the_band_variance() {
        // Far below every resonance TD → 0 and RS → 0, while the body's displacement follows the
        // road: the SMA over a band at 0.01–0.02 cycles/m at 1 m/s is ω² z; check the integral
        // against the closed form for a stiff car (every mode far above 0.02 Hz):
        // σ² = ∫ (2π n v)⁴ G(n0) (n/n0)^-2 dn = (2π v)⁴ G(n0) n0² (n2³ − n1³)/3.
        let lm = two_mass(300.0, 40.0, 1.6e7, 1000.0, 2e8);
        let band = IsoBand { class: IsoClass::A, g_n0: 16e-6, waviness: 2.0, n_min: 0.01, n_max: 0.02 };
        let r = ride_rms(&lm, &band, 1.0);
        let exact = (TAU.powi(4) * 16e-6 * 0.01 * (0.02f64.powi(3) - 0.01f64.powi(3)) / 3.0).sqrt();
        assert!((r.sma_m_s2 / exact - 1.0).abs() < 1e-6, "{} vs {exact}", r.sma_m_s2);
    }
}
