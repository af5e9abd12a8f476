//! Power spectral density of a uniformly sampled signal by Welch's method: Hann-windowed
//! segments of a power-of-two length with 50 % overlap, each with its mean removed, their
//! periodograms averaged. The one-sided estimate is scaled so that its integral is the
//! variance of the signal, `Σ_k P_k Δf = σ²` (a sine of amplitude A at a bin frequency
//! integrates to A²/2 exactly); the unit is the signal's squared per hertz.

use crate::error::{Error, Result};

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Frequencies of the bins, 0 to the Nyquist frequency \[Hz\].
    pub freq_hz: Vec<f64>,
    /// The density at each bin \[unit²/Hz\].
    pub density: Vec<f64>,
    /// The bin width Δf \[Hz\].
    pub df_hz: f64,
    /// How many segments were averaged.
    pub segments: usize,
}

impl Psd {
    /// `Σ_k P_k Δf` over the bins with `lo ≤ f ≤ hi` \[unit²\]: the signal's variance in that band.
    pub fn band_power(&self, lo: f64, hi: f64) -> f64 {
        self.freq_hz.iter().zip(&self.density).filter(|(f, _)| (lo..=hi).contains(*f)).map(|(_, p)| p * self.df_hz).sum()
    }
}

/// Welch's estimate of the PSD of `x` sampled at `fs` \[Hz\] with segments of `segment` samples
/// (a power of two, at least 8, at most the signal's length).
pub fn welch(x: &[f64], fs: f64, segment: usize) -> Result<Psd> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(Error::Input(format!("invalid sampling rate {fs} Hz for a spectrum: expected a positive number")));
    }
    if !segment.is_power_of_two() || segment < 8 {
        return Err(Error::Input(format!("invalid spectrum segment of {segment} samples: expected a power of two, at least 8")));
    }
    if x.len() < segment {
        return Err(Error::Input(format!(
            "a signal of {} samples is shorter than the spectrum's segment of {segment}: record longer or use a shorter segment",
            x.len()
        )));
    }
    let n = segment;
    let window: Vec<f64> = (0..n).map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n as f64).cos()).collect();
    let u: f64 = window.iter().map(|w| w * w).sum();
    let half = n / 2;
    let mut acc = vec![0.0; half + 1];
    let mut segments = 0;
    let mut start = 0;
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    while start + n <= x.len() {
        let seg = &x[start..start + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        for k in 0..n {
            re[k] = (seg[k] - mean) * window[k];
            im[k] = 0.0;
        }
        fft(&mut re, &mut im);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += re[k] * re[k] + im[k] * im[k];
        }
        segments += 1;
        start += half;
    }
    // One-sided: the bins between DC and Nyquist carry their negative-frequency twins.
    let scale = 1.0 / (fs * u * segments as f64);
    let density = acc.iter().enumerate().map(|(k, a)| a * scale * if k == 0 || k == half { 1.0 } else { 2.0 }).collect();
    let df_hz = fs / n as f64;
    Ok(Psd { freq_hz: (0..=half).map(|k| k as f64 * df_hz).collect(), density, df_hz, segments })
}

/// In-place radix-2 decimation-in-time FFT, `X_k = Σ_j x_j e^{−2πi jk/n}` (n a power of two).
pub fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    debug_assert!(n.is_power_of_two() && im.len() == n);
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let angle = -2.0 * std::f64::consts::PI / len as f64;
        for k in 0..len / 2 {
            let (s, c) = (angle * k as f64).sin_cos();
            for start in (0..n).step_by(len) {
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FFT against the defining sum on a pseudo-random vector.
    #[test]
    fn fft_is_the_discrete_fourier_transform() {
        let n = 64;
        let x: Vec<f64> = (0..n).map(|k| ((k * 7919 % 101) as f64 / 50.0 - 1.0) + 0.3 * (k as f64).sin()).collect();
        let (mut re, mut im) = (x.clone(), vec![0.0; n]);
        fft(&mut re, &mut im);
        for k in 0..n {
            let (mut sr, mut si) = (0.0, 0.0);
            for (j, xj) in x.iter().enumerate() {
                let a = -2.0 * std::f64::consts::PI * (j * k) as f64 / n as f64;
                sr += xj * a.cos();
                si += xj * a.sin();
            }
            assert!((re[k] - sr).abs() < 1e-11 && (im[k] - si).abs() < 1e-11, "bin {k}: {} {} against {sr} {si}", re[k], im[k]);
        }
    }

    /// A sine of amplitude A at a bin frequency: its power A²/2 in the three bins of the Hann
    /// window's main lobe (closed form), the peak at its frequency, nothing elsewhere.
    #[test]
    fn a_sine_integrates_to_half_its_amplitude_squared() {
        let (fs, n, a) = (1000.0, 256, 3.0);
        let f0 = 40.0 * fs / n as f64;
        let x: Vec<f64> = (0..4096).map(|k| 0.7 + a * (2.0 * std::f64::consts::PI * f0 * k as f64 / fs).sin()).collect();
        let p = welch(&x, fs, n).unwrap();
        assert_eq!(p.segments, 4096 / 128 - 1);
        let total = p.band_power(0.0, fs / 2.0);
        assert!((total - a * a / 2.0).abs() < 1e-9, "integrated power {total}, expected {}", a * a / 2.0);
        assert!((p.band_power(f0 - 1.5 * p.df_hz, f0 + 1.5 * p.df_hz) - a * a / 2.0).abs() < 1e-9, "all in the main lobe");
        let peak = p.density.iter().enumerate().max_by(|x, y| x.1.total_cmp(y.1)).unwrap().0;
        assert_eq!(p.freq_hz[peak], f0);
        assert!(p.density[0] < 1e-20, "the mean is removed: {}", p.density[0]);
    }

    /// White noise: the integral is the sample variance, within the estimate's statistical spread.
    #[test]
    fn white_noise_integrates_to_its_variance() {
        let mut state = 12345u64;
        let x: Vec<f64> = (0..1 << 14)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let p = welch(&x, 2000.0, 512).unwrap();
        let var = 1.0 / 12.0;
        assert!((p.band_power(0.0, 1000.0) / var - 1.0).abs() < 0.03, "{} against {var}", p.band_power(0.0, 1000.0));
        // Flat: the mean density of each half of the band within 10 % of σ²/(fs/2).
        let flat = var / 1000.0;
        for (lo, hi) in [(10.0, 500.0), (500.0, 990.0)] {
            let mean = p.band_power(lo, hi) / (hi - lo);
            assert!((mean / flat - 1.0).abs() < 0.1, "{lo}–{hi} Hz: {mean} against {flat}");
        }
    }

    #[test]
    fn bad_settings_are_refused_with_the_reason() {
        let x = vec![0.0; 100];
        assert!(welch(&x, 1000.0, 100).unwrap_err().to_string().contains("power of two"));
        assert!(welch(&x, 1000.0, 128).unwrap_err().to_string().contains("shorter"));
        assert!(welch(&x, 0.0, 64).unwrap_err().to_string().contains("sampling rate"));
    }
}
