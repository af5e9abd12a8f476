//! Road: ISO 8608 random profiles generated in the spatial domain, deterministic profiles, and
//! the road slope.
//!
//! # Equations
//!
//! ISO 8608 displacement PSD, with `n` the spatial frequency \[cycles/m\], `n0 = 0.1` cycles/m and
//! waviness `w = 2`:
//!
//! ```text
//! G_d(n) = G_d(n0) · (n / n0)^(−w)
//! ```
//!
//! Harmonic superposition in space (paper Eq. 6 generalised to varying speed, E18):
//!
//! ```text
//! q(x) = Σ_{k=1..M} sqrt(2 G_d(n_k) Δn) · sin(2π n_k x + φ_k),   Δn = (n2 − n1)/M,
//! n_k = n1 + (k − ½) Δn,   φ_k ~ U(0, 2π) from a seeded ChaCha8 stream.
//! ```
//!
//! At constant speed `v` this is exactly Eq. (6) with `f = n·v` and `G_q(f) = G_d(n)/v`. The
//! variance of the profile is `σ² = Σ G_d(n_k) Δn ≈ G_d(n0) n0² (1/n1 − 1/n2)` for `w = 2`.
//!
//! The profile is generated once, lazily in fixed chunks of the grid as the vehicle advances, onto
//! a uniform grid of step `grid_step` (default 25 mm, 14 points per shortest wavelength), with
//! its exact height and slope at every grid point, and interpolated by cubic Hermite in the loop
//! (the hot loop never sums 2000 sines). The interpolant is C¹ (the slope, which drives the tire
//! damping and the road velocity `ż_r = v dq/dx`, is continuous) and its error is O(Δx⁴):
//! relative to the shortest harmonic's amplitude, `(k Δx)⁴/384 ≈ 1e-4` at the default grid. Each chunk restarts its sine recurrences from exact `sin`/`cos` values, so
//! the profile does not depend on how far ahead it was generated.
//!
//! A sweep runs many cases on the same few roads (one per seed and class). With a
//! [`RoadCache`] ([`Road::share`], which [`crate::Simulation::run_shared`] does) the chunks a run
//! generates are kept and reused by later runs on the same road (the same class, waviness, band,
//! harmonics, grid and seed, compared by their bits), so a road is summed once per study rather
//! than once per run. A reused chunk is the very array a fresh generation would produce: the
//! results do not change.
//!
//! Class levels `G_d(n0)` \[10⁻⁶ m³\]: geometric means A 16, B 64, C 256, D 1024, E 4096, F 16384,
//! G 65536, H 262144 (default), or the class upper limits, twice those.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::math::fmax;
use crate::params::{check, invalid};

/// ISO 8608 roughness class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub enum IsoClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl IsoClass {
    /// All classes, best to worst.
    pub const ALL: [IsoClass; 8] = [IsoClass::A, IsoClass::B, IsoClass::C, IsoClass::D, IsoClass::E, IsoClass::F, IsoClass::G, IsoClass::H];

    /// Geometric-mean class level G_d(n0) \[m³\] (ISO 8608).
    pub fn geometric_mean(self) -> f64 {
        let index = self as i32;
        16e-6 * 4f64.powi(index)
    }

    /// G_d(n0) \[m³\] under the chosen level convention.
    pub fn level(self, convention: IsoLevel) -> f64 {
        match convention {
            IsoLevel::GeometricMean => self.geometric_mean(),
            IsoLevel::UpperLimit => 2.0 * self.geometric_mean(),
        }
    }
}

/// Which value of the class range is used as G_d(n0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IsoLevel {
    /// The class's geometric mean (ISO 8608 table; default).
    GeometricMean,
    /// The class's upper limit (twice the geometric mean), used by many public generators.
    UpperLimit,
}

/// Reference spatial frequency of ISO 8608, n0 \[cycles/m\].
pub const N0: f64 = 0.1;

