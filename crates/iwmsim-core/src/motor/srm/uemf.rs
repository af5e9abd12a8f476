//! Air-gap eccentricity and the unbalanced electromagnetic force (UEMF).
//!
//! # UEMF (Eq. 14–16 with E11, E12)
//!
//! ```text
//! g_k  = (k_u/q) |T_k| δ_k                               (|T_k|: magnetic pull is attractive)
//! F_uv = Σ_k Σ_j g_k [1/(l_g + ε_y cos β_kj) − 1/(l_g − ε_y cos β_kj)] cos β_kj
//! F_ul = Σ_k Σ_j g_k [1/(l_g − ε_x sin β_kj) − 1/(l_g + ε_x sin β_kj)] sin β_kj
//! ```
//!
//! summed over the phases k and each phase's q diametral pole pairs j at angles β_kj
//! ([`super::topology`]); each pair carries 1/q of the phase's pull (q = 1 is the paper's
//! equation, one pair per phase). δ_k is the stator/rotor pole overlap \[rad\]:
//! `clamp((β_s + β_r)/2 − |θ_k − α_r/2|, 0, min(β_s, β_r))`.
//! `k_u` is a strength factor (1 = the paper's Eq. 14). `F_uv` acts `+F_uv` on the rotor and
//! `−F_uv` on the stator (the `F_d` of Eq. 1), with `ε_y = z_stator − z_rotor`: for `ε_y > 0` it
//! is negative, so it pulls the bodies further apart, a negative stiffness whose linearisation is
//! `k_e = (2/l_g²) Σ_k Σ_j g_k cos² β_kj` (k_e, the electromagnetic stiffness; k_u is only the
//! strength factor).

use serde::{Deserialize, Serialize};

use super::{ChoppingParams, MAX_PHASES, Srm};
use crate::error::Result;
use crate::math::fclamp;
use crate::params::check;

/// Air-gap eccentricity (paper §3.2, E12, E14, E15).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Eccentricity {
    /// Static ε_x as a fraction of the air gap \[–\] (the paper's 0.4) (default: 0).
    pub static_x: f64,
    /// Static ε_y as a fraction of the air gap \[–\] (default: 0).
    pub static_y: f64,
    /// Dynamic ε_x(D) (E15): `ε_x(t) = static + dynamic_x_scale · ε_y,dyn(t)`, a
    /// zero-mean signal with the variance of ε_y (scale 1) (default: false).
    pub dynamic_x: bool,
    /// Ratio of the std of ε_x(D) to that of ε_y \[–\] (default: 1).
    pub dynamic_x_scale: f64,
    /// Dynamic ε_y from the suspension, z_stator − z_rotor (E12, E14) (default: true).
    pub dynamic_y: bool,
}

impl Default for Eccentricity {
    fn default() -> Self {
        Self { static_x: 0.0, static_y: 0.0, dynamic_x: false, dynamic_x_scale: 1.0, dynamic_y: true }
    }
}

impl Eccentricity {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { static_x, static_y, dynamic_x: _, dynamic_x_scale, dynamic_y: _ } = *self;
        for (key, value) in [("static_x", static_x), ("static_y", static_y), ("dynamic_x_scale", dynamic_x_scale)] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        Ok(())
    }

    /// The eccentricity case in the paper's words: `none`, `static`, `dynamic` or `mixed`
    /// (counting the x direction, the one the paper varies; the dynamic ε_y is on by default).
    pub fn case(&self) -> &'static str {
        let s = self.static_x != 0.0 || self.static_y != 0.0;
        let d = self.dynamic_x || self.dynamic_y;
        match (s, d) {
            (false, false) => "none",
            (true, false) => "static",
            (false, true) => "dynamic",
            (true, true) => "mixed",
        }
    }
}

/// How the longitudinal UEMF enters the longitudinal balance (E16).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LongitudinalUemf {
    /// Internal stator–rotor force: reacted in the bearing, no effect on the vehicle speed.
    None,
    /// Added to the vehicle's longitudinal force balance (what the paper's results imply):
    /// `M v̇ = F_x − F_roll − F_air − M g sin α + F_ul` (default).
    Paper,
}

impl LongitudinalUemf {
    /// Lower-case name, as in a scenario file (`motor.longitudinal_uemf`).
    pub fn as_str(self) -> &'static str {
        match self {
            LongitudinalUemf::None => "none",
            LongitudinalUemf::Paper => "paper",
        }
    }
}

impl Srm {
    /// g_k = (k_u/q) |T_k| δ_k — the UEMF pull factor of each of a phase's q pole pairs \[N·m\]
    /// from its torque `torque` \[N·m\] and pole overlap `overlap` \[rad\] (module docs): the one
    /// place Eq. (14) with |T_k| (E11) is written.
    #[inline(always)]
    pub fn pull_factor(&self, torque: f64, overlap: f64) -> f64 {
        self.pull_scale * torque.abs() * overlap
    }

