"""The library's slip PID (Eq. 17 of the paper in incremental form, with its onset pre-fill, gain
roll-off and hand-over; docs/MODEL.md §6) written in Python, so a test can close the brake loop
from outside (through the stepping API or an FMU) and compare with the built-in controller."""

import math

import iwmsim


class SlipPid:
    """One sample per call of `command(slip, v)`, every `params["sample_period"]` seconds."""

    def __init__(self, builtin):
        """`builtin` is `iwmsim.run(...)` of the scenario with its built-in ABS: its settings,
        target slip, friction curve, static load and actuator limit are read from it."""
        sim = iwmsim.Simulation(builtin.scenario)
        pid = sim.abs_settings()
        self.p, self.target = pid["params"], pid["target"]
        sc = builtin.scenario
        c = sc["road"]["friction"]
        mu = c["c1"] * (1.0 - math.exp(-c["c2"] * self.target)) - c["c3"] * self.target
        load = builtin.summary["model"]["static_tire_load_n"]
        self.prefill = self.p["prefill"] * mu * load * sc["quarter_car"]["r_e"]
        self.t_max = sc["brake"]["actuator"]["torque_max"]
        self.ts = self.p["sample_period"]
        self.out = self.prev = self.deriv = 0.0
        self.k = 0

    def command(self, slip, v):
        p, ts, t_max = self.p, self.ts, self.t_max
        if v < p["handover_speed"]:
            return self.out
        e = slip - self.target
        if self.k == 0:
            self.out, self.prev = -min(self.prefill, t_max), e
        de = (e - self.prev) / ts if self.k > 0 else 0.0
        d = self.deriv + ts / (p["derivative_filter"] + ts) * (de - self.deriv)
        g = v / p["gain_rolloff_speed"] if v < p["gain_rolloff_speed"] else 1.0
        step = g * (p["kp"] * (e - self.prev) + p["ki"] * ts * e + p["kd"] * (d - self.deriv))
        self.out = min(0.0, max(-t_max, self.out + step))
        self.prev, self.deriv = e, d
        pulse = -self.prefill if self.k * ts < p["prefill_boost_s"] - 0.5 * ts else 0.0
        self.k += 1
        return min(0.0, max(-t_max, self.out + pulse))
