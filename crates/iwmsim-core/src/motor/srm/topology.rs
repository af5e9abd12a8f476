//! The machine's topology: N_s stator poles and N_r rotor poles give the phase count, the pole
//! pairs of each phase, their angles β on the stator (Eq. 14–16), the stroke and the electrical
//! position of every phase.
//!
//! # The winding rule
//!
//! With single-tooth coils, a stator pole at angle p·α_s (α_s = 360°/N_s) sees the nearest rotor
//! pole at an offset p·α_s mod α_r (α_r = 360°/N_r). Those offsets take N_s/gcd(N_s, N_r)
//! distinct values, the multiples of a stroke: that many phases,
//!
//! ```text
//! m = N_s / gcd(N_s, N_r),   q = gcd(N_s, N_r) / 2 pole pairs per phase,   ε = 360°/(m N_r)
//! ```
//!
//! and phase k (0-based) holds the poles p with p·α_s + k·ε ≡ 0 (mod α_r), i.e. in integers
//! `(p·m·N_r + k·N_s) mod (m·N_s) = 0`. Its electrical position is θ_k = (θ − k·ε) mod α_r (0
//! unaligned, α_r/2 aligned). The opposite pole p + N_s/2 belongs to the same phase (N_r is
//! even), so each phase is q diametral pairs, and β of a pair is the angle of its pole in
//! [0°, 180°). With this rule β is measured against the sense of rotation; the UEMF depends on
//! β only through cos²β and sin²β (a pair's two poles), so the mirror image gives the same forces.
//! For the paper's 8/6 machine the rule gives β = 0°, 45°, 90°, 135° for phases 1–4, the paper's
//! values; for 6/4 it gives 0°, 60°, 120°; for 10/8 0°, 36°, …, 144°; for 12/8 (three phases of
//! two pairs) phase 1 at 0° and 90°, phase 2 at 30° and 120°, phase 3 at 60° and 150°.
//!
//! The supported machines have 3 to [`MAX_PHASES`] phases and at most [`MAX_POLE_PAIRS`] pairs
//! per phase: N_s and N_r even, N_s ≠ N_r. A two-phase machine (e.g. 4/2, 8/4) is refused: with
//! symmetric poles it has positions of zero torque for every current, which its real designs
//! avoid by stepped rotor poles this model cannot represent.

use crate::error::Result;
use crate::math::fclamp;
use crate::params::invalid;

/// Largest number of phases: the lanes of every per-phase array.
pub const MAX_PHASES: usize = 6;
/// Largest number of diametral pole pairs per phase.
pub const MAX_POLE_PAIRS: usize = 4;

/// The paper's machine: 8 stator poles.
pub const PAPER_STATOR_POLES: u32 = 8;
/// The paper's machine: 6 rotor poles.
pub const PAPER_ROTOR_POLES: u32 = 6;

/// The built topology (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Topology {
    /// N_s — stator poles.
    pub stator_poles: u32,
    /// N_r — rotor poles.
    pub rotor_poles: u32,
    /// m — phases.
    pub phases: usize,
    /// q — diametral pole pairs per phase.
    pub pole_pairs: usize,
    /// N_r as a number.
    pub n_r: f64,
    /// α_r = 2π/N_r — rotor pole pitch, one electrical period \[rad\].
    pub pole_pitch: f64,
    /// ε = α_r/m — stroke \[rad\].
    pub stroke: f64,
    /// cos and sin of k·2π/m, the electrical shift of phase k (exact for multiples of 90°).
    shift: [(f64, f64); MAX_PHASES],
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

impl Default for Topology {
    fn default() -> Self {
        Self::new(PAPER_STATOR_POLES, PAPER_ROTOR_POLES, "motor.srm").expect("the paper's 8/6 machine is valid")
    }
}

