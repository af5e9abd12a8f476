//! Designs of experiments for sweeps: points in the unit cube by plain Monte Carlo, a Latin
//! hypercube, a Sobol sequence or a Halton sequence, mapped to parameter values through each
//! parameter's distribution.
//!
//! - **random**: point i from its own ChaCha8 stream (seed, i), so the first n points of a
//!   sample of N > n are the sample of n.
//! - **lhs**: each parameter's n strata hold exactly one point each, at a uniform position inside
//!   its stratum; a Latin hypercube of another n is another design (no prefix property).
//! - **sobol**: the sequence of Joe and Kuo's direction numbers (`new-joe-kuo-6.21201`, up to 26
//!   dimensions) in Gray-code order, as SciPy's `qmc.Sobol(scramble=False)` gives it;
//!   `scramble = true` (the default) applies Matoušek's random linear matrix scramble and a
//!   digital shift, seeded, which keeps the prefix property. Use n a power of 2.
//! - **halton**: the radical inverses of i in the first primes, from i = 0 (SciPy's
//!   `qmc.Halton(scramble=False)`).
//!
//! Distributions: `uniform(lo, hi)`, `normal(mu, sigma)` and `lognormal(mu, sigma)` (of the
//! logarithm), both truncated to the parameter's valid range by inverse-CDF sampling of the
//! truncated law, and `discrete([a, b, ...])`, each value with equal probability.
//!
//! Each distribution is checked against the parameter's range before any point is drawn
//! ([`Dist::check`]): a uniform's bounds and a discrete's values must lie inside it; a normal or
//! lognormal must have at least half its mass inside (else the truncated law piles up at a bound,
//! e.g. `normal(100, 1)` on a range ±0.95 would make every sample 0.95), and a lognormal needs a
//! range with positive values. A value rounds back into the range when the arithmetic lands a
//! hair outside (exp(ln 1000) = 999.9999999999998).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::error::{Error, Result};

/// How the unit-cube points are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Plain Monte Carlo.
    Random,
    /// Latin hypercube.
    Lhs,
    /// Sobol sequence, scrambled or not.
    Sobol {
        /// Linear matrix scramble with a digital shift.
        scramble: bool,
    },
    /// Halton sequence.
    Halton,
}

impl Method {
    /// Parses `random`, `lhs`, `sobol` or `halton` (`scramble` applies to Sobol).
    pub fn parse(name: &str, scramble: bool) -> Result<Self> {
        match name {
            "random" => Ok(Method::Random),
            "lhs" => Ok(Method::Lhs),
            "sobol" => Ok(Method::Sobol { scramble }),
            "halton" => Ok(Method::Halton),
            other => Err(Error::Input(format!(
                "invalid sweep: sample.method = \"{other}\": expected random, lhs, sobol, halton, saltelli or morris"
            ))),
        }
    }
}

/// Joe–Kuo direction numbers for dimensions 2..=26: (s, a, m_1..m_s).
const JOE_KUO: [(u32, u32, &[u32]); 25] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
];

/// The most dimensions a Sobol sample has.
pub const SOBOL_MAX_DIM: usize = JOE_KUO.len() + 1;
const BITS: u32 = 32;

/// The 32 direction numbers V_k = v_k · 2³² of Sobol dimension `j` (0-based).
fn directions(j: usize) -> [u32; BITS as usize] {
    let mut v = [0u32; BITS as usize];
    if j == 0 {
        for (k, x) in v.iter_mut().enumerate() {
            *x = 1 << (BITS - 1 - k as u32);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[j - 1];
    let s = s as usize;
    for k in 0..BITS as usize {
        v[k] = if k < s {
            m[k] << (BITS - 1 - k as u32)
        } else {
            let mut x = v[k - s] ^ (v[k - s] >> s);
            for l in 1..s {
                if (a >> (s - 1 - l)) & 1 == 1 {
                    x ^= v[k - l];
                }
            }
            x
        };
    }
    v
}

/// A random lower-triangular binary matrix with a unit diagonal applied to each direction number
/// (bit 31 is the first binary digit), and a random digital shift.
fn scramble(v: &mut [u32; BITS as usize], rng: &mut ChaCha8Rng) -> u32 {
    // Row r of L (acting on digits, most significant first) has ones on the diagonal and
    // random bits left of it (the more significant digits).
    let rows: Vec<u32> = (0..BITS)
        .map(|r| {
            let diag = 1u32 << (BITS - 1 - r);
            let above = if r == 0 { 0 } else { rng.next_u32() & !((1u64 << (BITS - r)) as u32).wrapping_sub(1) };
            diag | above
        })
        .collect();
    for x in v.iter_mut() {
        let mut y = 0u32;
        for (r, row) in rows.iter().enumerate() {
            if (row & *x).count_ones() % 2 == 1 {
                y |= 1 << (BITS - 1 - r as u32);
            }
        }
        *x = y;
    }
    rng.next_u32()
}

const PRIMES: [u64; 26] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97, 101];

fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let (mut f, mut x) = (1.0 / base as f64, 0.0);
    while i > 0 {
        x += f * (i % base) as f64;
        i /= base;
        f /= base as f64;
    }
    x
}