    /// δ — pole overlap \[rad\] at electrical position `theta_k` ∈ [0, α_r).
    #[inline]
    pub fn overlap(&self, theta_k: f64) -> f64 {
        fclamp(self.half_arc_sum - (theta_k - 0.5 * self.topology.pole_pitch).abs(), 0.0, self.min_arc)
    }

    /// Σ_j cos² β_kj — the vertical weight of phase k's pole pairs.
    #[inline]
    fn cos2(&self, k: usize) -> f64 {
        self.cos_beta.iter().map(|c| c[k] * c[k]).sum()
    }

    /// The eccentricities (ε_x, ε_y) \[m\] given the suspension's dynamic ε_y,dyn.
    #[inline]
    pub fn eccentricities(&self, eps_y_dyn: f64) -> (f64, f64) {
        let e = &self.eccentricity;
        let dyn_y = if e.dynamic_y { eps_y_dyn } else { 0.0 };
        let dyn_x = if e.dynamic_x { e.dynamic_x_scale * eps_y_dyn } else { 0.0 };
        (e.static_x * self.air_gap + dyn_x, e.static_y * self.air_gap + dyn_y)
    }

    /// The UEMF (F_uv, F_ul) \[N\] of paper Eq. (15)–(16) from the per-pair pull factors
    /// g_k = (k_u/q) |T_k| δ_k \[N·m\] and the eccentricities \[m\], in the two-fraction form of
    /// the paper (a reference for tests; the derivative uses the equivalent `−2e/(l_g² − e²)`
    /// form).
    pub fn uemf(&self, g: &[f64; MAX_PHASES], eps_x: f64, eps_y: f64) -> (f64, f64) {
        let lg = self.air_gap;
        let mut f_uv = 0.0;
        let mut f_ul = 0.0;
        for (k, &gk) in g.iter().enumerate().take(self.topology.phases) {
            for j in 0..self.topology.pole_pairs {
                let (cb, sb) = (self.cos_beta[j][k], self.sin_beta[j][k]);
                f_uv += (-gk / (lg - eps_y * cb) + gk / (lg + eps_y * cb)) * cb;
                f_ul += (gk / (lg - eps_x * sb) - gk / (lg + eps_x * sb)) * sb;
            }
        }
        (f_uv, f_ul)
    }

    /// The linearised vertical UEMF stiffness k_e = (2/l_g²) Σ_k Σ_j (k_u/q) |T_k| δ_k cos² β_kj
    /// \[N/m\] (a negative stiffness: it softens the bearing) with phase currents `currents`.
    pub fn uemf_stiffness(&self, theta: f64, currents: &[f64; MAX_PHASES]) -> f64 {
        let angles = self.topology.phase_angles(theta + self.initial_angle);
        let torques =
            std::array::from_fn(|k| if k < self.topology.phases { self.magnetics.eval(angles[k], currents[k]).torque } else { 0.0 });
        self.stiffness_at(&angles, &torques)
    }

    /// [`Srm::uemf_stiffness`] from the phase torques `phase_torque` \[N·m\] already evaluated at
    /// rotor angle `theta` (a motor evaluation's [`super::MotorOutputs::phase_torque`]).
    pub fn uemf_stiffness_of(&self, theta: f64, phase_torque: &[f64; MAX_PHASES]) -> f64 {
        self.stiffness_at(&self.topology.phase_angles(theta + self.initial_angle), phase_torque)
    }

    /// k_e from the phases' electrical positions `angles` and their torques.
    fn stiffness_at(&self, angles: &[f64; MAX_PHASES], phase_torque: &[f64; MAX_PHASES]) -> f64 {
        let lg2 = self.air_gap * self.air_gap;
        (0..self.topology.phases).map(|k| 2.0 / lg2 * self.pull_factor(phase_torque[k], self.overlap(angles[k])) * self.cos2(k)).sum()
    }

    /// The largest linearised UEMF stiffness over a stroke \[N/m\] when every phase inside the
    /// conduction window `window` = \[θ_on, θ_off) \[rad\] carries `current` and the others
    /// none: a static worst case of the chopping controller.
    pub fn peak_uemf_stiffness(&self, window: (f64, f64), current: f64) -> f64 {
        let (on, off) = window;
        let pitch = self.topology.pole_pitch;
        (0..=240)
            .map(|n| {
                let theta = pitch * n as f64 / 240.0 - self.initial_angle;
                let angles = self.topology.phase_angles(theta + self.initial_angle);
                let mut i = [0.0; MAX_PHASES];
                for k in 0..self.topology.phases {
                    if super::converter::in_window(angles[k], on, off, self.topology.pole_pitch) {
                        i[k] = current;
                    }
                }
                self.uemf_stiffness(theta, &i)
            })
            .fold(0.0, f64::max)
    }
}