impl Topology {
    /// The topology of an N_s/N_r machine; errors name `prefix.stator_poles` or
    /// `prefix.rotor_poles` and say what is allowed.
    pub fn new(stator_poles: u32, rotor_poles: u32, prefix: &str) -> Result<Self> {
        let (ns, nr) = (stator_poles, rotor_poles);
        if !(4..=60).contains(&ns) || !ns.is_multiple_of(2) {
            return Err(invalid(
                &format!("{prefix}.stator_poles"),
                ns,
                "an even number of stator poles in [4, 60] (each phase is wound on diametral pairs)",
            ));
        }
        if !(2..=60).contains(&nr) || !nr.is_multiple_of(2) || nr == ns {
            return Err(invalid(
                &format!("{prefix}.rotor_poles"),
                nr,
                format!("an even number of rotor poles in [2, 60] other than stator_poles = {ns}"),
            ));
        }
        let g = gcd(ns, nr);
        let (m, q) = ((ns / g) as usize, (g / 2) as usize);
        if !(3..=MAX_PHASES).contains(&m) || q > MAX_POLE_PAIRS {
            return Err(invalid(
                &format!("{prefix}.rotor_poles"),
                nr,
                format!(
                    "a rotor pole count giving 3 to {MAX_PHASES} phases of at most {MAX_POLE_PAIRS} pole pairs with stator_poles = {ns} \
                     (now m = N_s/gcd(N_s, N_r) = {m} phases of q = {q} pairs; e.g. 6/4, 8/6, 10/8, 12/8)"
                ),
            ));
        }
        let n_r = nr as f64;
        let pole_pitch = std::f64::consts::TAU / n_r;
        let mut shift = [(1.0, 0.0); MAX_PHASES];
        for (k, s) in shift.iter_mut().enumerate().take(m) {
            // Exact at the quarter turns, so a four-phase machine's lanes are exact copies of
            // ±cos, ±sin of the first.
            *s = match (4 * k) % m {
                0 => match (4 * k) / m % 4 {
                    0 => (1.0, 0.0),
                    1 => (0.0, 1.0),
                    2 => (-1.0, 0.0),
                    _ => (0.0, -1.0),
                },
                _ => {
                    let a = std::f64::consts::TAU * k as f64 / m as f64;
                    (a.cos(), a.sin())
                }
            };
        }
        Ok(Self { stator_poles: ns, rotor_poles: nr, phases: m, pole_pairs: q, n_r, pole_pitch, stroke: pole_pitch / m as f64, shift })
    }

    /// Whether this is the paper's 8/6 machine.
    pub fn is_paper(&self) -> bool {
        self.stator_poles == PAPER_STATOR_POLES && self.rotor_poles == PAPER_ROTOR_POLES
    }

    /// α_r in degrees.
    pub fn pole_pitch_deg(&self) -> f64 {
        360.0 / self.n_r
    }

    /// Strokes per revolution, m·N_r: the commutation frequency in events per revolution.
    pub fn strokes_per_rev(&self) -> u32 {
        self.phases as u32 * self.rotor_poles
    }

    /// The pole-pair angles β \[deg\] in [0°, 180°) of each phase by the winding rule (module
    /// docs), phase-major: phase k's q angles in increasing order.
    pub fn phase_structure_deg(&self) -> Vec<f64> {
        let (ns, nr, m) = (self.stator_poles as usize, self.rotor_poles as usize, self.phases);
        let pitch = 360.0 / ns as f64;
        let mut out = Vec::with_capacity(m * self.pole_pairs);
        for k in 0..m {
            for p in 0..ns / 2 {
                if (p * m * nr + k * ns).is_multiple_of(m * ns) {
                    out.push(p as f64 * pitch);
                }
            }
        }
        out
    }

    /// The paper's conduction window θ_on = 28°, θ_off = 60° of its 60° pole pitch, scaled to
    /// this pitch (the same electrical angles) \[deg\].
    pub fn default_window_deg(&self) -> (f64, f64) {
        let scale = self.pole_pitch_deg() / 60.0;
        (28.0 * scale, 60.0 * scale)
    }

    /// The electrical position θ_k ∈ [0, α_r) \[rad\] of each phase at rotor angle `theta` (θ_0
    /// included); lanes past the phase count are 0.
    #[inline(always)]
    pub fn phase_angles(&self, theta: f64) -> [f64; MAX_PHASES] {
        match self.phases {
            3 => self.phase_angles_m::<3>(theta),
            4 => self.phase_angles_m::<4>(theta),
            5 => self.phase_angles_m::<5>(theta),
            _ => self.phase_angles_m::<MAX_PHASES>(theta),
        }
    }

    /// [`Topology::phase_angles`] of the first `M` lanes (`M` ≤ the phase count), the rest 0.
    #[inline(always)]
    pub fn phase_angles_m<const M: usize>(&self, theta: f64) -> [f64; MAX_PHASES] {
        // One reduction by truncation (neither the slow fmod nor a software floor), then each
        // phase steps back by a stroke.
        let pitch = self.pole_pitch;
        let mut base = theta - pitch * ((theta / pitch) as i64 as f64);
        if base < 0.0 {
            base += pitch;
        }
        let base = fclamp(base, 0.0, pitch);
        let mut a = [0.0; MAX_PHASES];
        for (k, ak) in a.iter_mut().enumerate().take(M) {
            let x = base - k as f64 * self.stroke;
            *ak = if x < 0.0 { x + pitch } else { x };
            if *ak >= pitch {
                *ak -= pitch;
            }
        }
        a
    }

