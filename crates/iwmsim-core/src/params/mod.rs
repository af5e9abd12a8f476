//! The one metadata declaration of every scalar scenario parameter: dotted path (as in a
//! scenario file and `--set`), symbol, unit, allowed values, meaning and source.
//!
//! Validation reads the allowed range from here ([`check`]), so an error always names the
//! field, the value, its unit and the range; `iwmsim params`, the overrides, the bindings and the
//! FMU's variable list read the same table. The default of each entry is not repeated here: it
//! is read from [`crate::Scenario::default`] (a test checks that every path of the default
//! scenario has an entry and every entry a path).
//!
//! Keys of a tagged section (`manoeuvre`, `road.profile`, `brake.controller`,
//! `motor.srm.magnetics`) exist only for one `kind`: [`ParamInfo::variant`] names it.

mod info;
mod mf;

use crate::error::{Error, Result, readable, readable_text};
pub use info::{Allowed, ParamInfo};
pub use mf::is_section;

use mf::mf_param;

/// The metadata of `path`, if it is a declared parameter: one of [`PARAMS`], or a Magic
/// Formula coefficient `tire.mf.<KEY>` by its property-file name ([`crate::tire::mf::MF_KEYS`]).
pub fn param(path: &str) -> Option<&'static ParamInfo> {
    if let Some(own) = axle_key(path) {
        return param(own);
    }
    PARAMS.iter().find(|p| p.path == path).or_else(|| path.strip_prefix("tire.mf.").and_then(mf_param))
}

/// The sections a vehicle's axle may give of its own (`vehicle.front.quarter_car.k_s`).
pub const AXLE_SECTIONS: [&str; 4] = ["quarter_car", "suspension", "brake", "motor.eccentricity"];

/// For a key of an axle's own section (`vehicle.rear.suspension.structure`), the scenario's key
/// it stands for (`suspension.structure`).
pub fn axle_key(path: &str) -> Option<&str> {
    let rest = path.strip_prefix("vehicle.front.").or_else(|| path.strip_prefix("vehicle.rear."))?;
    AXLE_SECTIONS.iter().any(|s| rest.strip_prefix(s).is_some_and(|r| r.is_empty() || r.starts_with('.'))).then_some(rest)
}

/// An invalid-parameter error naming the field, the value (with the field's unit from the
/// parameter metadata, an index such as `[2]` ignored for the look-up) and what is allowed.
pub(crate) fn invalid(name: &str, value: impl std::fmt::Display, expected: impl Into<String>) -> Error {
    let base = name.split('[').next().unwrap_or(name);
    let unit = param(base).map(|p| p.unit_text()).unwrap_or_default();
    Error::InvalidParameter { name: name.into(), value: readable_text(value.to_string()), unit, expected: expected.into() }
}

/// Checks `value` against the declared range of `path` (an index such as `[2]` ignored for the
/// look-up).
pub(crate) fn check(path: &str, value: f64) -> Result<()> {
    match param(path.split('[').next().unwrap_or(path)) {
        Some(p) => p.check_as(path, value),
        None => Err(Error::InvalidParameter {
            name: path.to_string(),
            value: readable(value),
            unit: String::new(),
            expected: "a declared parameter (an undeclared one is a bug in iwmsim)".into(),
        }),
    }
}

const fn p(
    path: &'static str,
    symbol: &'static str,
    unit: &'static str,
    allowed: Allowed,
    description: &'static str,
    source: &'static str,
) -> ParamInfo {
    ParamInfo { path, symbol, unit, allowed, description, source, variant: None }
}

/// A key of the tagged section's `kind` = `variant`.
const fn v(
    variant: &'static str,
    path: &'static str,
    symbol: &'static str,
    unit: &'static str,
    allowed: Allowed,
    description: &'static str,
    source: &'static str,
) -> ParamInfo {
    ParamInfo { variant: Some(variant), ..p(path, symbol, unit, allowed, description, source) }
}

use Allowed::{Choice, Flag, Integer, Numbers, Positive, Range, Rule, Text};

const PAPER_T2: &str = "paper Table 2";