/// A road profile as given in a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProfileSpec {
    /// A perfectly flat road.
    Flat,
    /// ISO 8608 random road (module docs).
    Iso8608 {
        /// Roughness class A–H.
        #[serde(default = "default_class")]
        class: IsoClass,
        /// Class-level convention (default: geometric mean).
        #[serde(default = "default_level")]
        level: IsoLevel,
        /// n1 — lowest spatial frequency \[cycles/m\] (default: 0.011).
        #[serde(default = "default_n_min")]
        n_min: f64,
        /// n2 — highest spatial frequency \[cycles/m\] (default: 2.83).
        #[serde(default = "default_n_max")]
        n_max: f64,
        /// M — number of harmonics (default: 2000).
        #[serde(default = "default_harmonics")]
        harmonics: usize,
        /// Δx — grid step of the generated profile \[m\] (default: 0.025).
        #[serde(default = "default_grid_step")]
        grid_step: f64,
        /// Waviness w (default: 2, the ISO 8608 value).
        #[serde(default = "default_waviness")]
        waviness: f64,
    },
    /// A single raised-cosine bump: `q = h/2 (1 − cos(2π (x − x0)/L))` on `[x0, x0 + L]`.
    Bump {
        /// h — bump height \[m\] (default: 0.05).
        #[serde(default = "default_bump_height")]
        height: f64,
        /// L — bump length \[m\] (default: 0.5).
        #[serde(default = "default_bump_length")]
        length: f64,
        /// x0 — bump start, from the start of the run \[m\] (default: 5).
        #[serde(default = "default_bump_start")]
        start: f64,
    },
    /// The road height comes from outside, through the stepping API's input `road_z`
    /// (co-simulation with an external road or a test rig): held over each step, with zero slope.
    External,
    /// A sine: `q = a sin(2π x / λ)`.
    Sine {
        /// a — amplitude \[m\] (default: 0.01).
        #[serde(default = "default_sine_amplitude")]
        amplitude: f64,
        /// λ — wavelength \[m\] (default: 2).
        #[serde(default = "default_sine_wavelength")]
        wavelength: f64,
    },
}

fn default_class() -> IsoClass {
    IsoClass::A
}
fn default_level() -> IsoLevel {
    IsoLevel::GeometricMean
}
fn default_n_min() -> f64 {
    0.011
}
fn default_n_max() -> f64 {
    2.83
}
fn default_harmonics() -> usize {
    2000
}
fn default_grid_step() -> f64 {
    0.025
}
fn default_waviness() -> f64 {
    2.0
}
fn default_bump_height() -> f64 {
    0.05
}
fn default_bump_length() -> f64 {
    0.5
}
fn default_bump_start() -> f64 {
    5.0
}
fn default_sine_amplitude() -> f64 {
    0.01
}
fn default_sine_wavelength() -> f64 {
    2.0
}

impl Default for ProfileSpec {
    fn default() -> Self {
        ProfileSpec::iso(IsoClass::A)
    }
}

impl ProfileSpec {
    /// An ISO 8608 road of the given class with every other setting at its default.
    pub fn iso(class: IsoClass) -> Self {
        ProfileSpec::Iso8608 {
            class,
            level: default_level(),
            n_min: default_n_min(),
            n_max: default_n_max(),
            harmonics: default_harmonics(),
            grid_step: default_grid_step(),
            waviness: default_waviness(),
        }
    }

    /// Validates the parameters; errors name the field under `prefix` (e.g. `road.profile`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let key = |k: &str| format!("{prefix}.{k}");
        match *self {
            ProfileSpec::Flat | ProfileSpec::External => Ok(()),
            // `class` and `level` are enums: serde has already admitted only their variants.
            ProfileSpec::Iso8608 { class: _, level: _, n_min, n_max, harmonics, grid_step, waviness } => {
                check(&key("n_min"), n_min)?;
                if !(n_max.is_finite() && n_max > n_min * (1.0 + 1e-9) && n_max <= 100.0) {
                    return Err(invalid(&key("n_max"), n_max, format!("a finite number in ({n_min}, 100] cycles/m (above n_min)")));
                }
                check(&key("harmonics"), harmonics as f64)?;
                if !(grid_step.is_finite() && (1e-5..=0.1).contains(&grid_step)) {
                    return Err(invalid(&key("grid_step"), grid_step, "a finite number in [1e-5, 0.1] m"));
                }
                // Nyquist: at least 4 grid points per shortest wavelength.
                if grid_step * n_max > 0.25 {
                    return Err(invalid(
                        &key("grid_step"),
                        grid_step,
                        format!("at most 1/(4 n_max) = {} m so the shortest wavelength has 4 grid points", 0.25 / n_max),
                    ));
                }
                check(&key("waviness"), waviness)
            }
            ProfileSpec::Bump { height, length, start } => {
                check(&key("height"), height)?;
                check(&key("length"), length)?;
                check(&key("start"), start)
            }
            ProfileSpec::Sine { amplitude, wavelength } => {
                check(&key("amplitude"), amplitude)?;
                check(&key("wavelength"), wavelength)
            }
        }
    }

    /// Builds the profile; `seed` drives the random phases of an ISO road.
    pub fn build(&self, seed: u64) -> Road {
        match *self {
            ProfileSpec::Flat => Road::Flat,
            ProfileSpec::External => Road::External { z: 0.0 },
            ProfileSpec::Iso8608 { class, level, n_min, n_max, harmonics, grid_step, waviness } => {
                Road::Iso(IsoRoad::new(class.level(level), waviness, n_min, n_max, harmonics, grid_step, seed))
            }
            ProfileSpec::Bump { height, length, start } => Road::Bump { height, length, start },
            ProfileSpec::Sine { amplitude, wavelength } => Road::Sine { amplitude, wavelength },
        }
    }
}