/// Checks the static UEMF stability of a built machine against a bearing stiffness `k_bearing`
/// \[N/m\]: returns the ratio of the UEMF stiffness to the bearing stiffness, at the top of the
/// chopping band, in the worst position of the stroke. A ratio ≥ 1 means the stator–rotor gap
/// has no static restoring stiffness left: the model is statically unstable.
///
/// Without a static vertical offset the ratio is that of the peak linearised stiffness at the
/// centred gap. With a static offset `e0 = static_y · l_g` the pull is not zero at the
/// bearing's rest position: the bearing must carry it, and the gap settles at the `e` where
/// `k_b (e − e0) = G(e)`, `G(e) = Σ 2 g_k e cos²β_k / (l_g² − e² cos²β_k)`, with the pull
/// factors `g_k` of each rotor position of the stroke (near standstill, where the commutation is
/// slower than the bearing mode, the gap follows the instantaneous pull). The ratio is then the
/// largest `G′(e*)/k_b` at those equilibria; where one has none (the pull outgrows the bearing
/// before the gap closes: snap-through) it is `1 + (the bearing force's shortfall at its closest
/// approach) / (k_b l_g)`, above 1.
pub fn stability_ratio(srm: &Srm, control: &ChoppingParams, k_bearing: f64) -> f64 {
    let current = control.current_limit + 0.5 * control.hysteresis_band;
    let window = super::converter::normalised_window(control.window(&srm.topology), srm.topology.pole_pitch);
    let centred = srm.peak_uemf_stiffness(window, current) / k_bearing;
    let e0 = (srm.eccentricity.static_y * srm.air_gap).abs();
    if e0 == 0.0 {
        return centred;
    }
    centred.max(srm.offset_stability_ratio(window, current, e0, k_bearing))
}

impl Srm {
    /// The stability ratio at the static equilibria of a gap offset by `e0` > 0 \[m\], over
    /// the positions of a stroke ([`stability_ratio`]).
    fn offset_stability_ratio(&self, window: (f64, f64), current: f64, e0: f64, k_bearing: f64) -> f64 {
        let (on, off) = window;
        let lg2 = self.air_gap * self.air_gap;
        let mut worst = 0.0f64;
        for n in 0..=240 {
            let angles = self.topology.phase_angles(self.topology.pole_pitch * n as f64 / 240.0);
            let mut g = [0.0; MAX_PHASES];
            for k in 0..self.topology.phases {
                if super::converter::in_window(angles[k], on, off, self.topology.pole_pitch) {
                    let p = self.magnetics.eval(angles[k], current);
                    g[k] = self.pull_factor(p.torque, self.overlap(angles[k]));
                }
            }
            let pull = |e: f64| -> (f64, f64) {
                let (mut f, mut df) = (0.0, 0.0);
                for (k, gk) in g.iter().enumerate() {
                    for cos_beta in &self.cos_beta {
                        let c2 = cos_beta[k] * cos_beta[k];
                        let d = lg2 - e * e * c2;
                        f += 2.0 * gk * e * c2 / d;
                        df += 2.0 * gk * c2 * (lg2 + e * e * c2) / (d * d);
                    }
                }
                (f, df)
            };
            worst = worst.max(equilibrium_ratio(&pull, e0, self.air_gap, k_bearing));
        }
        worst
    }
}

/// `G′(e*)/k_b` at the first `e* ≥ e0` where the bearing force `k_b (e − e0)` meets the pull
/// `G(e)` (with its slope, from `pull`), or `1 + shortfall/(k_b l_g)` where it never does before
/// the gap `l_g` closes.
fn equilibrium_ratio(pull: &dyn Fn(f64) -> (f64, f64), e0: f64, air_gap: f64, k_bearing: f64) -> f64 {
    let h = |e: f64| k_bearing * (e - e0) - pull(e).0;
    let steps = 400;
    let top = air_gap * (1.0 - 1e-6);
    let mut shortfall = f64::INFINITY;
    let mut prev = e0;
    for s in 1..=steps {
        let e = e0 + (top - e0) * s as f64 / steps as f64;
        let he = h(e);
        if he >= 0.0 {
            let (mut a, mut b) = (prev, e);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if h(m) >= 0.0 { b = m } else { a = m }
            }
            return pull(b).1 / k_bearing;
        }
        shortfall = shortfall.min(-he);
        prev = e;
    }
    1.0 + shortfall / (k_bearing * air_gap)
}
