"""The DVAS absorber's stiffness k_d against its damping c_d: sprung-mass acceleration (comfort)
against tire deflection (road holding) on an ISO-C road at 60 km/h, three road seeds each,
swept in parallel by iwmsim and plotted if matplotlib is installed.

Run: python examples/python/dvas_tradeoff.py
Needs: pandas (`pip install "./crates/iwmsim-py[pandas]"`); matplotlib for the plot (`[plot]`).
"""

import iwmsim

try:
    import pandas  # noqa: F401  (iwmsim.sweep returns a DataFrame when pandas is installed)
except ImportError:
    raise SystemExit('this example needs pandas: pip install "./crates/iwmsim-py[pandas]"')

table = iwmsim.sweep(
    preset="dvas-asphalt-60kmh",
    set={"road.profile.class": "C", "manoeuvre.lead_in_s": 1.0},
    grid={"suspension.dvas.k_d": [30e3, 53e3, 80e3], "suspension.dvas.c_d": [1000.0, 1900.0, 3000.0]},
    seeds=[1, 2, 3],
    out="out/dvas-tradeoff",
)
means = table.groupby(["suspension.dvas.k_d", "suspension.dvas.c_d"])[["sma_rms_m_s2", "td_rms_m"]].mean()
print(means)
try:
    import matplotlib.pyplot as plt
except ImportError:
    print("(install matplotlib for the plot)")
else:
    fig, ax = plt.subplots(figsize=(5, 4))
    for (k_d, c_d), row in means.iterrows():
        ax.plot(row["td_rms_m"] * 1e3, row["sma_rms_m_s2"], "o")
        ax.annotate(f"{k_d / 1e3:.0f} kN/m, {c_d:.0f} N·s/m", (row["td_rms_m"] * 1e3, row["sma_rms_m_s2"]), fontsize=7)
    ax.set_xlabel("tire deflection RMS [mm]")
    ax.set_ylabel("sprung-mass acceleration RMS [m/s²]")
    ax.set_title("DVAS k_d × c_d, ISO-C, 60 km/h braking")
    fig.tight_layout()
    fig.savefig("out/dvas-tradeoff/tradeoff.png", dpi=200)
    print("-> out/dvas-tradeoff/tradeoff.png")