/// A built road profile, sampled by the simulation.
#[derive(Debug, Clone)]
pub enum Road {
    /// q ≡ 0.
    Flat,
    /// ISO 8608 random road.
    Iso(IsoRoad),
    /// An external road height, set between steps ([`Road::set_external`]).
    External {
        /// z_r — the current road height \[m\].
        z: f64,
    },
    /// Raised-cosine bump.
    Bump {
        /// height \[m\]
        height: f64,
        /// length \[m\]
        length: f64,
        /// start \[m\]
        start: f64,
    },
    /// Sine profile.
    Sine {
        /// amplitude \[m\]
        amplitude: f64,
        /// wavelength \[m\]
        wavelength: f64,
    },
}

impl Road {
    /// Road height q(x) \[m\] and slope dq/dx \[–\] at position `x` \[m\]. A generated road is
    /// interpolated inside what [`Road::ensure`] has generated and summed exactly beyond it.
    #[inline(always)]
    pub fn sample(&self, x: f64) -> (f64, f64) {
        use std::f64::consts::PI;
        match self {
            Road::Flat => (0.0, 0.0),
            Road::External { z } => (*z, 0.0),
            Road::Iso(r) => r.sample(x),
            Road::Bump { height, length, start } => {
                let s = x - start;
                if s <= 0.0 || s >= *length {
                    (0.0, 0.0)
                } else {
                    let k = 2.0 * PI / length;
                    (0.5 * height * (1.0 - (k * s).cos()), 0.5 * height * k * (k * s).sin())
                }
            }
            Road::Sine { amplitude, wavelength } => {
                let k = 2.0 * PI / wavelength;
                (amplitude * (k * x).sin(), amplitude * k * (k * x).cos())
            }
        }
    }

    /// Sets the height of an external road \[m\]; false (and no change) for any other profile.
    pub fn set_external(&mut self, height: f64) -> bool {
        match self {
            Road::External { z } => {
                *z = height;
                true
            }
            _ => false,
        }
    }

    /// Makes sure the profile is generated up to position `x` \[m\] (a no-op for closed forms).
    #[inline]
    pub fn ensure(&mut self, x: f64) {
        if let Road::Iso(r) = self {
            r.ensure(x);
        }
    }

    /// Shares an ISO road's chunks with the other runs that use `cache` ([`RoadCache`]).
    pub fn share(&mut self, cache: &Arc<RoadCache>) {
        if let Road::Iso(r) = self {
            r.cache = Some(Arc::clone(cache));
        }
    }
}

/// Points per generated chunk of an ISO road.
const CHUNK: usize = 1024;

/// An ISO 8608 road generated lazily onto a uniform grid (module docs).
#[derive(Debug, Clone)]
pub struct IsoRoad {
    /// Amplitudes sqrt(2 G_d(n_k) Δn) \[m\].
    amplitude: Vec<f64>,
    /// Angular spatial frequencies 2π n_k \[rad/m\].
    wavenumber: Vec<f64>,
    /// Phases φ_k \[rad\].
    phase: Vec<f64>,
    /// Grid step \[m\].
    grid_step: f64,
    /// Heights at the grid points generated so far \[m\].
    heights: Vec<f64>,
    /// Slopes dq/dx at the grid points generated so far \[–\].
    slopes: Vec<f64>,
    /// sin(2π n_k Δx) and cos(2π n_k Δx): the per-harmonic rotation of the recurrence
    /// sin/cos(k x + φ) → sin/cos(k (x + Δx) + φ).
    sin_step: Vec<f64>,
    cos_step: Vec<f64>,
    /// The bits of the parameters that fix the harmonic set, the key of a shared chunk.
    key: Box<RoadKey>,
    /// The chunks shared with other runs, if any ([`RoadCache`]).
    cache: Option<Arc<RoadCache>>,
}

/// An ISO road's parameters by their bits: G_d(n0), waviness, n_min, n_max, harmonics, grid step
/// and seed.
type RoadKey = [u64; 7];

