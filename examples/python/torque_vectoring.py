"""Torque vectoring on the full vehicle, written in Python: the four in-wheel motors' torque
demands (the stepping API's motor_torque_demand_fl ... _rr) put a yaw moment on the car from a
left/right torque difference, and a PI on the yaw rate holds a target 30 % above what the
steering alone gives. A second PI on the speed sets the torque the four share. The same car
without the vectoring (only the speed PI) is run beside it.

Run: python examples/python/torque_vectoring.py
Needs: iwmsim with numpy only (`pip install ./crates/iwmsim-py`).
"""

import iwmsim

SETS = {
    "vehicle.kind": "full",
    "suspension.structure": "dvas",
    "road.profile.kind": "flat",
    "manoeuvre.kind": "cruise",
    "manoeuvre.speed_kmh": 50.0,
    "manoeuvre.duration_s": 5.0,
    "manoeuvre.lead_in_s": 0.5,
}
STEER = 0.02  # rad, the front wheels' angle from t = 0
TS = 1e-3  # s, the controllers' sample period


def drive(vectoring: bool, target: float) -> tuple:
    """Runs the car; returns (its yaw rate at the end [rad/s], the largest torque difference [N*m])."""
    sim = iwmsim.Simulation(preset="traction-8-6", set=SETS)
    sim.advance_to(0.0)  # the lead-in, straight at constant speed
    v_target = sim.outputs["v"]
    speed_i, yaw_i, largest = 0.0, 0.0, 0.0
    k = 0
    while not sim.done:
        o = sim.outputs
        e_v = v_target - o["v"]
        speed_i += 200.0 * TS * e_v
        base = 20.0 + 150.0 * e_v + speed_i  # N*m at each wheel
        diff = 0.0
        if vectoring:
            e_r = target - o["yaw_rate"]
            yaw_i = min(300.0, max(-300.0, yaw_i + 12000.0 * TS * e_r))
            diff = min(300.0, max(-300.0, 800.0 * e_r + yaw_i))
            largest = max(largest, abs(diff))
        # A positive difference drives the right wheels harder: the car yaws to the left.
        left, right = base - diff, base + diff
        sim.inputs = {"steer": STEER, "motor_torque_demand_fl": left, "motor_torque_demand_rl": left,
                      "motor_torque_demand_fr": right, "motor_torque_demand_rr": right}
        k += 1
        sim.advance_to(k * TS)
    r = sim.outputs["yaw_rate"]
    sim.finish()
    return r, largest


passive, _ = drive(False, 0.0)
target = 1.3 * passive
vectored, largest = drive(True, target)
print(f"yaw rate, steering alone      {passive:.4f} rad/s")
print(f"yaw rate, torque vectoring    {vectored:.4f} rad/s (target {target:.4f}, "
      f"{100 * (vectored / target - 1):+.2f} %), largest left/right difference {largest:.0f} N*m")
