"""A brake controller written in Python closes the loop: a PI on the wheel slip, sampled at
1 kHz, drives the corner's hydraulic brake through the stepping API (brake.controller.kind =
"external"), and the stop is compared with the built-in slip PID's.

Run: python examples/python/abs_controller.py
Needs: iwmsim with numpy only (`pip install ./crates/iwmsim-py`).
"""

import iwmsim

sim = iwmsim.Simulation(set={"brake.controller.kind": "external"})
kp, ki, target, ts = 8000.0, 1.5e5, 0.17, 1e-3
integral, cmd = 0.0, 0.0
sim.advance_to(0.0)  # the lead-in at constant speed
k = 0
while not sim.done:
    o = sim.outputs
    error = o["slip"] - target
    if o["v"] > 0.5:
        integral = min(0.0, max(-3000.0, integral + ki * ts * error))
        cmd = min(0.0, max(-3000.0, kp * error + integral))
    # Near standstill the last command is held.
    sim.inputs = {"brake_torque_cmd": cmd}
    k += 1
    sim.advance_to(k * ts)
mine = sim.finish()["metrics"]
builtin = iwmsim.run(timeseries=False).metrics
for name in ["braking_distance_m", "braking_duration_s"]:
    print(f"{name:24s} Python PI {mine[name]!s:>22}   built-in PID {builtin[name]}")
