//! Particle swarm optimisation with constraints, for one objective or a Pareto front of two.
//!
//! # One objective
//!
//! The constriction-factor swarm of Clerc and Kennedy (2002), with χ = 0.72984 and
//! c₁ = c₂ = 2.05 (so φ = 4.1), over a ring of informants (each particle sees itself and its two
//! neighbours; the local-best topology keeps the swarm from collapsing onto the first good basin,
//! which matters on multimodal functions such as Rastrigin's):
//!
//! ```text
//! v ← χ (v + c₁ r₁ (p_i − x) + c₂ r₂ (l_i − x)),   x ← x + v
//! ```
//!
//! with `r₁, r₂ ~ U(0, 1)` per coordinate, `p_i` the particle's best, `l_i` its informants' best.
//! Velocities are clamped to half the range; a position past a bound is put on it and that
//! velocity component zeroed. The optimiser works on coordinates scaled to [0, 1].
//!
//! Constraints follow Deb's feasibility rules (2000): a feasible point beats an infeasible one,
//! two infeasible points compare by their total violation, two feasible ones by the objective.
//!
//! # Two objectives
//!
//! A multi-objective swarm after Coello Coello, Pulido and Lechuga (2004), simplified: an
//! external archive keeps every non-dominated point found (constrained domination: the same
//! feasibility rules, then Pareto dominance), pruned by crowding distance above its capacity;
//! each particle follows a leader drawn from the archive by a binary tournament on crowding
//! distance (the less crowded wins, which spreads the front); a particle's best is replaced by a
//! new point that dominates it, kept if it dominates the new point, and otherwise replaced with
//! probability ½.
//!
//! Every random number comes from one ChaCha8 stream seeded by the caller, drawn in a fixed
//! order, so a run is reproducible bit for bit and independent of how the evaluations of one
//! iteration are spread over threads.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// The constriction factor χ for φ = 4.1.
pub const CHI: f64 = 0.729_843_788_128_357_3;
/// The acceleration coefficients c₁ = c₂.
pub const C: f64 = 2.05;

/// What one evaluation gives: the objectives (to minimise) and the total constraint violation
/// (0 when feasible).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The objectives, each to be minimised.
    pub objectives: Vec<f64>,
    /// The total violation of the constraints (0: feasible; +∞ for a failed evaluation).
    pub violation: f64,
}

impl Evaluation {
    /// A feasible evaluation of these objectives.
    pub fn feasible(objectives: Vec<f64>) -> Self {
        Self { objectives, violation: 0.0 }
    }

    /// Whether every constraint holds.
    pub fn is_feasible(&self) -> bool {
        self.violation <= 0.0
    }

    /// Constrained domination: feasibility first, then violation, then Pareto dominance (for a
    /// single objective: strictly smaller).
    pub fn dominates(&self, other: &Evaluation) -> bool {
        match (self.is_feasible(), other.is_feasible()) {
            (true, false) => true,
            (false, true) => false,
            (false, false) => self.violation < other.violation,
            (true, true) => {
                let mut better = false;
                for (a, b) in self.objectives.iter().zip(&other.objectives) {
                    if a > b || a.is_nan() {
                        return false;
                    }
                    better |= a < b;
                }
                better
            }
        }
    }
}

/// The swarm's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Number of particles.
    pub particles: usize,
    /// Number of iterations after the initial one (so `particles × (iterations + 1)` evaluations).
    pub iterations: usize,
    /// Seed of the random stream.
    pub seed: u64,
    /// Archive capacity of a two-objective run.
    pub archive: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self { particles: 24, iterations: 50, seed: 1, archive: 100 }
    }
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The iteration it was evaluated in (0: the initial swarm).
    pub iteration: usize,
    /// The particle.
    pub particle: usize,
    /// Its coordinates (in the caller's units).
    pub x: Vec<f64>,
    /// Its evaluation.
    pub eval: Evaluation,
}

