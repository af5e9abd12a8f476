//! Numbers for people. The console and the Markdown tables print a value with the significant
//! digits that fit it and its unit beside it, and a relative change as a percentage; the CSV and
//! JSON files keep every digit.
//!
//! - [`sig`]: four significant digits by default, fixed notation from 0.001 to below 10⁶, else
//!   an engineering exponent (a multiple of three): 12.1054 → `12.11`, 0.000123456 → `123.5e-6`,
//!   2 579 600 → `2.580e6`.
//! - [`quantity`]: the same with the unit: `12.11 m`.
//! - [`percent`]: a ratio as a signed percentage: 0.2604 → `+26.0 %`.
//! - [`metric`]: a metric by its name, the unit taken from the name's suffix
//!   (`braking_distance_m` → m, as [`crate::table::axis_label`] reads it).

/// `x` with `digits` significant digits (module docs).
pub fn sig(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let round = |x: f64| {
        // Rounding to `digits` may carry into the next decade (9.9996 → 10.00).
        let e = x.abs().log10().floor() as i32;
        let scale = 10f64.powi(digits as i32 - 1 - e);
        let r = (x * scale).round() / scale;
        (r, r.abs().log10().floor() as i32)
    };
    let (r, e) = round(x);
    if (-3..6).contains(&e) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        format!("{r:.decimals$}")
    } else {
        let e3 = e.div_euclid(3) * 3;
        let m = r / 10f64.powi(e3);
        let decimals = (digits as i32 - 1 - (e - e3)).max(0) as usize;
        format!("{m:.decimals$}e{e3}")
    }
}

/// `x` with four significant digits and its `unit` (none when empty).
pub fn quantity(x: f64, unit: &str) -> String {
    if unit.is_empty() || unit == "-" || unit == "–" { sig(x, 4) } else { format!("{} {unit}", sig(x, 4)) }
}

/// A ratio `r` as a signed percentage with three significant digits (at least one decimal).
pub fn percent(r: f64) -> String {
    if !r.is_finite() {
        return format!("{r}");
    }
    let p = 100.0 * r;
    let decimals = if p == 0.0 { 1 } else { (2 - p.abs().log10().floor() as i32).clamp(1, 6) as usize };
    format!("{p:+.decimals$} %")
}

/// The metric `name` (its unit from its name: module docs) at `x`.
pub fn metric(name: &str, x: f64) -> String {
    quantity(x, &crate::table::display_unit(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The examples of the module docs, and the edges: a carry into the next decade, zero,
    /// negative values, the exponent's ends.
    #[test]
    fn numbers_print_with_the_digits_that_fit() {
        assert_eq!(sig(12.1054, 4), "12.11");
        assert_eq!(sig(0.000123456, 4), "123.5e-6");
        assert_eq!(sig(2_579_600.0, 4), "2.580e6");
        assert_eq!(sig(1128.3, 4), "1128");
        assert_eq!(sig(0.1473, 4), "0.1473");
        assert_eq!(sig(9.99961, 4), "10.00");
        assert_eq!(sig(-0.0019996, 4), "-0.002000");
        assert_eq!(sig(0.0, 4), "0");
        assert_eq!(sig(999_999.9, 4), "1.000e6");
        assert_eq!(sig(53_421.234_567_890_12, 4), "53420");
        assert_eq!(quantity(12.1054, "m"), "12.11 m");
        assert_eq!(quantity(0.5, ""), "0.5000");
        assert_eq!(percent(0.2604), "+26.0 %");
        assert_eq!(percent(-0.00123), "-0.123 %");
        assert_eq!(percent(1.5), "+150.0 %");
        assert_eq!(metric("braking_distance_m", 12.1054), "12.11 m");
        assert_eq!(metric("sma_rms_m_s2", 0.14731), "0.1473 m/s²");
        assert_eq!(metric("braking_distance_ratio", 1.24), "1.240");
    }
}
