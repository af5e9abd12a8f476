//! Helpers shared by the integration tests.

use iwmsim_core::motor::srm::MagneticsSpec;

/// Asserts that `got` is the Fourier magnetics `paper` rescaled by flux × `a` and current × `b`
/// (ψ′(i′) = a ψ(i′/b)): c_n′ = a c_n / bⁿ, L_u′ = a L_u / b, i_fit′ = b i_fit, to 1e-12
/// relative. `name` labels the failure.
pub fn assert_rescaled_flux(name: &str, got: &MagneticsSpec, paper: &MagneticsSpec, a: f64, b: f64) {
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1e-300);
    let (
        MagneticsSpec::Fourier { l_u, psi_aligned, psi_midway, fit_current_max },
        MagneticsSpec::Fourier { l_u: l_u0, psi_aligned: pa0, psi_midway: pm0, fit_current_max: f0 },
    ) = (got, paper)
    else {
        panic!("{name}: Fourier magnetics expected")
    };
    assert!(close(*l_u, a * l_u0 / b) && close(*fit_current_max, b * f0), "{name}: L_u, i_fit");
    for (got, want) in [(psi_aligned, pa0), (psi_midway, pm0)] {
        assert_eq!(got.len(), want.len(), "{name}: coefficient count");
        for (n, (g, w)) in got.iter().zip(want).enumerate() {
            let rule = a * w / b.powi(n as i32 + 1);
            assert!(close(*g, rule), "{name}: coefficient {n}: {g} vs {rule}");
        }
    }
}