    /// cos and sin of N_r θ_k for the first `M` phases from c1, s1 = cos, sin(N_r θ): phase k
    /// is k·360°/m electrical behind phase 1.
    #[inline(always)]
    pub fn lanes<const M: usize>(&self, c1: f64, s1: f64) -> ([f64; M], [f64; M]) {
        let mut c = [0.0; M];
        let mut s = [0.0; M];
        if M == 4 {
            // The four-phase machine: exact quarter turns.
            let (cc, ss) = ([c1, s1, -c1, -s1], [s1, -c1, -s1, c1]);
            c.copy_from_slice(&cc[..M]);
            s.copy_from_slice(&ss[..M]);
        } else {
            for k in 0..M {
                let (ck, sk) = self.shift[k];
                c[k] = c1 * ck + s1 * sk;
                s[k] = s1 * ck - c1 * sk;
            }
        }
        (c, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(ns: u32, nr: u32) -> Topology {
        Topology::new(ns, nr, "motor.srm").unwrap()
    }

    /// The phase count, pairs and stroke of the common machines, and the paper's β.
    #[test]
    fn common_machines() {
        for (ns, nr, m, q, stroke_deg) in
            [(6, 4, 3, 1, 30.0), (8, 6, 4, 1, 15.0), (10, 8, 5, 1, 9.0), (12, 8, 3, 2, 15.0), (16, 12, 4, 2, 7.5)]
        {
            let tp = t(ns, nr);
            assert_eq!((tp.phases, tp.pole_pairs), (m, q), "{ns}/{nr}");
            assert!((tp.stroke.to_degrees() - stroke_deg).abs() < 1e-12, "{ns}/{nr}");
            // The strokes of a revolution: m·N_r of them cover 360°.
            assert!((tp.strokes_per_rev() as f64 * tp.stroke - std::f64::consts::TAU).abs() < 1e-12);
        }
        assert_eq!(t(8, 6).phase_structure_deg(), vec![0.0, 45.0, 90.0, 135.0]);
        assert_eq!(t(6, 4).phase_structure_deg(), vec![0.0, 60.0, 120.0]);
        assert_eq!(t(10, 8).phase_structure_deg(), vec![0.0, 36.0, 72.0, 108.0, 144.0]);
        assert_eq!(t(12, 8).phase_structure_deg(), vec![0.0, 90.0, 30.0, 120.0, 60.0, 150.0]);
        assert!(t(8, 6).is_paper() && t(8, 6).default_window_deg() == (28.0, 60.0));
    }

    /// Every stator pole belongs to exactly one phase, and each pole's geometric offset from the
    /// nearest rotor pole is its phase's lag (mirrored, module docs).
    #[test]
    fn the_winding_covers_every_pole_once() {
        for (ns, nr) in [(6, 4), (8, 6), (10, 8), (12, 8), (12, 10), (16, 12), (18, 12), (6, 8), (8, 10)] {
            let tp = t(ns, nr);
            let beta = tp.phase_structure_deg();
            assert_eq!(beta.len(), tp.phases * tp.pole_pairs, "{ns}/{nr}");
            let mut seen: Vec<f64> = beta.clone();
            seen.sort_by(f64::total_cmp);
            seen.dedup();
            assert_eq!(seen.len(), ns as usize / 2, "{ns}/{nr}: every pair once");
            for k in 0..tp.phases {
                for b in &beta[k * tp.pole_pairs..(k + 1) * tp.pole_pairs] {
                    let lag = (b + k as f64 * tp.stroke.to_degrees()).rem_euclid(tp.pole_pitch_deg());
                    assert!(lag < 1e-9 || (tp.pole_pitch_deg() - lag) < 1e-9, "{ns}/{nr} phase {k} at {b}°");
                }
            }
        }
    }

    /// The lanes are cos, sin of N_r θ − k·2π/m.
    #[test]
    fn lanes_are_the_shifted_harmonic() {
        for (ns, nr) in [(6, 4), (8, 6), (10, 8), (12, 10)] {
            let tp = t(ns, nr);
            let x: f64 = 0.7;
            let (c, s) = tp.lanes::<MAX_PHASES>(x.cos(), x.sin());
            for k in 0..tp.phases {
                let a = x - std::f64::consts::TAU * k as f64 / tp.phases as f64;
                assert!((c[k] - a.cos()).abs() < 1e-15 && (s[k] - a.sin()).abs() < 1e-15, "{ns}/{nr} lane {k}");
            }
        }
    }

    /// Invalid machines are refused, naming the field.
    #[test]
    fn invalid_machines_are_refused() {
        for (ns, nr, field) in [
            (7, 6, "stator_poles"),
            (8, 8, "rotor_poles"),
            (8, 5, "rotor_poles"),
            (8, 4, "rotor_poles"),
            (14, 10, "rotor_poles"),
            (12, 10, ""),
        ] {
            let r = Topology::new(ns, nr, "motor.srm");
            if field.is_empty() {
                assert!(r.is_ok());
                continue;
            }
            let e = r.unwrap_err().to_string();
            assert!(e.contains(&format!("motor.srm.{field}")), "{ns}/{nr}: {e}");
        }
    }
}