/// `n` points of the `d`-dimensional unit cube by `method`, seeded with `seed`.
pub fn unit_points(method: Method, n: usize, d: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
    match method {
        Method::Random => Ok((0..n)
            .map(|i| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(i as u64);
                (0..d).map(|_| (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)).collect()
            })
            .collect()),
        Method::Lhs => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut pts = vec![vec![0.0; d]; n];
            for j in 0..d {
                // A uniform random permutation of the strata (Fisher–Yates).
                let mut perm: Vec<usize> = (0..n).collect();
                for i in (1..n).rev() {
                    let k = (rng.next_u64() % (i as u64 + 1)) as usize;
                    perm.swap(i, k);
                }
                for (i, p) in pts.iter_mut().enumerate() {
                    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                    p[j] = (perm[i] as f64 + u) / n as f64;
                }
            }
            Ok(pts)
        }
        Method::Sobol { scramble: scrambled } => {
            if d > SOBOL_MAX_DIM {
                return Err(Error::Input(format!("invalid sweep: a Sobol sample has at most {SOBOL_MAX_DIM} parameters, not {d}")));
            }
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let dims: Vec<([u32; BITS as usize], u32)> = (0..d)
                .map(|j| {
                    let mut v = directions(j);
                    let shift = if scrambled { scramble(&mut v, &mut rng) } else { 0 };
                    (v, shift)
                })
                .collect();
            Ok((0..n)
                .map(|i| {
                    let g = (i ^ (i >> 1)) as u64;
                    dims.iter()
                        .map(|(v, shift)| {
                            let mut x = *shift;
                            for (k, vk) in v.iter().enumerate() {
                                if (g >> k) & 1 == 1 {
                                    x ^= vk;
                                }
                            }
                            x as f64 / (1u64 << BITS) as f64
                        })
                        .collect()
                })
                .collect())
        }
        Method::Halton => {
            if d > PRIMES.len() {
                return Err(Error::Input(format!("invalid sweep: a Halton sample has at most {} parameters, not {d}", PRIMES.len())));
            }
            Ok((0..n).map(|i| PRIMES[..d].iter().map(|&p| radical_inverse(i as u64, p)).collect()).collect())
        }
    }
}

/// A parameter's distribution.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Uniform on \[lo, hi\].
    Uniform(f64, f64),
    /// Normal(μ, σ), truncated to the valid range.
    Normal(f64, f64),
    /// exp of Normal(μ, σ), truncated to the valid range.
    LogNormal(f64, f64),
    /// One of these values, each equally likely.
    Discrete(Vec<toml::Value>),
}

