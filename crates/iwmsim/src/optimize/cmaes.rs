//! The covariance matrix adaptation evolution strategy, CMA-ES, for one objective: the second
//! method of `iwmsim optimize` (`method = "cmaes"`), for smooth problems where a swarm creeps.
//!
//! The (μ/μ_w, λ)-CMA-ES with rank-one and rank-μ updates and cumulative step-size adaptation,
//! with the default constants of Hansen's tutorial ("The CMA Evolution Strategy: A Tutorial",
//! 2016, Table 1): λ offspring (the `particles` setting), μ = ⌊λ/2⌋ parents with logarithmic
//! weights, c_σ = (μ_eff + 2)/(n + μ_eff + 5), d_σ = 1 + 2 max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ,
//! c_c = (4 + μ_eff/n)/(n + 4 + 2 μ_eff/n), c₁ = 2/((n + 1.3)² + μ_eff),
//! c_μ = min(1 − c₁, 2 (μ_eff − 2 + 1/μ_eff)/((n + 2)² + μ_eff)).
//!
//! It works in coordinates scaled to the bounds, from the centre of the box with σ₀ = 0.3. An
//! offspring outside the box is evaluated at its projection onto the box, and ranked with
//! the squared distance of that projection added to its violation (so it ranks behind every
//! point inside; the box is a constraint, not a wall that would bias the covariance). The
//! ranking is Deb's feasibility rules, as in the swarm. The random numbers come from one seeded
//! ChaCha8 stream (normals by Box–Muller), so a run is reproducible bit for bit. The mean is
//! kept in the box (a clamp after each update, the step it moved counted in the evolution
//! paths), so a bound-constrained optimum is approached from both sides.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use super::pso::{Evaluation, Outcome, Point, Settings};

/// Deb's order: feasible before infeasible, infeasible by violation, feasible by objective.
fn rank(a: &Evaluation, b: &Evaluation) -> std::cmp::Ordering {
    match (a.is_feasible(), b.is_feasible()) {
        (true, false) => std::cmp::Ordering::Less,
        (false, true) => std::cmp::Ordering::Greater,
        (false, false) => a.violation.total_cmp(&b.violation),
        (true, true) => a.objectives[0].total_cmp(&b.objectives[0]),
    }
}

