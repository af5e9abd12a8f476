//! Physical constants and the few unit conversions done at the boundary.

/// Standard gravity g \[m/s²\].
pub const G: f64 = 9.80665;

/// Converts a speed in km/h to m/s.
#[inline]
pub fn kmh_to_ms(speed_kmh: f64) -> f64 {
    speed_kmh / 3.6
}

/// Converts a speed in m/s to km/h.
#[inline]
pub fn ms_to_kmh(speed_ms: f64) -> f64 {
    speed_ms * 3.6
}

/// Converts degrees to radians.
#[inline]
pub fn deg_to_rad(angle_deg: f64) -> f64 {
    angle_deg.to_radians()
}