/// Chunks a [`RoadCache`] keeps (16 KiB each); past it the cache starts again empty.
const SHARED_CHUNKS_MAX: usize = 512;

/// ISO road chunks shared by the runs of a study (module docs), by road and chunk index: the
/// heights, then the slopes. A run whose road is given the cache ([`Road::share`]) reuses the
/// chunks an earlier run on the same road generated and keeps its own for later ones. Results
/// are identical with and without it.
#[derive(Debug, Default)]
pub struct RoadCache(Mutex<Chunks>);

/// Road chunks by road and chunk index: the heights, then the slopes.
type Chunks = HashMap<(RoadKey, usize), Arc<[f64]>>;

impl RoadCache {
    /// The number of chunks kept.
    pub fn len(&self) -> usize {
        self.0.lock().map_or(0, |c| c.len())
    }

    /// Whether none is kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn get(&self, id: &(RoadKey, usize)) -> Option<Arc<[f64]>> {
        self.0.lock().ok()?.get(id).cloned()
    }

    fn keep(&self, id: (RoadKey, usize), chunk: Arc<[f64]>) {
        if let Ok(mut c) = self.0.lock() {
            if c.len() >= SHARED_CHUNKS_MAX {
                c.clear();
            }
            c.insert(id, chunk);
        }
    }
}

impl IsoRoad {
    /// Builds the harmonic set; heights are generated on demand.
    pub fn new(g_n0: f64, waviness: f64, n_min: f64, n_max: f64, harmonics: usize, grid_step: f64, seed: u64) -> Self {
        use std::f64::consts::TAU;
        let dn = (n_max - n_min) / harmonics as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut amplitude = Vec::with_capacity(harmonics);
        let mut wavenumber = Vec::with_capacity(harmonics);
        let mut phase = Vec::with_capacity(harmonics);
        for k in 0..harmonics {
            let n = n_min + (k as f64 + 0.5) * dn;
            let g = g_n0 * (n / N0).powf(-waviness);
            amplitude.push((2.0 * g * dn).sqrt());
            wavenumber.push(TAU * n);
            // 53 random bits → uniform in [0, 1).
            let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            phase.push(TAU * u);
        }
        let sin_step = wavenumber.iter().map(|w| (w * grid_step).sin()).collect();
        let cos_step = wavenumber.iter().map(|w| (w * grid_step).cos()).collect();
        let key =
            Box::new([g_n0.to_bits(), waviness.to_bits(), n_min.to_bits(), n_max.to_bits(), harmonics as u64, grid_step.to_bits(), seed]);
        Self { amplitude, wavenumber, phase, grid_step, heights: Vec::new(), slopes: Vec::new(), sin_step, cos_step, key, cache: None }
    }

    /// Variance of the harmonic set, Σ a_k²/2 \[m²\].
    pub fn variance(&self) -> f64 {
        self.amplitude.iter().map(|a| 0.5 * a * a).sum()
    }

    /// Grid step \[m\].
    pub fn grid_step(&self) -> f64 {
        self.grid_step
    }

    /// The exact harmonic sum at `x` (slow; for tests and checks).
    pub fn exact(&self, x: f64) -> f64 {
        self.exact_with_slope(x).0
    }

    /// The exact harmonic sum and its slope at `x` \[m, –\] (slow; kept out of line so the
    /// interpolating sampler stays small enough to inline).
    #[cold]
    #[inline(never)]
    pub fn exact_with_slope(&self, x: f64) -> (f64, f64) {
        let (mut q, mut dq) = (0.0, 0.0);
        for ((a, w), p) in self.amplitude.iter().zip(&self.wavenumber).zip(&self.phase) {
            let (s, c) = (w * x + p).sin_cos();
            q += a * s;
            dq += a * w * c;
        }
        (q, dq)
    }

    /// Generates whole chunks until the grid covers `x` plus one point.
    pub fn ensure(&mut self, x: f64) {
        let needed = (x.max(0.0) / self.grid_step) as usize + 2;
        while self.heights.len() < needed {
            self.generate_chunk();
        }
    }

    /// Appends the next chunk: the cache's if it holds it, else a new one (kept in the cache,
    /// if the road has one).
    fn generate_chunk(&mut self) {
        let id = (*self.key, self.heights.len() / CHUNK);
        let Some(cache) = self.cache.clone() else { return self.compute_chunk() };
        if let Some(chunk) = cache.get(&id) {
            self.heights.extend_from_slice(&chunk[..CHUNK]);
            self.slopes.extend_from_slice(&chunk[CHUNK..]);
            return;
        }
        self.compute_chunk();
        let n = self.heights.len();
        cache.keep(id, self.heights[n - CHUNK..].iter().chain(&self.slopes[n - CHUNK..]).copied().collect());
    }

