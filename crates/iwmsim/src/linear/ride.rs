//! The stationary ride RMS on an ISO 8608 road: the band integral of |H|²·PSD.

use iwmsim_core::ResolvedScenario;
use iwmsim_core::road::{IsoClass, ProfileSpec};
use iwmsim_core::suspension::LinearModel;

use super::{Input, frequency_response};
use crate::error::{Error, Result};

/// The ISO 8608 class named `s` (A–H, either case).
pub fn parse_class(s: &str) -> Result<IsoClass> {
    IsoClass::ALL
        .into_iter()
        .find(|c| format!("{c:?}").eq_ignore_ascii_case(s))
        .ok_or_else(|| Error::Input(format!("unknown ISO 8608 class `{s}`: expected one of A, B, C, D, E, F, G, H")))
}

/// An ISO 8608 band: the spatial PSD `G_d(n) = G_d(n0) (n/n0)^−w` on `[n1, n2]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoBand {
    /// The roughness class.
    pub class: IsoClass,
    /// G_d(n0) \[m³\].
    pub g_n0: f64,
    /// w — waviness \[–\].
    pub waviness: f64,
    /// n1 \[cycles/m\].
    pub n_min: f64,
    /// n2 \[cycles/m\].
    pub n_max: f64,
}

impl IsoBand {
    /// The band of `resolved`'s road if it is an ISO 8608 road (class replaced by `class` if
    /// given), else the default ISO road's band of `class` (class A without one).
    pub fn of(resolved: &ResolvedScenario, class: Option<IsoClass>) -> Self {
        let spec = match &resolved.road.profile {
            p @ ProfileSpec::Iso8608 { .. } => p.clone(),
            _ => ProfileSpec::iso(class.unwrap_or(IsoClass::A)),
        };
        match spec {
            ProfileSpec::Iso8608 { class: c, level, n_min, n_max, waviness, .. } => {
                let class = class.unwrap_or(c);
                Self { class, g_n0: class.level(level), waviness, n_min, n_max }
            }
            _ => unreachable!("an ISO 8608 spec"),
        }
    }

    /// G_d(n) \[m³\].
    pub fn psd(&self, n: f64) -> f64 {
        self.g_n0 * (n / iwmsim_core::road::N0).powf(-self.waviness)
    }
}

/// The stationary ride RMS on an ISO road at constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RideRms {
    /// SMA RMS \[m/s²\].
    pub sma_m_s2: f64,
    /// RS RMS \[m\].
    pub rs_m: f64,
    /// TD RMS \[m\].
    pub td_m: f64,
    /// ε_y RMS \[m\].
    pub eps_y_m: f64,
}

/// The stationary RMS of SMA, RS, TD and ε_y of `lm` on `band` at `speed` \[m/s\] (module docs).
pub fn ride_rms(lm: &LinearModel, band: &IsoBand, speed: f64) -> RideRms {
    ride_rms_panels(lm, band, speed, RMS_PANELS)
}

/// The number of Simpson panels in ln n of [`ride_rms`].
pub const RMS_PANELS: usize = 8192;

/// [`ride_rms`] with `panels` Simpson panels (even).
pub fn ride_rms_panels(lm: &LinearModel, band: &IsoBand, speed: f64, panels: usize) -> RideRms {
    let mut sum = [0.0; 4];
    let h = simpson_in_ln_n(band, panels, |n, g| {
        let o = frequency_response(lm, Input::Road, n * speed);
        for (s, x) in sum.iter_mut().zip([o.sma, o.rs, o.td, o.eps_y]) {
            *s += x.norm_sqr() * g;
        }
    });
    let rms = |s: f64| (s * h / 3.0).sqrt();
    RideRms { sma_m_s2: rms(sum[0]), rs_m: rms(sum[1]), td_m: rms(sum[2]), eps_y_m: rms(sum[3]) }
}

/// Simpson's rule in ln n over `band` with `panels` panels (even): calls `add(n, g)` at every
/// node with `g = G_d(n) n w`, w Simpson's weight (1, 4, 2, …, 4, 1), and returns the panel
/// width h in ln n, so that `∫ f G_d dn = (h/3) Σ f g`.
pub(crate) fn simpson_in_ln_n(band: &IsoBand, panels: usize, mut add: impl FnMut(f64, f64)) -> f64 {
    let panels = panels.max(2) & !1;
    let (a, b) = (band.n_min.ln(), band.n_max.ln());
    let h = (b - a) / panels as f64;
    for i in 0..=panels {
        let n = (a + h * i as f64).exp();
        let w = if i == 0 || i == panels {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        add(n, band.psd(n) * n * w);
    }
    h
}