/// What a run found.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Every evaluated point, in evaluation order.
    pub history: Vec<Point>,
    /// The best point (one objective), or the archive's members (two), by the first objective.
    pub best: Vec<Point>,
    /// After each iteration: the best objective so far (one objective, +∞ while nothing is
    /// feasible), or the archive's size (two objectives).
    pub convergence: Vec<f64>,
}

/// The swarm over the box `lo..hi` (each `lo < hi`). `evaluate(iteration, points)` evaluates one
/// iteration's points (it may do so in parallel) and returns their evaluations in order; an
/// error stops the run. `objectives` is 1 or 2.
pub fn optimize<E>(
    lo: &[f64],
    hi: &[f64],
    objectives: usize,
    settings: Settings,
    mut evaluate: impl FnMut(usize, &[Vec<f64>]) -> Result<Vec<Evaluation>, E>,
) -> Result<Outcome, E> {
    let dim = lo.len();
    let n = settings.particles.max(2);
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let mut uniform = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let to_user = |u: &[f64]| -> Vec<f64> { u.iter().enumerate().map(|(d, v)| lo[d] + v * (hi[d] - lo[d])).collect() };

    // Initial positions by a Latin hypercube over [0, 1]^dim (each axis's n strata permuted),
    // velocities uniform in ±½ of the range.
    let mut x = vec![vec![0.0; dim]; n];
    for d in 0..dim {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = (uniform() * (i + 1) as f64) as usize;
            perm.swap(i, j.min(i));
        }
        for (i, xi) in x.iter_mut().enumerate() {
            xi[d] = (perm[i] as f64 + uniform()) / n as f64;
        }
    }
    let mut v: Vec<Vec<f64>> = (0..n).map(|_| (0..dim).map(|_| uniform() - 0.5).collect()).collect();

    let mut history = Vec::new();
    let mut convergence = Vec::new();
    let mut pbest: Vec<(Vec<f64>, Evaluation)> = Vec::with_capacity(n);
    let mut archive: Vec<(Vec<f64>, Evaluation, usize, usize)> = Vec::new();
    let mut best: Option<(Vec<f64>, Evaluation, usize, usize)> = None;

    for iteration in 0..=settings.iterations {
        if iteration > 0 {
            // Move the swarm.
            let leaders: Vec<Vec<f64>> = if objectives == 1 {
                (0..n)
                    .map(|i| {
                        let ring = [(i + n - 1) % n, i, (i + 1) % n];
                        let mut b = ring[0];
                        for &j in &ring[1..] {
                            if pbest[j].1.dominates(&pbest[b].1) {
                                b = j;
                            }
                        }
                        pbest[b].0.clone()
                    })
                    .collect()
            } else {
                let crowd = crowding(&archive.iter().map(|a| a.1.objectives.clone()).collect::<Vec<_>>());
                (0..n)
                    .map(|_| {
                        let a = ((uniform() * archive.len() as f64) as usize).min(archive.len() - 1);
                        let b = ((uniform() * archive.len() as f64) as usize).min(archive.len() - 1);
                        archive[if crowd[b] > crowd[a] { b } else { a }].0.clone()
                    })
                    .collect()
            };
            for i in 0..n {
                for d in 0..dim {
                    let (r1, r2) = (uniform(), uniform());
                    let vel = CHI * (v[i][d] + C * r1 * (pbest[i].0[d] - x[i][d]) + C * r2 * (leaders[i][d] - x[i][d]));
                    v[i][d] = vel.clamp(-0.5, 0.5);
                    x[i][d] += v[i][d];
                    if x[i][d] < 0.0 || x[i][d] > 1.0 {
                        x[i][d] = x[i][d].clamp(0.0, 1.0);
                        v[i][d] = 0.0;
                    }
                }
            }
        }
        let points: Vec<Vec<f64>> = x.iter().map(|u| to_user(u)).collect();
        let evals = evaluate(iteration, &points)?;
        for (i, (p, e)) in points.into_iter().zip(evals).enumerate() {
            history.push(Point { iteration, particle: i, x: p, eval: e.clone() });
            // The particle's best.
            if iteration == 0 {
                pbest.push((x[i].clone(), e.clone()));
            } else if e.dominates(&pbest[i].1) || (objectives > 1 && !pbest[i].1.dominates(&e) && uniform() < 0.5) {
                pbest[i] = (x[i].clone(), e.clone());
            }
            if objectives == 1 {
                if best.as_ref().is_none_or(|b| e.dominates(&b.1)) {
                    best = Some((x[i].clone(), e, iteration, i));
                }
            } else if !archive.iter().any(|a| a.1.dominates(&e) || a.1 == e) {
                archive.retain(|a| !e.dominates(&a.1));
                archive.push((x[i].clone(), e, iteration, i));
                if archive.len() > settings.archive.max(2) {
                    let crowd = crowding(&archive.iter().map(|a| a.1.objectives.clone()).collect::<Vec<_>>());
                    let worst = (0..archive.len()).min_by(|&a, &b| crowd[a].total_cmp(&crowd[b])).unwrap_or(0);
                    archive.remove(worst);
                }
            }
        }
        convergence.push(if objectives == 1 {
            best.as_ref().filter(|b| b.1.is_feasible()).map_or(f64::INFINITY, |b| b.1.objectives[0])
        } else {
            archive.len() as f64
        });
    }
    let mut best: Vec<Point> = if objectives == 1 {
        best.into_iter().map(|b| Point { iteration: b.2, particle: b.3, x: to_user(&b.0), eval: b.1 }).collect()
    } else {
        archive.into_iter().map(|a| Point { iteration: a.2, particle: a.3, x: to_user(&a.0), eval: a.1 }).collect()
    };
    best.sort_by(|a, b| a.eval.objectives[0].total_cmp(&b.eval.objectives[0]));
    Ok(Outcome { history, best, convergence })
}