/// CMA-ES over the box `lo..hi` for one objective; `settings.particles` is λ and
/// `settings.iterations` the number of generations after the first. The contract of
/// `evaluate` is that of [`super::pso::optimize`].
pub fn optimize<E>(
    lo: &[f64],
    hi: &[f64],
    settings: Settings,
    mut evaluate: impl FnMut(usize, &[Vec<f64>]) -> Result<Vec<Evaluation>, E>,
) -> Result<Outcome, E> {
    let n = lo.len();
    let nf = n as f64;
    let lambda = settings.particles.max(4);
    let mu = lambda / 2;
    let raw: Vec<f64> = (0..mu).map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln()).collect();
    let sum: f64 = raw.iter().sum();
    let w: Vec<f64> = raw.iter().map(|x| x / sum).collect();
    let mu_eff = 1.0 / w.iter().map(|x| x * x).sum::<f64>();
    let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
    let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
    let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
    let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
    let c_mu = (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
    let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));

    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let mut uniform = move || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let mut spare: Option<f64> = None;
    let mut normal = move || {
        if let Some(z) = spare.take() {
            return z;
        }
        let (u1, u2) = (uniform(), uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        spare = Some(r * s);
        r * c
    };
    let to_user = |u: &[f64]| -> Vec<f64> { u.iter().enumerate().map(|(d, v)| lo[d] + v * (hi[d] - lo[d])).collect() };

    let mut mean = DVector::from_element(n, 0.5);
    let mut sigma = 0.3;
    let mut cov = DMatrix::<f64>::identity(n, n);
    let (mut p_sigma, mut p_c) = (DVector::<f64>::zeros(n), DVector::<f64>::zeros(n));
    let mut history = Vec::new();
    let mut convergence = Vec::new();
    let mut best: Option<Point> = None;

    for generation in 0..=settings.iterations {
        // Sample: x = m + σ B D z.
        let eig = SymmetricEigen::new(cov.clone());
        let d = eig.eigenvalues.map(|l| l.max(1e-300).sqrt());
        let b = eig.eigenvectors;
        let mut ys: Vec<DVector<f64>> = Vec::with_capacity(lambda);
        let mut xs: Vec<DVector<f64>> = Vec::with_capacity(lambda);
        for _ in 0..lambda {
            let z = DVector::from_fn(n, |_, _| normal());
            let y = &b * z.component_mul(&d);
            xs.push(&mean + sigma * &y);
            ys.push(y);
        }
        let projected: Vec<Vec<f64>> = xs.iter().map(|x| x.iter().map(|v| v.clamp(0.0, 1.0)).collect()).collect();
        let points: Vec<Vec<f64>> = projected.iter().map(|u| to_user(u)).collect();
        let evals = evaluate(generation, &points)?;
        let mut ranked: Vec<(usize, Evaluation)> = Vec::with_capacity(lambda);
        for (i, (p, e)) in points.into_iter().zip(evals).enumerate() {
            let point = Point { iteration: generation, particle: i, x: p, eval: e.clone() };
            if best.as_ref().is_none_or(|bp| rank(&e, &bp.eval) == std::cmp::Ordering::Less) {
                best = Some(point.clone());
            }
            history.push(point);
            // Outside the box: ranked behind with the projection's squared distance.
            let outside: f64 = xs[i].iter().zip(&projected[i]).map(|(a, b)| (a - b) * (a - b)).sum();
            let mut r = e;
            if outside > 0.0 {
                r.violation = r.violation.max(0.0) + outside;
            }
            ranked.push((i, r));
        }
        convergence.push(best.as_ref().filter(|b| b.eval.is_feasible()).map_or(f64::INFINITY, |b| b.eval.objectives[0]));
        ranked.sort_by(|a, b| rank(&a.1, &b.1).then(a.0.cmp(&b.0)));

        // Update the mean, the paths, the covariance and the step size.
        let mut y_w = DVector::<f64>::zeros(n);
        for (k, (i, _)) in ranked.iter().take(mu).enumerate() {
            y_w += w[k] * &ys[*i];
        }
        mean += sigma * &y_w;
        // The mean stays in the box, so that about half of its offspring are inside and ranked
        // by the objective when the optimum lies on a bound.
        let clamped = mean.map(|v| v.clamp(0.0, 1.0));
        let shift = (&clamped - &mean) / sigma;
        mean = clamped;
        y_w += shift;
        let c_inv_sqrt = &b * DMatrix::from_diagonal(&d.map(|x| 1.0 / x)) * b.transpose();
        p_sigma = (1.0 - c_sigma) * &p_sigma + (c_sigma * (2.0 - c_sigma) * mu_eff).sqrt() * (&c_inv_sqrt * &y_w);
        let gen1 = (generation + 1) as f64;
        let h_sigma = p_sigma.norm() / (1.0 - (1.0 - c_sigma).powf(2.0 * gen1)).sqrt() / chi_n < 1.4 + 2.0 / (nf + 1.0);
        let hs = if h_sigma { 1.0 } else { 0.0 };
        p_c = (1.0 - c_c) * &p_c + hs * (c_c * (2.0 - c_c) * mu_eff).sqrt() * &y_w;
        let mut rank_mu = DMatrix::<f64>::zeros(n, n);
        for (k, (i, _)) in ranked.iter().take(mu).enumerate() {
            rank_mu += w[k] * &ys[*i] * ys[*i].transpose();
        }
        let delta = (1.0 - hs) * c_c * (2.0 - c_c);
        cov = (1.0 - c_1 - c_mu) * &cov + c_1 * (&p_c * p_c.transpose() + delta * &cov) + c_mu * rank_mu;
        cov = 0.5 * (&cov + cov.transpose());
        sigma *= ((c_sigma / d_sigma) * (p_sigma.norm() / chi_n - 1.0)).exp();
        sigma = sigma.min(1.0);
    }
    Ok(Outcome { history, best: best.filter(|b| b.eval.is_feasible()).into_iter().collect(), convergence })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::pso::tests::rosenbrock;

    fn run(f: impl Fn(&[f64]) -> f64, lo: f64, hi: f64, dim: usize, settings: Settings) -> Outcome {
        let (lo, hi) = (vec![lo; dim], vec![hi; dim]);
        optimize::<()>(&lo, &hi, settings, |_, pts| Ok(pts.iter().map(|p| Evaluation::feasible(vec![f(p)])).collect())).unwrap()
    }

    /// Rosenbrock's valley in 2–5 dimensions, where the swarm creeps: CMA-ES reaches the
    /// minimum to f < 1e-12 from fixed seeds in at most 12 000 evaluations.
    #[test]
    fn finds_the_rosenbrock_minimum() {
        for dim in 2..=5 {
            for seed in 1..=3 {
                let o = run(rosenbrock, -5.0, 5.0, dim, Settings { particles: 12, iterations: 1000, seed, archive: 0 });
                let b = &o.best[0];
                assert!(b.eval.objectives[0] < 1e-12, "dim {dim} seed {seed}: f = {}", b.eval.objectives[0]);
                assert!(b.x.iter().all(|v| (v - 1.0).abs() < 1e-5), "dim {dim} seed {seed}: {:?}", b.x);
            }
        }
    }

    /// Den Hartog's absorber (the swarm's test problem): CMA-ES recovers f_opt = 1/(1+μ) and
    /// ζ_opt = √(3μ/(8(1+μ)³)) within 2 %, and the exact minimax optimum (f = 0.90906,
    /// ζ = 0.16859 by Nelder–Mead in SciPy) within 0.5 %.
    #[test]
    fn recovers_den_hartogs_absorber_tuning() {
        let mu = 0.1;
        let o = optimize::<()>(&[0.5, 0.01], &[1.5, 0.5], Settings { particles: 8, iterations: 80, seed: 1, archive: 0 }, |_, pts| {
            Ok(pts.iter().map(|p| Evaluation::feasible(vec![crate::optimize::pso::tests::den_hartog_peak(mu, p)])).collect())
        })
        .unwrap();
        let b = &o.best[0];
        let (f_opt, zeta_opt) = (1.0 / (1.0 + mu), (3.0 * mu / (8.0 * (1.0 + mu).powi(3))).sqrt());
        assert!((b.x[0] / f_opt - 1.0).abs() < 0.02 && (b.x[1] / zeta_opt - 1.0).abs() < 0.02, "{:?}", b.x);
        assert!((b.x[0] / 0.90906 - 1.0).abs() < 5e-3 && (b.x[1] / 0.16859 - 1.0).abs() < 5e-3, "{:?}", b.x);
    }

    /// The constrained quadratic of the swarm's test: the optimum on the constraint.
    #[test]
    fn respects_a_constraint() {
        let s = Settings { particles: 10, iterations: 200, seed: 1, archive: 0 };
        let o =
            optimize::<()>(&[-3.0, -3.0], &[3.0, 3.0], s, |_, pts| Ok(crate::optimize::pso::tests::constrained_quadratic(pts))).unwrap();
        let b = &o.best[0];
        assert!(b.eval.is_feasible() && (b.eval.objectives[0] - 2.0).abs() < 1e-4, "{b:?}");
    }

    /// A minimum on the box's edge (x = 1 on [−1, 1] for f = (x − 3)²) is found without leaving
    /// the box, and the run is a function of its seed.
    #[test]
    fn finds_an_optimum_on_the_bound_and_is_reproducible() {
        let s = Settings { particles: 8, iterations: 300, seed: 4, archive: 0 };
        let a = run(|x| (x[0] - 3.0).powi(2) + x[1] * x[1], -1.0, 1.0, 2, s);
        assert!((a.best[0].x[0] - 1.0).abs() < 1e-9 && a.best[0].x[1].abs() < 1e-4, "{:?}", a.best[0]);
        assert!(a.history.iter().all(|p| p.x.iter().all(|v| (-1.0..=1.0).contains(v))));
        let b = run(|x| (x[0] - 3.0).powi(2) + x[1] * x[1], -1.0, 1.0, 2, s);
        assert_eq!(a, b);
    }
}
