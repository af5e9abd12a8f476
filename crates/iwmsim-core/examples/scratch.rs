use iwmsim_core::*;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    for surf in ["dry_asphalt", "dry_cobblestone", "wet_asphalt", "snow"] {
        for v in [20.0, 40.0, 80.0] {
            let mut s = Scenario::default();
            s.road.surface = surf.into();
            s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: v, lead_in_s: 0.5 };
            if let BrakeControllerSpec::AbsPid(p) = &mut s.brake.controller { p.kp = a[0]; p.ki = a[1]; p.kd = a[2]; p.gain_rolloff_speed = a[3]; p.handover_speed = a[4]; }
            let mut sim = s.build().unwrap();
            match sim.run(&mut NoRecorder) { Ok(o) => {
            let m = &o.metrics;
            println!("{surf:16} {v}: S={:7.3} ratio={:.4} peak={:.3} mean_slip={:.3} err={:.4}",
              m.braking_distance_m.unwrap_or(f64::NAN), m.braking_distance_ratio.unwrap_or(f64::NAN), m.peak_slip, m.abs_mean_slip.unwrap_or(0.0), m.abs_slip_error_rms.unwrap_or(0.0)); }
              Err(e) => println!("{surf} {v}: {e}") }
        }
    }
}