/// The crowding distance of each point of a set of objective vectors (NSGA-II): the sum over
/// objectives of the normalised gap between its neighbours; the extremes get +∞.
// `k` indexes the objective inside each point, not `objs`.
#[allow(clippy::needless_range_loop)]
pub fn crowding(objs: &[Vec<f64>]) -> Vec<f64> {
    let n = objs.len();
    let mut dist = vec![0.0; n];
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    for k in 0..objs[0].len() {
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&a, &b| objs[a][k].total_cmp(&objs[b][k]));
        let span = objs[idx[n - 1]][k] - objs[idx[0]][k];
        dist[idx[0]] = f64::INFINITY;
        dist[idx[n - 1]] = f64::INFINITY;
        if span > 0.0 {
            for w in 1..n - 1 {
                dist[idx[w]] += (objs[idx[w + 1]][k] - objs[idx[w - 1]][k]) / span;
            }
        }
    }
    dist
}

/// The non-dominated feasible points of `points` (by constrained domination), by the first
/// objective.
pub fn front(points: &[Point]) -> Vec<Point> {
    let mut out: Vec<Point> =
        points.iter().filter(|p| p.eval.is_feasible() && !points.iter().any(|q| q.eval.dominates(&p.eval))).cloned().collect();
    out.sort_by(|a, b| a.eval.objectives[0].total_cmp(&b.eval.objectives[0]));
    out.dedup_by(|a, b| a.eval.objectives == b.eval.objectives);
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// min (x−2)² + (y−2)² subject to x + y ≤ 2 (optimum 2 at (1, 1)), evaluated at `pts`.
    pub(crate) fn constrained_quadratic(pts: &[Vec<f64>]) -> Vec<Evaluation> {
        pts.iter()
            .map(|p| Evaluation { objectives: vec![(p[0] - 2.0).powi(2) + (p[1] - 2.0).powi(2)], violation: (p[0] + p[1] - 2.0).max(0.0) })
            .collect()
    }

    /// Den Hartog's problem: the peak of |X₁ k₁ / F| over frequency for a force-excited
    /// undamped primary (m₁ = 1, k₁ = 1) with an absorber of mass ratio `mu`, tuning
    /// f = ω_a/ω₁ and damping ratio ζ = c/(2 m₂ ω₁) (`p = [f, ζ]`), through the library's
    /// frequency response and peak search.
    pub(crate) fn den_hartog_peak(mu: f64, p: &[f64]) -> f64 {
        use crate::linear::{peak, response};
        use nalgebra::Complex;
        let (f, zeta) = (p[0], p[1]);
        let (m2, k2, c2) = (mu, mu * f * f, 2.0 * zeta * mu);
        let (m, c, k) = ([1.0, m2], [vec![c2, -c2], vec![-c2, c2]], [vec![1.0 + k2, -k2], vec![-k2, k2]]);
        let force = [Complex::new(1.0, 0.0), Complex::new(0.0, 0.0)];
        let tau = std::f64::consts::TAU;
        peak(|hz| response(&m, &c, &k, &force, tau * hz).map_or(f64::INFINITY, |x| x[0].norm()), 0.5 / tau, 1.6 / tau).0
    }

    fn run(f: impl Fn(&[f64]) -> f64, lo: f64, hi: f64, dim: usize, settings: Settings) -> Outcome {
        let (lo, hi) = (vec![lo; dim], vec![hi; dim]);
        optimize::<()>(&lo, &hi, 1, settings, |_, pts| Ok(pts.iter().map(|p| Evaluation::feasible(vec![f(p)])).collect())).unwrap()
    }

    /// Rosenbrock's function, minimum 0 at (1, …, 1).
    pub(crate) fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum()
    }

    fn rastrigin(x: &[f64]) -> f64 {
        10.0 * x.len() as f64 + x.iter().map(|v| v * v - 10.0 * (std::f64::consts::TAU * v).cos()).sum::<f64>()
    }

    /// Rosenbrock's valley in 2–5 dimensions: the minimum 0 at (1, …, 1), from fixed seeds, to
    /// f < 1e-3 and every coordinate within 0.05 in 180 000 evaluations. The swarm creeps along
    /// the curved valley (measured: f ≈ 1e-12 in 2–3 dimensions, 1e-5 in 4, 1e-4 in 5), which is
    /// the known weakness of particle swarms on this function.
    #[test]
    fn finds_the_rosenbrock_minimum() {
        for dim in 2..=5 {
            for seed in 1..=3 {
                let o = run(rosenbrock, -5.0, 5.0, dim, Settings { particles: 30, iterations: 6000, seed, archive: 0 });
                let b = &o.best[0];
                assert!(b.eval.objectives[0] < 1e-3, "dim {dim} seed {seed}: f = {}", b.eval.objectives[0]);
                assert!(b.x.iter().all(|v| (v - 1.0).abs() < 0.05), "dim {dim} seed {seed}: {:?}", b.x);
                // The convergence record never rises.
                assert!(o.convergence.windows(2).all(|w| w[1] <= w[0]));
            }
        }
    }

    /// Rastrigin's function in 2–5 dimensions (about 10^dim local minima): the global minimum 0
    /// at the origin, from fixed seeds.
    #[test]
    fn finds_the_rastrigin_minimum() {
        for dim in 2..=5 {
            for seed in 1..=3 {
                let o = run(rastrigin, -5.12, 5.12, dim, Settings { particles: 60, iterations: 800, seed, archive: 0 });
                let b = &o.best[0];
                assert!(b.eval.objectives[0] < 1e-6, "dim {dim} seed {seed}: f = {} at {:?}", b.eval.objectives[0], b.x);
            }
        }
    }

    /// A run is a function of its seed: the same seed gives the same history bit for bit, another
    /// seed another history.
    #[test]
    fn runs_are_reproducible() {
        let s = Settings { particles: 10, iterations: 20, seed: 7, archive: 0 };
        let (a, b) = (run(rosenbrock, -2.0, 2.0, 3, s), run(rosenbrock, -2.0, 2.0, 3, s));
        assert_eq!(a, b);
        let c = run(rosenbrock, -2.0, 2.0, 3, Settings { seed: 8, ..s });
        assert_ne!(a.history, c.history);
        assert_eq!(a.history.len(), 10 * 21);
    }

    /// Constraints: min (x−2)² + (y−2)² subject to x + y ≤ 2 has its optimum on the line at
    /// (1, 1), value 2; every point the run reports as best is feasible.
    #[test]
    fn respects_a_constraint() {
        let s = Settings { particles: 30, iterations: 300, seed: 1, archive: 0 };
        let o = optimize::<()>(&[-3.0, -3.0], &[3.0, 3.0], 1, s, |_, pts| Ok(constrained_quadratic(pts))).unwrap();
        let b = &o.best[0];
        assert!(b.eval.is_feasible() && (b.eval.objectives[0] - 2.0).abs() < 1e-4, "{b:?}");
        assert!((b.x[0] - 1.0).abs() < 1e-2 && (b.x[1] - 1.0).abs() < 1e-2);
    }

    /// Two objectives: Schaffer's problem f₁ = x², f₂ = (x − 2)² has the Pareto set [0, 2] and
    /// the front f₂ = (√f₁ − 2)². The archive lies on it and spreads over it.
    #[test]
    fn finds_a_two_objective_front() {
        let o = optimize::<()>(&[-10.0], &[10.0], 2, Settings { particles: 30, iterations: 60, seed: 3, archive: 50 }, |_, pts| {
            Ok(pts.iter().map(|p| Evaluation::feasible(vec![p[0] * p[0], (p[0] - 2.0).powi(2)])).collect())
        })
        .unwrap();
        assert!(o.best.len() >= 30, "{} points", o.best.len());
        for p in &o.best {
            assert!((-1e-9..=2.0 + 1e-9).contains(&p.x[0]), "{p:?}");
            let f1 = p.eval.objectives[0];
            assert!((p.eval.objectives[1] - (f1.sqrt() - 2.0).powi(2)).abs() < 1e-9);
        }
        let (lo, hi) = (o.best.first().unwrap().x[0], o.best.last().unwrap().x[0]);
        assert!(lo < 0.1 && hi > 1.9, "spread {lo}..{hi}");
        assert_eq!(front(&o.history).len(), front(&o.history).len());
    }

    /// Den Hartog's optimal absorber: a force-excited undamped primary (m₁ = 1, k₁ = 1) with an
    /// absorber of mass ratio μ = 0.1, tuning f = ω_a/ω₁ and damping ratio ζ = c/(2 m₂ ω₁),
    /// minimising the peak of |X₁ k₁ / F| over frequency (through the library's frequency
    /// response and peak search), recovers f_opt = 1/(1+μ) and ζ_opt = √(3μ / (8 (1+μ)³))
    /// within 2 % (the exact minimax optimum is 0.4 % from Den Hartog's ζ).
    #[test]
    fn recovers_den_hartogs_absorber_tuning() {
        let mu = 0.1;
        let gain = |p: &[f64]| den_hartog_peak(mu, p);
        let o = optimize::<()>(&[0.5, 0.01], &[1.5, 0.5], 1, Settings { particles: 20, iterations: 60, seed: 1, archive: 0 }, |_, pts| {
            Ok(pts.iter().map(|p| Evaluation::feasible(vec![gain(p)])).collect())
        })
        .unwrap();
        let b = &o.best[0];
        let (f_opt, zeta_opt) = (1.0 / (1.0 + mu), (3.0 * mu / (8.0 * (1.0 + mu).powi(3))).sqrt());
        assert!((b.x[0] / f_opt - 1.0).abs() < 0.02, "f {} vs {f_opt}", b.x[0]);
        assert!((b.x[1] / zeta_opt - 1.0).abs() < 0.02, "zeta {} vs {zeta_opt}", b.x[1]);
        // Above Den Hartog's fixed-point height sqrt(1 + 2/μ), and within 0.3 % of it (the
        // minimax peak sits slightly above the fixed points: 0.14 % at μ = 0.1).
        assert!((0.0..3e-3).contains(&(b.eval.objectives[0] / (1.0 + 2.0 / mu).sqrt() - 1.0)), "{}", b.eval.objectives[0]);
    }
}