impl Dist {
    /// Parses `uniform(lo, hi)`, `normal(mu, sigma)`, `lognormal(mu, sigma)` or
    /// `discrete([a, b, ...])`; `path` names the parameter in errors.
    pub fn parse(path: &str, text: &str) -> Result<Self> {
        let bad = |why: &str| {
            Error::Input(format!(
                "invalid sweep: sample.\"{path}\" = \"{text}\": {why}; expected uniform(lo, hi), normal(mu, sigma), lognormal(mu, sigma) or discrete([a, b, ...])"
            ))
        };
        let t = text.trim();
        let (name, rest) = t.split_once('(').ok_or_else(|| bad("no distribution"))?;
        let (args, after) = rest.rsplit_once(')').ok_or_else(|| bad("no closing `)`"))?;
        if !after.trim().is_empty() {
            return Err(bad(&format!("text after the closing `)`: `{}`", after.trim())));
        }
        if name.trim() == "discrete" {
            let v: toml::Table = toml::from_str(&format!("v = {args}")).map_err(|_| bad("the values are not a TOML array"))?;
            return match v.get("v") {
                Some(toml::Value::Array(a)) if !a.is_empty() => Ok(Dist::Discrete(a.clone())),
                _ => Err(bad("discrete needs a non-empty array")),
            };
        }
        let nums: Vec<f64> = args
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad("the arguments are not numbers"))?;
        let [a, b] = nums[..] else { return Err(bad("two arguments are needed")) };
        if !(a.is_finite() && b.is_finite()) {
            return Err(bad("the arguments must be finite"));
        }
        match name.trim() {
            "uniform" if a < b => Ok(Dist::Uniform(a, b)),
            "uniform" => Err(bad("lo must be below hi")),
            "normal" if b > 0.0 => Ok(Dist::Normal(a, b)),
            "lognormal" if b > 0.0 => Ok(Dist::LogNormal(a, b)),
            "normal" | "lognormal" => Err(bad("sigma must be > 0")),
            _ => Err(bad("an unknown distribution")),
        }
    }

    /// Checks the distribution against the parameter `path`'s valid range `[lo, hi]` (infinite
    /// where unbounded; `unit` its unit) before sampling (module docs); `text` is how the sweep
    /// wrote it.
    pub fn check(&self, path: &str, text: &str, (lo, hi): (f64, f64), unit: &str) -> Result<()> {
        let u = if unit.is_empty() || unit == "-" { String::new() } else { format!(" {unit}") };
        let range = match (lo.is_finite(), hi.is_finite()) {
            (true, true) => format!("[{lo}, {hi}]{u}"),
            (true, false) if lo == f64::MIN_POSITIVE => format!("> 0{u}"),
            (true, false) => format!(">= {lo}{u}"),
            (false, true) => format!("<= {hi}{u}"),
            (false, false) => "any number".to_string(),
        };
        let bad = |why: String| Error::Input(format!("invalid sweep: sample.\"{path}\" = \"{text}\": {why}"));
        // The share of a normal (μ, σ) inside [a, b].
        let inside = |m: f64, s: f64, a: f64, b: f64| {
            let cdf = |x: f64| {
                if x == f64::INFINITY {
                    1.0
                } else if x == f64::NEG_INFINITY {
                    0.0
                } else {
                    phi((x - m) / s)
                }
            };
            cdf(b) - cdf(a)
        };
        let share = match self {
            Dist::Uniform(a, b) => {
                if *a < lo || *b > hi {
                    return Err(bad(format!("the bounds reach outside the parameter's range {range}; give bounds inside it")));
                }
                return Ok(());
            }
            Dist::Discrete(values) => {
                for v in values {
                    let x = match v {
                        toml::Value::Float(x) => *x,
                        toml::Value::Integer(i) => *i as f64,
                        _ => continue,
                    };
                    if !(x >= lo && x <= hi) {
                        return Err(bad(format!("the value {v} is outside the parameter's range {range}")));
                    }
                }
                return Ok(());
            }
            Dist::Normal(m, s) => inside(*m, *s, lo, hi),
            Dist::LogNormal(m, s) => {
                if hi <= 0.0 {
                    return Err(bad(format!(
                        "a lognormal's values are positive, and the parameter's range {range} has none; use normal or uniform"
                    )));
                }
                let l = if lo > 0.0 { lo.ln() } else { f64::NEG_INFINITY };
                let h = if hi.is_finite() { hi.ln() } else { f64::INFINITY };
                inside(*m, *s, l, h)
            }
        };
        if share.is_nan() || share < 0.5 {
            return Err(bad(format!(
                "only {:.3} % of its mass lies in the parameter's range {range} (at least 50 % is needed): the truncated law would pile \
                 up at a bound. Give a distribution centred inside the range (a lognormal's mu is the mean of the logarithm)",
                100.0 * share.max(0.0)
            )));
        }
        Ok(())
    }

    /// The value at unit-cube coordinate `u` ∈ \[0, 1), within `[lo, hi]` (the parameter's
    /// valid range; infinite where unbounded).
    pub fn value(&self, u: f64, (lo, hi): (f64, f64)) -> toml::Value {
        let truncated = |m: f64, s: f64, lo: f64, hi: f64| {
            // Inverse CDF of the normal truncated to [lo, hi].
            let (pa, pb) = (phi((lo - m) / s), phi((hi - m) / s));
            let p = (pa + u * (pb - pa)).clamp(1e-300, 1.0 - 1e-16);
            (m + s * phi_inv(p)).clamp(lo, hi)
        };
        match self {
            // Rounded back into the range when the arithmetic lands a hair outside.
            Dist::Uniform(a, b) => toml::Value::Float((a + u * (b - a)).clamp(lo, hi)),
            Dist::Normal(m, s) => toml::Value::Float(truncated(*m, *s, lo, hi)),
            Dist::LogNormal(m, s) => {
                let (l, h) = (if lo > 0.0 { lo.ln() } else { f64::NEG_INFINITY }, if hi.is_finite() { hi.ln() } else { f64::INFINITY });
                toml::Value::Float(truncated(*m, *s, l, h).exp().clamp(lo, hi))
            }
            Dist::Discrete(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)].clone(),
        }
    }
}

