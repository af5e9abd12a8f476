"""A DVAS design study from Python: the modes with and without the motor's UEMF stiffness, the
analytic ride RMS on ISO C at 60 km/h, and a small particle-swarm tuning of the absorber's k_d
and c_d for comfort against road holding (the Pareto front).

Run: python examples/python/design_study.py
Needs: iwmsim with numpy only (`pip install ./crates/iwmsim-py`).
"""

import os

import iwmsim

modes = iwmsim.modes(set={"suspension.structure": "dvas"}, speed_kmh=40.0, out="out/design/modes")
for m, u in zip(modes["modes"], modes["modes_with_uemf"]):
    print(f"mode {m['frequency_hz']:8.3f} Hz  zeta {m['damping_ratio']:.3f}   with the UEMF {u['frequency_hz']:8.3f} Hz")

frf = iwmsim.frf(set={"suspension.structure": "dvas"}, iso_class="C", speed_kmh=60.0, out="out/design/frf")
print("analytic ride RMS:", frf["rms"])

problem = "out/design/absorber.toml"
os.makedirs("out/design", exist_ok=True)
with open(problem, "w") as f:
    f.write(
        """
[set]
"suspension.structure" = "dvas"
"manoeuvre.speed_kmh" = 60.0
"road.profile.class" = "C"

[parameters]
"suspension.dvas.k_d" = [10000.0, 200000.0]
"suspension.dvas.c_d" = [100.0, 8000.0]

[[objective]]
name = "sma_rms"
minimize = { "linear.sma_rms_m_s2" = 1.0 }

[[objective]]
name = "td_rms"
minimize = { "linear.td_rms_m" = 1.0 }

[swarm]
particles = 12
iterations = 10
"""
    )
result = iwmsim.optimize(problem, out="out/design/optimize")
best = result["best"]
print(f"front of {result['front_size']} points; knee: {best['parameters']} -> {best['objectives']}")
print("files:", ", ".join(result["files"]))