    #[allow(unsafe_code)]
    fn compute_chunk(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::wide() {
            // SAFETY: `wide()` holds only when the processor has AVX2 and FMA (detected at run
            // time), the features `generate_chunk_wide` is compiled for.
            return unsafe { self.generate_chunk_wide() };
        }
        self.generate_chunk_baseline()
    }

    /// [`IsoRoad::compute_chunk`] compiled with AVX2 and FMA (module docs of [`crate::simd`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn generate_chunk_wide(&mut self) {
        self.generate_chunk_baseline()
    }

    #[inline(always)]
    fn generate_chunk_baseline(&mut self) {
        let start = self.heights.len();
        let x0 = start as f64 * self.grid_step;
        // Blocks of harmonics run across the whole chunk: the block's recurrences are
        // independent (instruction-level parallelism) and the chunk buffer stays in L1. The
        // summation order is fixed, so the result is deterministic.
        let mut out = [0.0f64; CHUNK];
        let mut out_slope = [0.0f64; CHUNK];
        const B: usize = 8;
        let n = self.amplitude.len();
        let mut k0 = 0;
        while k0 < n {
            let m = B.min(n - k0);
            let mut sn = [0.0; B];
            let mut cs = [0.0; B];
            let mut ss = [0.0; B];
            let mut cc = [0.0; B];
            let mut a = [0.0; B];
            let mut ak = [0.0; B];
            for l in 0..m {
                // Exact values at the chunk start bound the recurrence's rounding drift.
                let arg = self.wavenumber[k0 + l] * x0 + self.phase[k0 + l];
                sn[l] = arg.sin();
                cs[l] = arg.cos();
            }
            ss[..m].copy_from_slice(&self.sin_step[k0..k0 + m]);
            cc[..m].copy_from_slice(&self.cos_step[k0..k0 + m]);
            a[..m].copy_from_slice(&self.amplitude[k0..k0 + m]);
            for l in 0..m {
                ak[l] = a[l] * self.wavenumber[k0 + l];
            }
            for (q, dq) in out.iter_mut().zip(out_slope.iter_mut()) {
                let mut sum = 0.0;
                let mut dsum = 0.0;
                for l in 0..B {
                    sum += a[l] * sn[l];
                    dsum += ak[l] * cs[l];
                    let next_sin = sn[l] * cc[l] + cs[l] * ss[l];
                    cs[l] = cs[l] * cc[l] - sn[l] * ss[l];
                    sn[l] = next_sin;
                }
                *q += sum;
                *dq += dsum;
            }
            k0 += m;
        }
        self.heights.extend_from_slice(&out);
        self.slopes.extend_from_slice(&out_slope);
    }

    /// Heights generated so far \[m\] at x = i·grid_step.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    #[inline(always)]
    fn sample(&self, x: f64) -> (f64, f64) {
        let u = fmax(x, 0.0) / self.grid_step;
        let i = u as usize;
        let n = self.heights.len();
        if i + 1 >= n {
            // Beyond the generated grid (the simulation generates ahead before every step, so
            // only a caller that did not lands here): the exact sum, slower but never wrong.
            return self.exact_with_slope(fmax(x, 0.0));
        }
        // Cubic Hermite on the exact heights and slopes of the two neighbouring grid points.
        let h = self.grid_step;
        let t = u - i as f64;
        let (q0, q1) = (self.heights[i], self.heights[i + 1]);
        let (s0, s1) = (self.slopes[i], self.slopes[i + 1]);
        // The cubic in power form, q = a + t (b + t (c + t d)), with t ∈ [0, 1] along the cell.
        let b = h * s0;
        let c = 3.0 * (q1 - q0) - h * (2.0 * s0 + s1);
        let d = 2.0 * (q0 - q1) + h * (s0 + s1);
        let q = q0 + t * (b + t * (c + t * d));
        let dq = (b + t * (2.0 * c + 3.0 * t * d)) / h;
        (q, dq)
    }
}

/// Theoretical variance of an ISO 8608 road with waviness 2 band-limited to \[n1, n2\]:
/// σ² = G_d(n0) n0² (1/n1 − 1/n2) \[m²\].
pub fn iso_variance_w2(g_n0: f64, n_min: f64, n_max: f64) -> f64 {
    g_n0 * N0 * N0 * (1.0 / n_min - 1.0 / n_max)
}
