//! One metadata table for every scalar scenario parameter: dotted path (as in a scenario file
//! and `--set`), symbol, unit, meaning and source. It feeds `iwmsim params`; the default value of
//! each entry is read from [`crate::Scenario::default`], so the table cannot disagree with the
//! code (a test checks that every path exists and that every scalar of the default scenario has
//! an entry).

/// Metadata of one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamInfo {
    /// Dotted path in a scenario file.
    pub path: &'static str,
    /// Symbol as in the paper or docs/MODEL.md.
    pub symbol: &'static str,
    /// SI unit (`-` for dimensionless, `` for text and flags).
    pub unit: &'static str,
    /// Meaning.
    pub description: &'static str,
    /// Where the default comes from.
    pub source: &'static str,
}

const fn p(path: &'static str, symbol: &'static str, unit: &'static str, description: &'static str, source: &'static str) -> ParamInfo {
    ParamInfo { path, symbol, unit, description, source }
}

/// Every scalar parameter of a scenario (for the default scenario's variants).
pub const PARAMS: &[ParamInfo] = &[
    p("name", "", "", "scenario name", "-"),
    p("description", "", "", "free text", "-"),
    p("seed", "", "", "seed of the random road phases (ChaCha8)", "-"),
    p("manoeuvre.kind", "", "", "emergency_braking | cruise", "paper §4"),
    p("manoeuvre.speed_kmh", "v0", "km/h", "initial (or cruise) speed", "paper §4.2.1"),
    p("manoeuvre.lead_in_s", "", "s", "constant-speed lead-in before the window", "assumption (stationary ride before braking)"),
    p("road.profile.kind", "", "", "flat | iso8608 | bump | sine", "-"),
    p("road.profile.class", "", "", "ISO 8608 roughness class A-H", "paper §4.2.1"),
    p("road.profile.level", "", "", "geometric_mean | upper_limit", "MODEL-NOTES §2"),
    p("road.profile.n_min", "n1", "cycles/m", "lowest spatial frequency", "MODEL-NOTES §2"),
    p("road.profile.n_max", "n2", "cycles/m", "highest spatial frequency", "MODEL-NOTES §2"),
    p("road.profile.harmonics", "M", "-", "number of harmonics", "MODEL-NOTES §2"),
    p("road.profile.grid_step", "dx", "m", "grid step of the generated profile", "assumption (interpolation error < 0.2 %)"),
    p("road.profile.waviness", "w", "-", "PSD exponent", "ISO 8608"),
    p("road.surface", "", "", "surface preset (paper Table 1, corrected)", "paper Table 1"),
    p("road.friction.c1", "c1", "-", "Burckhardt c1", "paper Table 1 (from the surface preset)"),
    p("road.friction.c2", "c2", "-", "Burckhardt c2", "paper Table 1 (from the surface preset)"),
    p("road.friction.c3", "c3", "-", "Burckhardt c3", "paper Table 1 (from the surface preset)"),
    p("road.slope_deg", "alpha", "deg", "road slope, uphill positive", "-"),
    p("quarter_car.m_b", "m_b", "kg", "sprung mass", "paper Table 2"),
    p("quarter_car.k_s", "k_s", "N/m", "suspension stiffness", "paper Table 2"),
    p("quarter_car.c_s", "c_s", "N*s/m", "suspension damping", "paper Table 2"),
    p("quarter_car.k_t", "k_t", "N/m", "tire vertical stiffness", "paper Table 2"),
    p("quarter_car.c_t", "c_t", "N*s/m", "tire vertical damping", "assumption (absent from Eq. 1)"),
    p("quarter_car.r_e", "R_e", "m", "effective rolling radius", "paper Table 2"),
    p("quarter_car.j_wheel", "J", "kg*m^2", "wheel + rotor moment of inertia", "paper Table 2"),
    p("suspension.structure", "", "", "traditional (Eq. 1) | dvas (Eq. 3)", "paper §2"),
    p("suspension.traditional.m_sa", "m_sa", "kg", "stator + axle + wheel-carrier mass", "paper Table 2"),
    p("suspension.traditional.m_wa", "m_wa", "kg", "rotor + tire mass", "paper Table 2"),
    p("suspension.traditional.k_sa", "k_sa", "N/m", "motor bearing stiffness", "paper Table 2"),
    p("suspension.traditional.c_sa", "c_sa", "N*s/m", "motor bearing damping", "assumption (absent from Eq. 1)"),
    p("suspension.dvas.m_s1", "m_s1", "kg", "knuckle + axle + tire mass", "paper Table 2"),
    p("suspension.dvas.m_s", "m_s", "kg", "stator mass", "paper Table 2 (printed m_c, E4)"),
    p("suspension.dvas.m_r", "m_r", "kg", "rotor + disc mass", "paper Table 2"),
    p("suspension.dvas.k_d", "k_d", "N/m", "DVAS absorber stiffness", "paper Table 2"),
    p("suspension.dvas.c_d", "c_d", "N*s/m", "DVAS absorber damping", "paper Table 2"),
    p("suspension.dvas.k_b", "k_b", "N/m", "motor bearing stiffness", "paper Table 2"),
    p("suspension.dvas.c_b", "c_b", "N*s/m", "motor bearing damping", "MODEL-NOTES E13"),
    p("tire.load", "", "", "static | dynamic normal load (E7)", "MODEL-NOTES E7"),
    p("tire.rolling_resistance", "f_r", "-", "rolling resistance coefficient", "MODEL-NOTES §2"),
    p("tire.slip_v_min", "v_min", "m/s", "smallest slip denominator", "MODEL-NOTES E21"),
    p("tire.rolling_v_eps", "v_roll", "m/s", "speed over which rolling resistance fades in", "assumption (regularisation)"),
    p("tire.brake_omega_eps", "omega_eps", "rad/s", "wheel speed over which the brake friction torque builds up", "assumption (regularisation)"),
    p("aero.rho", "rho", "kg/m^3", "air density", "MODEL-NOTES §2"),
    p("aero.cd", "C_d", "-", "drag coefficient", "MODEL-NOTES §2"),
    p("aero.area", "A", "m^2", "frontal area carried by the corner (2.2/4)", "MODEL-NOTES §2"),
    p("brake.controller.kind", "", "", "abs_pid | constant | none", "paper Eq. 17"),
    p("brake.controller.kp", "K_P", "N*m", "proportional gain per unit slip", "tuned (docs/MODEL.md)"),
    p("brake.controller.ki", "K_I", "N*m/s", "integral gain per unit slip", "tuned (docs/MODEL.md)"),
    p("brake.controller.kd", "K_D", "N*m*s", "derivative gain per unit slip", "tuned (docs/MODEL.md)"),
    p("brake.controller.derivative_filter", "T_f", "s", "derivative filter time constant", "assumption"),
    p("brake.controller.sample_period", "T_s", "s", "ABS sample period", "MODEL-NOTES §2"),
    p("brake.controller.target_slip", "lambda*", "-", "target slip (default: the surface's Table 1 value)", "paper Table 1"),
    p("brake.controller.handover_speed", "v_h", "m/s", "speed below which the ABS holds its command", "MODEL-NOTES E21"),
    p("brake.controller.gain_rolloff_speed", "v_g", "m/s", "below it the gains scale with v / v_g (0: constant gains)", "tuned (docs/MODEL.md)"),
    p("brake.controller.torque", "|T|", "N*m", "constant brake torque (kind = constant)", "-"),
    p("brake.actuator.tau", "tau", "s", "hydraulic actuator lag", "MODEL-NOTES §2"),
    p("brake.actuator.torque_max", "T_max", "N*m", "largest brake torque magnitude", "MODEL-NOTES §2"),
    p("simulation.dt", "dt", "s", "fixed RK4 step", "convergence study (docs/MODEL.md)"),
    p("simulation.output_interval", "", "s", "interval between recorded samples", "-"),
    p("simulation.t_max", "", "s", "longest measurement window", "-"),
    p("simulation.v_stop", "v_stop", "m/s", "speed that ends a braking run", "MODEL-NOTES E21"),
];