/// Every scalar parameter of a scenario, by model.
pub const PARAMS: &[ParamInfo] = &[
    // ---- scenario
    p("name", "", "", Text, "scenario name; the default output folder", "-"),
    p("description", "", "", Text, "free text", "-"),
    p("seed", "", "", Integer(0, u64::MAX), "seed of the random road phases (ChaCha8)", "-"),
    // ---- manoeuvre
    p(
        "manoeuvre.kind",
        "",
        "",
        Choice(&["emergency_braking", "cruise", "acceleration"]),
        "what the vehicle does",
        "paper §4; docs/MODEL.md §13",
    ),
    p("manoeuvre.speed_kmh", "v0", "km/h", Range(1.0, 300.0), "initial (or cruise) speed", "paper §4.2.1"),
    p(
        "manoeuvre.lead_in_s",
        "",
        "s",
        Range(0.0, 60.0),
        "constant-speed lead-in before the window",
        "docs/MODEL.md §7 (stationary ride before braking)",
    ),
    v("cruise", "manoeuvre.duration_s", "", "s", Range(1e-3, 3600.0), "length of the cruise window (give this or distance_m)", "-"),
    v("cruise", "manoeuvre.distance_m", "", "m", Range(1e-3, 1e5), "length of the cruise window (give this or duration_s)", "-"),
    v(
        "acceleration",
        "manoeuvre.target_speed_kmh",
        "",
        "km/h",
        Range(1.0, 300.0),
        "speed that ends an acceleration (above speed_kmh)",
        "docs/MODEL.md §13",
    ),
    v(
        "acceleration",
        "manoeuvre.torque",
        "T*",
        "N*m",
        Positive,
        "torque demand of an acceleration (unset: the machine's largest)",
        "docs/MODEL.md §13",
    ),
    // ---- road
    p("road.profile.kind", "", "", Choice(&["flat", "iso8608", "bump", "sine", "external"]), "vertical road profile", "paper §2.3"),
    v(
        "iso8608",
        "road.profile.class",
        "",
        "",
        Choice(&["A", "B", "C", "D", "E", "F", "G", "H"]),
        "ISO 8608 roughness class",
        "paper §4.2.1",
    ),
    v("iso8608", "road.profile.level", "", "", Choice(&["geometric_mean", "upper_limit"]), "class level convention", "docs/MODEL.md §5"),
    v("iso8608", "road.profile.n_min", "n1", "cycles/m", Range(1e-4, 100.0), "lowest spatial frequency", "docs/MODEL.md §5"),
    v("iso8608", "road.profile.n_max", "n2", "cycles/m", Rule("above n_min, at most 100"), "highest spatial frequency", "docs/MODEL.md §5"),
    v("iso8608", "road.profile.harmonics", "M", "-", Integer(1, 100_000), "number of harmonics", "docs/MODEL.md §5"),
    v(
        "iso8608",
        "road.profile.grid_step",
        "dx",
        "m",
        Rule("in [1e-5, 0.1] and at most 1/(4 n_max)"),
        "grid step of the generated profile",
        "docs/MODEL.md §5 (interpolation error < 0.2 %)",
    ),
    v("iso8608", "road.profile.waviness", "w", "-", Range(0.5, 4.0), "PSD exponent", "ISO 8608"),
    v("bump", "road.profile.height", "h", "m", Range(-0.5, 0.5), "bump height", "-"),
    v("bump", "road.profile.length", "L", "m", Positive, "bump length", "-"),
    v("bump", "road.profile.start", "x0", "m", Range(0.0, 1e6), "bump start from the start of the run", "-"),
    v("sine", "road.profile.amplitude", "a", "m", Range(-0.5, 0.5), "sine amplitude", "-"),
    v("sine", "road.profile.wavelength", "lambda_r", "m", Range(0.05, 1e4), "sine wavelength", "-"),
    p(
        "road.surface",
        "",
        "",
        Choice(&["dry_asphalt", "wet_asphalt", "dry_concrete", "wet_cobblestone", "dry_cobblestone", "snow", "ice"]),
        "surface preset (paper Table 1, corrected)",
        "paper Table 1",
    ),
    p("road.friction.c1", "c1", "-", Range(0.0, 3.0), "Burckhardt c1", "paper Table 1 (from the surface preset)"),
    p("road.friction.c2", "c2", "-", Range(0.01, 10000.0), "Burckhardt c2", "paper Table 1 (from the surface preset)"),
    p("road.friction.c3", "c3", "-", Range(0.0, 3.0), "Burckhardt c3", "paper Table 1 (from the surface preset)"),
    p("road.slope_deg", "alpha", "deg", Range(-30.0, 30.0), "road slope, uphill positive", "-"),
    // ---- quarter car (both structures)
    p("quarter_car.m_b", "m_b", "kg", Range(1.0, 1e5), "sprung mass", PAPER_T2),
    p("quarter_car.k_s", "k_s", "N/m", Range(1.0, 1e8), "suspension stiffness", PAPER_T2),
    p("quarter_car.c_s", "c_s", "N*s/m", Range(0.0, 1e6), "suspension damping", PAPER_T2),
    p("quarter_car.k_t", "k_t", "N/m", Range(1e3, 1e8), "tire vertical stiffness", PAPER_T2),
    p("quarter_car.c_t", "c_t", "N*s/m", Range(0.0, 1e5), "tire vertical damping", "docs/MODEL.md §4 (absent from Eq. 1)"),
    p("quarter_car.r_e", "R_e", "m", Range(0.05, 2.0), "effective rolling radius", "paper Table 2 (printed R_rho)"),
    p("quarter_car.j_wheel", "J", "kg*m^2", Range(1e-3, 100.0), "wheel + rotor moment of inertia", PAPER_T2),
    // ---- suspension
    p("suspension.structure", "", "", Choice(&["traditional", "dvas"]), "traditional (Eq. 1) | dvas (Eq. 3)", "paper §2"),
    p("suspension.traditional.m_sa", "m_sa", "kg", Range(0.1, 1e4), "stator + axle + wheel-carrier mass", PAPER_T2),
    p("suspension.traditional.m_wa", "m_wa", "kg", Range(0.1, 1e4), "rotor + tire mass", PAPER_T2),
    p("suspension.traditional.k_sa", "k_sa", "N/m", Range(1e3, 1e10), "motor bearing stiffness", PAPER_T2),
    p(
        "suspension.traditional.c_sa",
        "c_sa",
        "N*s/m",
        Range(0.0, 1e6),
        "motor bearing damping (a calibration-like assumption, absent from Eq. 1)",
        "docs/MODEL.md §4 and §11",
    ),
    p("suspension.dvas.m_s1", "m_s1", "kg", Range(0.1, 1e4), "knuckle + axle + tire mass", PAPER_T2),
    p("suspension.dvas.m_s", "m_s", "kg", Range(0.1, 1e4), "stator mass", "paper Table 2 (printed m_c)"),
    p("suspension.dvas.m_r", "m_r", "kg", Range(0.1, 1e4), "rotor + disc mass", PAPER_T2),
    p("suspension.dvas.k_d", "k_d", "N/m", Range(1.0, 1e9), "DVAS absorber stiffness", PAPER_T2),
    p("suspension.dvas.c_d", "c_d", "N*s/m", Range(0.0, 1e6), "DVAS absorber damping", PAPER_T2),
    p("suspension.dvas.k_b", "k_b", "N/m", Range(1e3, 1e10), "motor bearing stiffness", PAPER_T2),
    p("suspension.dvas.c_b", "c_b", "N*s/m", Range(0.0, 1e6), "motor bearing damping (not given by the paper)", "docs/MODEL.md §4"),
    // ---- tire
    p("tire.kind", "", "", Choice(&["burckhardt", "magic_formula"]), mf::KIND, "docs/MODEL.md §3"),
    v("magic_formula", "tire.file", "", "", Text, mf::FILE, "docs/MODEL.md §3"),
    v("magic_formula", "tire.geometry", "", "", Choice(&["file", "scenario"]), mf::GEOMETRY, "docs/MODEL.md §3"),
    v("magic_formula", "tire.source", "", "", Text, "where the Magic Formula's coefficients come from (free text)", "-"),
    p(
        "tire.relaxation.kind",
        "",
        "",
        Choice(&["off", "file", "length"]),
        "transient slip: off | file (the Magic Formula file's relaxation length) | length (tire.relaxation.length)",
        "docs/MODEL.md §3 (transient slip)",
    ),
    v(
        "length",
        "tire.relaxation.length",
        "sigma_kappa",
        "m",
        Range(1e-3, 10.0),
        "longitudinal relaxation length",
        "docs/MODEL.md §3 (transient slip)",
    ),
    p(
        "tire.relaxation.v_low",
        "V_low",
        "m/s",
        Range(1e-3, 10.0),
        "speed below which the low-speed damping fades in (default: the file's VXLOW, else 1 m/s)",
        "docs/MODEL.md §3 (transient slip)",
    ),
    p(
        "tire.relaxation.damping_ratio",
        "zeta",
        "-",
        Range(0.0, 10.0),
        "low-speed damping of the wheel on the carcass spring, as a ratio of critical",
        "docs/MODEL.md §3 (transient slip)",
    ),
    p(
        "tire.load",
        "",
        "",
        Choice(&["static", "dynamic"]),
        "normal load model: static (Eq. 4) | dynamic (from the tire deflection)",
        "docs/MODEL.md §3",
    ),
    p("tire.rolling_resistance", "f_r", "-", Range(0.0, 0.5), "rolling resistance coefficient", "docs/MODEL.md §2"),
    p("tire.slip_v_min", "v_min", "m/s", Range(1e-3, 10.0), "smallest slip denominator", "docs/MODEL.md §2 (slip near standstill)"),
    p(
        "tire.rolling_v_eps",
        "v_roll",
        "m/s",
        Range(1e-4, 10.0),
        "speed over which rolling resistance fades in",
        "docs/MODEL.md §2 (regularisation)",
    ),
    p(
        "tire.brake_omega_eps",
        "omega_eps",
        "rad/s",
        Range(1e-4, 10.0),
        "wheel speed over which the brake friction torque builds up",
        "docs/MODEL.md §6 (regularisation)",
    ),
    // ---- aero
    p("aero.rho", "rho", "kg/m^3", Range(0.0, 10.0), "air density", "docs/MODEL.md §2"),
    p("aero.cd", "C_d", "-", Range(0.0, 5.0), "drag coefficient", "docs/MODEL.md §2"),
    p("aero.area", "A", "m^2", Range(0.0, 20.0), "frontal area carried by the corner (2.2/4)", "docs/MODEL.md §2"),
    // ---- brake
    p("brake.controller.kind", "", "", Choice(&["abs_pid", "constant", "none", "external"]), "hydraulic brake controller", "paper Eq. 17"),
    v("abs_pid", "brake.controller.kp", "K_P", "N*m", Range(0.0, 1e8), "proportional gain per unit slip", "docs/MODEL.md §6 (tuned)"),
    v("abs_pid", "brake.controller.ki", "K_I", "N*m/s", Range(0.0, 1e10), "integral gain per unit slip", "docs/MODEL.md §6 (tuned)"),
    v("abs_pid", "brake.controller.kd", "K_D", "N*m*s", Range(0.0, 1e6), "derivative gain per unit slip", "docs/MODEL.md §6 (tuned)"),
    v("abs_pid", "brake.controller.derivative_filter", "T_f", "s", Positive, "derivative filter time constant", "docs/MODEL.md §6"),
    v(
        "abs_pid",
        "brake.controller.sample_period",
        "T_s",
        "s",
        Range(1e-6, 0.1),
        "ABS sample period, a whole multiple of simulation.dt",
        "docs/MODEL.md §6",
    ),
    v(
        "abs_pid",
        "brake.controller.target_slip",
        "lambda*",
        "-",
        Range(0.01, 1.0),
        "target slip (default: the surface's Table 1 value)",
        "paper Table 1",
    ),
    v(
        "abs_pid",
        "brake.controller.handover_speed",
        "v_h",
        "m/s",
        Range(0.0, 50.0),
        "speed below which the ABS holds its command",
        "docs/MODEL.md §2 (slip near standstill)",
    ),
    v(
        "abs_pid",
        "brake.controller.gain_rolloff_speed",
        "v_g",
        "m/s",
        Range(0.0, 50.0),
        "below it the gains scale with v / v_g (0: constant gains)",
        "docs/MODEL.md §6 (tuned)",
    ),
    v(
        "abs_pid",
        "brake.controller.prefill",
        "",
        "-",
        Range(0.0, 2.0),
        "pre-fill at the onset, fraction of T_ff = mu(lambda*) F_z0 R_e (0: Eq. 17 from zero)",
        "docs/MODEL.md §6 (tuned)",
    ),
    v(
        "abs_pid",
        "brake.controller.prefill_boost_s",
        "t_b",
        "s",
        Range(0.0, 0.1),
        "length of the pre-fill pulse (a second T_ff on the command)",
        "docs/MODEL.md §6 (tau ln 2)",
    ),
    v("constant", "brake.controller.torque", "|T|", "N*m", Range(0.0, 1e5), "constant brake torque magnitude from the onset", "-"),
    p("brake.actuator.tau", "tau", "s", Range(0.0, 1.0), "hydraulic actuator lag (0: ideal)", "docs/MODEL.md §6"),
    p("brake.actuator.torque_max", "T_max", "N*m", Range(1.0, 1e5), "largest brake torque magnitude", "docs/MODEL.md §6"),
    // ---- motor
    p("motor.enabled", "", "", Flag, "model the in-wheel machine", "paper §3"),
    p(
        "motor.kind",
        "",
        "",
        Choice(&["srm", "map"]),
        "the machine: srm (the paper's switched reluctance motor, with its electrics) | map (a torque map with a first-order lag, no electrics)",
        "docs/MODEL.md §14",
    ),
    p(
        "motor.srm.magnetics.kind",
        "",
        "",
        Choice(&["fourier", "table", "generic"]),
        "fourier (Eq. 9) | table (psi(theta, i) from FEA or a measurement) | generic (five data-sheet figures)",
        "paper Eq. 7-9",
    ),
    v("fourier", "motor.srm.magnetics.l_u", "L_u", "H", Range(1e-6, 10.0), "unaligned inductance", "docs/MODEL.md §11"),
    v(
        "fourier",
        "motor.srm.magnetics.psi_aligned",
        "c_n",
        "Wb/A^n",
        Numbers("1 to 8 finite polynomial coefficients c_1..c_N"),
        "aligned flux polynomial c_1..c_N",
        "docs/MODEL.md §11",
    ),
    v(
        "fourier",
        "motor.srm.magnetics.psi_midway",
        "d_n",
        "Wb/A^n",
        Numbers("1 to 8 finite polynomial coefficients d_1..d_N"),
        "midway flux polynomial d_1..d_N",
        "docs/MODEL.md §11",
    ),
    v(
        "fourier",
        "motor.srm.magnetics.fit_current_max",
        "i_fit",
        "A",
        Range(0.1, 1e4),
        "top of the fitted current range (tangent beyond)",
        "docs/MODEL.md §11",
    ),
    v("table", "motor.srm.magnetics.current_max", "i_max", "A", Range(0.1, 1e4), "largest current of the flux table", "-"),
    v(
        "table",
        "motor.srm.magnetics.flux",
        "psi",
        "Wb",
        Numbers("at least 3 rows (angles 0..30 deg) of at least 3 values (currents 0..current_max), each row starting with 0"),
        "flux table, rows by angle, columns by current",
        "-",
    ),
    v(
        "generic",
        "motor.srm.magnetics.l_unaligned",
        "L_u",
        "H",
        Range(1e-6, 10.0),
        "unaligned inductance",
        "docs/MODEL.md §11 (generic model)",
    ),
    v(
        "generic",
        "motor.srm.magnetics.l_aligned",
        "L_a",
        "H",
        Range(1e-6, 10.0),
        "aligned unsaturated inductance",
        "docs/MODEL.md §11 (generic model)",
    ),
    v(
        "generic",
        "motor.srm.magnetics.l_saturated",
        "L_s",
        "H",
        Range(1e-7, 10.0),
        "aligned saturated inductance",
        "docs/MODEL.md §11 (generic model)",
    ),
    v("generic", "motor.srm.magnetics.max_current", "i_max", "A", Range(0.1, 1e4), "maximum current", "docs/MODEL.md §11 (generic model)"),
    v(
        "generic",
        "motor.srm.magnetics.max_flux",
        "psi_max",
        "Wb",
        Range(1e-6, 100.0),
        "aligned flux linkage at max_current",
        "docs/MODEL.md §11 (generic model)",
    ),
    p(
        "motor.srm.stator_poles",
        "N_s",
        "-",
        Integer(4, 60),
        "stator poles, even; with rotor_poles they give m = N_s/gcd(N_s, N_r) phases (3 to 6) of gcd/2 pole pairs",
        "docs/MODEL.md §11 (topology)",
    ),
    p(
        "motor.srm.rotor_poles",
        "N_r",
        "-",
        Integer(2, 60),
        "rotor poles, even, not stator_poles; the pole pitch is 360/N_r deg",
        "docs/MODEL.md §11 (topology)",
    ),
    p("motor.srm.resistance", "R", "ohm", Range(0.0, 100.0), "phase resistance", "docs/MODEL.md §11"),
    p("motor.srm.dc_voltage", "V_dc", "V", Range(1.0, 2000.0), "DC bus voltage", "docs/MODEL.md §11"),
    p("motor.srm.air_gap", "l_g", "m", Range(1e-5, 0.01), "nominal air gap", "paper §3.2"),
    p(
        "motor.srm.stator_pole_arc_deg",
        "beta_s",
        "deg",
        Range(0.1, 90.0),
        "stator pole arc, below the stator pole pitch 360/N_s",
        "docs/MODEL.md §11",
    ),
    p(
        "motor.srm.rotor_pole_arc_deg",
        "beta_r",
        "deg",
        Range(0.1, 90.0),
        "rotor pole arc; stator_pole_arc_deg + rotor_pole_arc_deg at most the rotor pole pitch 360/N_r",
        "docs/MODEL.md §11",
    ),
    p(
        "motor.srm.phase_structure_deg",
        "beta_kj",
        "deg",
        Range(-360.0, 360.0),
        "angles of the phases' pole pairs, phase by phase (m*q values; unset: the winding rule, 0, 45, 90, 135 for 8/6) (each)",
        "paper §3.2; docs/MODEL.md §11 (topology)",
    ),
    p("motor.srm.initial_angle_deg", "theta_0", "deg", Range(-360.0, 360.0), "rotor angle at the start of the run", "docs/MODEL.md §11"),
    p(
        "motor.srm.uemf_scale",
        "k_u",
        "-",
        Range(0.0, 10.0),
        "UEMF strength factor on Eq. 14 (1 = the paper's equation; the default is a calibration)",
        "docs/MODEL.md §11 (calibration)",
    ),
    p(
        "motor.control.theta_on_deg",
        "theta_on",
        "deg",
        Rule("in [0, 360/N_r), inside the rotor pole pitch; unset: 28 x (360/N_r)/60, the paper's 28 for 8/6"),
        "turn-on angle (0 = unaligned)",
        "paper §3.3",
    ),
    p(
        "motor.control.theta_off_deg",
        "theta_off",
        "deg",
        Rule("after theta_on_deg, at most the pole pitch 360/N_r; unset: the pitch, the paper's 60 for 8/6"),
        "turn-off angle",
        "paper §3.3",
    ),
    p("motor.control.current_limit", "i_ref", "A", Range(0.0, 1e4), "chopping current limit", "paper §3.3"),
    p(
        "motor.control.hysteresis_band",
        "",
        "A",
        Rule("at least 0, at most current_limit"),
        "full width of the hysteresis band",
        "docs/MODEL.md §11",
    ),
    p("motor.control.mode", "", "", Choice(&["hard", "soft"]), "hard (-V_dc) | soft (0 V) chopping", "docs/MODEL.md §11"),
    p(
        "motor.control.sample_period",
        "",
        "s",
        Range(1e-7, 1e-3),
        "chopping controller sample period, a whole multiple of simulation.dt",
        "docs/MODEL.md §11",
    ),
    p(
        "motor.control.cutoff_speed",
        "",
        "m/s",
        Range(0.0, 50.0),
        "wheel surface speed below which the motor stops exciting",
        "docs/MODEL.md §11",
    ),
    p(
        "motor.eccentricity.static_x",
        "eps_x",
        "-",
        Range(-0.95, 0.95),
        "static longitudinal eccentricity, fraction of the air gap l_g",
        "paper §4.2.1",
    ),
    p("motor.eccentricity.static_y", "", "-", Range(-0.95, 0.95), "static vertical eccentricity, fraction of the air gap l_g", "-"),
    p(
        "motor.eccentricity.dynamic_x",
        "eps_x(D)",
        "",
        Flag,
        "dynamic longitudinal eccentricity eps_x = scale * eps_y",
        "docs/MODEL.md §11 (eps_x(D))",
    ),
    p("motor.eccentricity.dynamic_x_scale", "", "-", Range(0.0, 10.0), "std of eps_x(D) over std of eps_y", "docs/MODEL.md §11 (eps_x(D))"),
    p(
        "motor.eccentricity.dynamic_y",
        "eps_y",
        "",
        Flag,
        "vertical eccentricity from the suspension, z_stator - z_rotor",
        "docs/MODEL.md §4",
    ),
    p(
        "motor.longitudinal_uemf",
        "",
        "",
        Choice(&["none", "paper"]),
        "path of F_ul: none (internal force) | paper (into the vehicle balance)",
        "docs/MODEL.md §11",
    ),
    p("motor.allow_unstable", "", "", Flag, "run a scenario that fails the static UEMF stability check", "-"),
    p(
        "motor.mode",
        "",
        "",
        Choice(&["drive", "idle"]),
        "the motor at cruise: drive (holds the speed) | idle (de-energised, speed prescribed)",
        "docs/MODEL.md §13",
    ),
    p(
        "motor.map.file",
        "",
        "",
        Text,
        "a TOML file of the map machine's tables (the keys of [motor.map]), relative to the scenario file; read when the scenario is loaded",
        "docs/MODEL.md §14",
    ),
    p("motor.map.source", "", "", Text, "where the map's tables come from (free text)", "-"),
    p(
        "motor.map.speeds_rad_s",
        "omega",
        "rad/s",
        Numbers("a list of at least two wheel speeds >= 0 in rad/s, increasing"),
        "wheel speeds of the map's tables",
        "docs/MODEL.md §14",
    ),
    p(
        "motor.map.demands_n_m",
        "d",
        "N*m",
        Numbers("a list of at least two torque commands in N*m, increasing"),
        "the drive's torque commands of the map's table",
        "docs/MODEL.md §14",
    ),
    p(
        "motor.map.torque_n_m",
        "T(omega, d)",
        "N*m",
        Numbers("a table of torques in N*m: one row per speed, one value per command"),
        "the torque the map machine delivers for a command at a speed",
        "docs/MODEL.md §14",
    ),
    p(
        "motor.map.braking_torque_n_m",
        "T_b(omega)",
        "N*m",
        Numbers("a list of torques in N*m, one per speed (<= 0 brakes)"),
        "the map machine's torque in a braking window",
        "docs/MODEL.md §14",
    ),
    p("motor.map.time_constant", "tau_m", "s", Range(1e-5, 10.0), "time constant of the map machine's torque lag", "docs/MODEL.md §14"),
    p(
        "motor.map.cutoff_speed",
        "v_c",
        "m/s",
        Range(0.0, 30.0),
        "wheel surface speed below which the map machine's braking torque is off",
        "docs/MODEL.md §14",
    ),
    p(
        "motor.drive.angle_table",
        "",
        "km/h, deg, deg",
        Numbers(
            "rows {speed_kmh, theta_on_deg, theta_off_deg} in increasing speed; theta_on in [-pitch/2, pitch/2), theta_off after it, at most the pitch",
        ),
        "motoring windows against speed (unset: the measured table of docs/MODEL.md §13)",
        "docs/MODEL.md §13",
    ),
    p(
        "motor.drive.current_max",
        "i_max",
        "A",
        Range(0.0, 1e4),
        "largest chopping current of the drive (unset: the top of the fitted magnetics)",
        "docs/MODEL.md §13",
    ),
    p("motor.drive.speed_kp", "K_P,v", "N*s", Range(0.0, 1e6), "speed loop proportional gain, N*m per m/s", "docs/MODEL.md §13 (tuned)"),
    p("motor.drive.speed_ki", "K_I,v", "N", Range(0.0, 1e7), "speed loop integral gain, N*m/s per m/s", "docs/MODEL.md §13 (tuned)"),
    p(
        "motor.drive.sample_period",
        "",
        "s",
        Range(1e-6, 0.1),
        "drive controller sample period, a whole multiple of simulation.dt",
        "docs/MODEL.md §13",
    ),
    p("motor.drive.traction_control", "", "", Flag, "traction control caps the torque when the wheel spins", "docs/MODEL.md §13"),
    p(
        "motor.drive.tc_target_slip",
        "lambda*_tc",
        "-",
        Range(0.0, 1.0),
        "spin (traction slip magnitude) traction control holds (unset: the surface's lambda*)",
        "paper Table 1 (as the ABS target)",
    ),
    p(
        "motor.drive.tc_kp",
        "K_P,tc",
        "N*m",
        Range(0.0, 1e7),
        "traction control proportional gain, per unit slip",
        "docs/MODEL.md §13 (tuned)",
    ),
    p(
        "motor.drive.tc_ki",
        "K_I,tc",
        "N*m/s",
        Range(0.0, 1e9),
        "traction control integral gain, per unit slip",
        "docs/MODEL.md §13 (tuned)",
    ),
    p(
        "motor.drive.tc_gain_rolloff_speed",
        "v_g",
        "m/s",
        Range(0.0, 50.0),
        "below this speed the traction control gains scale by v / v_g",
        "docs/MODEL.md §13",
    ),
    // ---- numerics
    p("simulation.dt", "dt", "s", Range(1e-7, 1e-3), "fixed RK4 step", "docs/MODEL.md §8 (convergence study)"),
    p(
        "simulation.output_interval",
        "",
        "s",
        Rule("a whole multiple of simulation.dt, up to 10 s"),
        "interval between recorded samples",
        "-",
    ),
    p("simulation.t_max", "", "s", Range(1e-3, 3600.0), "longest measurement window", "-"),
    p(
        "simulation.lead_in_dt",
        "",
        "s",
        Rule("a whole multiple of simulation.dt, up to 1e-3 s (default: the largest not above 1e-4 s)"),
        "step of the constant-speed lead-in (motor off)",
        "docs/MODEL.md §8 (convergence study)",
    ),
    // ---- vehicle
    p(
        "vehicle.kind",
        "",
        "",
        Choice(&["quarter", "half"]),
        "the vehicle the corners make: the quarter car | the half car (pitch plane)",
        "docs/MODEL.md §15",
    ),
    v("half", "vehicle.wheelbase", "L", "m", Range(0.5, 10.0), "wheelbase", "docs/MODEL.md §15"),
    v(
        "half",
        "vehicle.cg_to_front",
        "a",
        "m",
        Rule("inside the wheelbase, in (0, L) (default: L/2)"),
        "front axle to the sprung mass's centre of mass",
        "docs/MODEL.md §15",
    ),
    v("half", "vehicle.cg_height", "h", "m", Range(0.05, 3.0), "height of the sprung mass's centre of mass", "docs/MODEL.md §15"),
    v(
        "half",
        "vehicle.pitch_inertia",
        "I_y",
        "kg*m^2",
        Positive,
        "pitch inertia of the half car's sprung mass about its centre of mass (default: M_s a b)",
        "docs/MODEL.md §15",
    ),
    v("half", "vehicle.lock_pitch", "", "", Flag, "hold the pitch at zero", "docs/MODEL.md §15"),
    p(
        "simulation.integrator",
        "",
        "",
        Choice(&["reference", "multirate"]),
        "integrator of the window and of the constant-speed analyses (Fig. 5 map, Floquet scan): reference (RK4 at dt) | multirate (one motor evaluation per dt for the currents, a linearly implicit trapezoid for the wheel, RK4 at macro_dt for the slow states)",
        "docs/MODEL.md §8 (multirate integrator)",
    ),
    p(
        "simulation.macro_dt",
        "H",
        "s",
        Rule(
            "a whole multiple of simulation.dt, up to 1e-3 s, dividing the output interval and the ABS sample period (default: the largest not above 1e-4 s)",
        ),
        "macro step of the slow states in the multirate integrator",
        "docs/MODEL.md §8 (convergence study)",
    ),
    p(
        "simulation.v_stop",
        "v_stop",
        "m/s",
        Rule("in [0.001, half the initial speed]"),
        "speed that ends a braking run",
        "docs/MODEL.md §2 (slip near standstill)",
    ),
];