/// Φ, the standard normal CDF, through erfc (to about 1e-15).
pub fn phi(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// erfc: 1 − erf by erf's Taylor series below 2, Lentz's evaluation of the continued fraction
/// above, both to double precision.
fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        // erf by its Taylor series: erf(x) = 2/√π Σ (−1)^n x^(2n+1) / (n! (2n+1)).
        let (mut sum, mut term, x2) = (x, x, x * x);
        let mut n = 0.0;
        while term.abs() > 1e-17 * sum.abs() {
            n += 1.0;
            term *= -x2 / n;
            sum += term / (2.0 * n + 1.0);
        }
        1.0 - 2.0 / std::f64::consts::PI.sqrt() * sum
    } else {
        // Lentz's continued fraction: erfc(x) = e^{−x²}/√π · 1/(x + 1/2/(x + 1/(x + 3/2/(x + ...)))).
        let tiny = 1e-300;
        let (mut f, mut c, mut d) = (x, x, 0.0);
        for k in 1..300 {
            let a = k as f64 / 2.0;
            d = x + a * d;
            d = if d.abs() < tiny { tiny } else { d };
            c = x + a / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = c * d;
            f *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (-x * x).exp() / std::f64::consts::PI.sqrt() / f
    }
}

/// Φ⁻¹ by Acklam's rational approximation refined by one Halley step on Φ.
#[allow(clippy::excessive_precision)] // Acklam's published coefficients, as published
pub fn phi_inv(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383577518672690e+02,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] =
        [-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02, 6.680131188771972e+01, -1.328068155288572e+01];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5]) / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // Halley's step: e = Φ(x) − p, u = e √(2π) e^{x²/2}.
    let e = phi(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (x * x / 2.0).exp();
    x - u / (1.0 + x * u / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_latin_hypercube_puts_one_point_in_each_stratum() {
        let n = 50;
        let pts = unit_points(Method::Lhs, n, 4, 7).unwrap();
        for j in 0..4 {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[j] * n as f64) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>(), "dimension {j}");
        }
    }

    #[test]
    fn the_sobol_and_halton_sequences_start_as_published() {
        // Unscrambled Sobol, Gray-code order (SciPy's qmc.Sobol(d=3, scramble=False)): 0, ½,
        // then (¾, ¼, ¼), (¼, ¾, ¾), ...
        let s = unit_points(Method::Sobol { scramble: false }, 4, 3, 0).unwrap();
        assert_eq!(s, vec![vec![0.0, 0.0, 0.0], vec![0.5, 0.5, 0.5], vec![0.75, 0.25, 0.25], vec![0.25, 0.75, 0.75]]);
        let h = unit_points(Method::Halton, 4, 2, 0).unwrap();
        assert_eq!(h[1], vec![0.5, 1.0 / 3.0]);
        assert_eq!(h[3], vec![0.75, 1.0 / 9.0]);
    }

    #[test]
    fn samples_grow_by_their_prefix() {
        for m in [Method::Random, Method::Sobol { scramble: true }, Method::Halton] {
            let (a, b) = (unit_points(m, 64, 3, 5).unwrap(), unit_points(m, 128, 3, 5).unwrap());
            assert_eq!(a[..], b[..64], "{m:?}");
        }
        // A scrambled Sobol point set of 2^k is still one point per elementary interval of
        // each coordinate: its 1-D projections are stratified.
        let s = unit_points(Method::Sobol { scramble: true }, 64, 5, 11).unwrap();
        for j in 0..5 {
            let mut strata: Vec<usize> = s.iter().map(|p| (p[j] * 64.0) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..64).collect::<Vec<_>>(), "dimension {j}");
        }
    }

    #[test]
    fn the_normal_quantiles_are_the_tabulated_ones() {
        // Standard normal table values.
        assert!((phi(1.959963984540054) - 0.975).abs() < 1e-15);
        assert!((phi(-3.0) - 0.0013498980316301).abs() < 1e-15);
        assert!((phi_inv(0.975) - 1.959963984540054).abs() < 1e-13);
        assert!((phi_inv(1e-10) + 6.361340902404056).abs() < 1e-10);
        // A normal truncated to [0, 1] stays inside it, and its median is the untruncated
        // median when the truncation is symmetric.
        let d = Dist::parse("x", "normal(0.5, 2)").unwrap();
        assert_eq!(d.value(0.5, (0.0, 1.0)).as_float().unwrap(), 0.5);
        for u in [0.0, 1e-9, 0.3, 0.999_999] {
            let v = d.value(u, (0.0, 1.0)).as_float().unwrap();
            assert!((0.0..=1.0).contains(&v), "{v}");
        }
        assert!(Dist::parse("x", "uniform(2, 1)").is_err() && Dist::parse("x", "beta(1, 2)").is_err());
        assert_eq!(Dist::parse("x", "discrete([1, 2, 4])").unwrap().value(0.99, (0.0, 9.0)), toml::Value::Integer(4));
    }

    /// Distributions are checked against the range before sampling: mostly outside (normal(100, 1)
    /// on ±0.95: every sample would be 0.95), a lognormal on a range without positive values (NaN
    /// before), a normal on a positive-only parameter centred below 0, a uniform or a discrete
    /// value past a bound; a lognormal at its bound rounds back inside (exp(ln 1000) is
    /// 999.9999999999998).
    #[test]
    fn distributions_are_checked_against_the_range_and_values_stay_inside() {
        let check = |text: &str, range: (f64, f64)| Dist::parse("p", text).unwrap().check("p", text, range, "m");
        let e = check("normal(100, 1)", (-0.95, 0.95)).unwrap_err().to_string();
        assert!(e.contains("only 0.000 % of its mass") && e.contains("[-0.95, 0.95] m"), "{e}");
        let e = check("lognormal(0, 1)", (-5.0, -1.0)).unwrap_err().to_string();
        assert!(e.contains("has none"), "{e}");
        let e = check("normal(-5, 1)", (f64::MIN_POSITIVE, f64::INFINITY)).unwrap_err().to_string();
        assert!(e.contains("> 0 m"), "{e}");
        assert!(check("uniform(0, 2)", (0.0, 1.0)).unwrap_err().to_string().contains("reach outside"));
        assert!(check("discrete([0.5, 3])", (0.0, 1.0)).unwrap_err().to_string().contains("the value 3 is outside"));
        // Half or more inside is accepted: normal(0.9, 0.1) on ±0.95 has Φ(0.5) = 69 %; lognormal
        // (-1, 0.5) on ±0.95 (its median 0.37) Φ(1.9) = 97 %; lognormal(0, 1) there has Φ(−0.05) = 48 %.
        assert!(check("normal(0.9, 0.1)", (-0.95, 0.95)).is_ok() && check("lognormal(-1, 0.5)", (-0.95, 0.95)).is_ok());
        assert!(check("lognormal(0, 1)", (-0.95, 0.95)).unwrap_err().to_string().contains("only 47.9"));
        assert!(check("normal(332, 30)", (f64::MIN_POSITIVE, f64::INFINITY)).is_ok());
        // At the lower bound a lognormal rounds back in.
        let d = Dist::parse("k", "lognormal(6.907755278982137, 0.5)").unwrap();
        let lo = 1000.0;
        for u in [0.0, 1e-12, 0.5] {
            let toml::Value::Float(v) = d.value(u, (lo, 1e9)) else { panic!() };
            assert!(v >= lo, "{v}");
        }
    }

    #[test]
    fn the_unscrambled_sequences_are_scipy_s() {
        // Reference: SciPy 1.17.1, qmc.Sobol(d=26, scramble=False).random(1024) and
        // qmc.Halton(d=26, scramble=False).random(200). The Sobol checksum is Σ k_ij (31 i + j + 1)
        // mod 2⁶⁴ over the exact binary values x_ij = k_ij / 2³².
        let s = unit_points(Method::Sobol { scramble: false }, 1024, 26, 0).unwrap();
        let mut chk: u64 = 0;
        for (i, p) in s.iter().enumerate() {
            for (j, x) in p.iter().enumerate() {
                chk = chk.wrapping_add(((x * 4_294_967_296.0) as u64).wrapping_mul(i as u64 * 31 + j as u64 + 1));
            }
        }
        assert_eq!(chk, 907_344_044_944_785_408);
        assert_eq!((s[1023][25], s[5][20]), (0.3759765625, 0.625));
        let h = unit_points(Method::Halton, 200, 26, 0).unwrap();
        let sum: f64 = h.iter().flatten().sum();
        assert!((sum - 2461.100780635898).abs() < 1e-9, "{sum}");
        assert!((h[199][25] - 0.9703950593079109).abs() < 1e-15);
    }
}
