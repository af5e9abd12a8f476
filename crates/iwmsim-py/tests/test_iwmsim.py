"""The Python package against the command line and against the built-in controller: the same
engine gives the same numbers, bit for bit."""

import json
import math
import os
import subprocess

import pytest

import iwmsim
from slip_pid import SlipPid

BIN = os.environ.get("IWMSIM_BIN", "iwmsim")


def cli(*args, cwd):
    done = subprocess.run([BIN, *args], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


@pytest.mark.parametrize("preset", ["default", "fig7-cobblestone-40kmh", "dvas-asphalt-60kmh"])
def test_run_equals_the_cli_summary_bit_for_bit(preset, tmp_path):
    cli("run", "--preset", preset, "--out", "r", "-q", "--no-timeseries", cwd=tmp_path)
    with open(tmp_path / "r" / "summary.json") as f:
        summary = json.load(f)
    r = iwmsim.run(preset=preset)
    assert r.metrics == summary["metrics"]
    assert r.scenario == summary["scenario"]
    assert r.status == "ok" and r.stop_reason == summary["stop_reason"]


def test_a_missing_optional_dependency_names_the_extra_that_installs_it(monkeypatch):
    r = iwmsim.run(set={"manoeuvre.speed_kmh": 20, "manoeuvre.lead_in_s": 0.1})
    # An entry of None in sys.modules makes the import fail as if the package were absent.
    monkeypatch.setitem(__import__("sys").modules, "polars", None)
    monkeypatch.setitem(__import__("sys").modules, "pandas", None)
    for call, extra in [(r.to_polars, "polars"), (r.to_pandas, "pandas")]:
        with pytest.raises(ModuleNotFoundError) as e:
            call()
        assert f"iwmsim-py[{extra}]" in str(e.value) and e.value.name == extra


def test_run_takes_a_dict_a_toml_string_and_a_path(tmp_path):
    base = iwmsim.run(set={"manoeuvre.speed_kmh": 30.0}, timeseries=False).metrics
    text = "[manoeuvre]\nspeed_kmh = 30.0\n"
    (tmp_path / "s.toml").write_text(text)
    assert iwmsim.run(text, timeseries=False).metrics == base
    assert iwmsim.run(str(tmp_path / "s.toml"), timeseries=False).metrics == base
    assert iwmsim.run({"manoeuvre": {"speed_kmh": 30.0}}, timeseries=False).metrics == base


def test_timeseries_are_numpy_arrays_with_units():
    r = iwmsim.run()
    t, v = r.timeseries["t"], r.timeseries["v"]
    assert t.shape == v.shape and t.shape[0] > 2500
    assert t[0] < 0 and v[-1] < 0.1, "lead-in first, the stop last"
    assert r.units["v"] == "m/s" and r.units["sma"] == "m/s^2"
    df = r.to_pandas()
    assert list(df.columns)[:2] == ["t [s]", "x [m]"]


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"quarter_car.m_b": -3.0}, "quarter_car.m_b"),
        ({"quarter_car.m_bb": 3.0}, "quarter_car.m_bb"),
        ({"road.profile.height": 0.1}, "road.profile.height"),
        ({"motor.eccentricity.static_x": 40.0}, "motor.eccentricity.static_x"),
        ({"vehicle.kind": "full", "vehicle.track_front": -1.0}, "vehicle.track_front"),
    ],
)
def test_a_bad_set_raises_scenario_error_naming_the_field(overrides, field):
    with pytest.raises(iwmsim.ScenarioError) as e:
        iwmsim.run(set=overrides)
    assert e.value.field == field
    assert isinstance(e.value, ValueError) and e.value.allowed


@pytest.mark.parametrize(
    "overrides, allowed",
    [
        ({"quarter_car.m_b": "abc"}, "a finite number in [1, 100000] kg"),
        ({"quarter_car.m_b": -1}, "a finite number in [1, 100000] kg"),
        ({"road.surface": "mud"}, "one of dry_asphalt, wet_asphalt, dry_concrete, wet_cobblestone, dry_cobblestone, snow, ice"),
    ],
)
def test_allowed_holds_what_is_allowed_alone_in_python_words(overrides, allowed):
    """Regression: .allowed held the whole message, and the message spoke of --set."""
    with pytest.raises(iwmsim.ScenarioError) as e:
        iwmsim.run(set=overrides)
    assert e.value.allowed == allowed
    assert "--set" not in str(e.value) and str(e.value).startswith(f"set {e.value.field} = ")


def test_an_unknown_key_lists_its_sections_keys_as_allowed():
    with pytest.raises(iwmsim.ScenarioError) as e:
        iwmsim.run(set={"manoeuvre.speed": 30})
    assert "manoeuvre.speed_kmh" in str(e.value)
    keys = e.value.allowed.split(", ")
    assert "manoeuvre.speed_kmh" in keys and "manoeuvre.kind" in keys and all(k.startswith("manoeuvre.") for k in keys)


def test_a_python_pid_closes_the_brake_loop_like_the_built_in_one():
    """The library's slip PID written in Python (slip_pid.py), with the built-in's gains and
    sample period, drives the `external` brake: the stop is the built-in one within 1e-9."""
    builtin = iwmsim.run(timeseries=False)
    sim = iwmsim.Simulation(set={"brake.controller.kind": "external"})
    pid = SlipPid(builtin)
    sim.advance_to(0.0)
    while not sim.done:
        o = sim.outputs
        sim.inputs = {"brake_torque_cmd": pid.command(o["slip"], o["v"])}
        sim.advance_to(round(sim.time / pid.ts) * pid.ts + pid.ts)
    got = sim.finish()["metrics"]
    for name in ["braking_distance_m", "braking_duration_s", "hydraulic_brake_energy_j"]:
        assert abs(got[name] / builtin.metrics[name] - 1.0) < 1e-9, name


def test_a_simulation_refuses_off_grid_times_and_bad_inputs():
    sim = iwmsim.Simulation()
    with pytest.raises(iwmsim.ScenarioError) as e:
        sim.advance_to(0.5e-5)
    assert e.value.field == "t"
    with pytest.raises(iwmsim.ScenarioError) as e:
        sim.inputs = {"theta_off_deg": 10.0}
    assert e.value.field == "inputs.theta_off_deg"
    with pytest.raises(iwmsim.ScenarioError):
        sim.inputs = {"no_such_input": 1.0}


def test_sweep_equals_the_cli_sweep(tmp_path):
    spec = '[set]\n"manoeuvre.lead_in_s" = 0.2\n[grid]\n"manoeuvre.speed_kmh" = [20.0, 30.0]\n"motor.eccentricity.static_x" = [0.0, 0.4]\n'
    (tmp_path / "s.toml").write_text("seeds = [1, 2]\n" + spec)
    cli("sweep", "s.toml", "--out", "cli", "-q", cwd=tmp_path)
    import pandas as pd

    expected = pd.read_csv(tmp_path / "cli" / "results.csv")
    # The second call reads every case back from the first's records.
    for _ in range(2):
        got = iwmsim.sweep(
            set={"manoeuvre.lead_in_s": 0.2},
            grid={"manoeuvre.speed_kmh": [20.0, 30.0], "motor.eccentricity.static_x": [0.0, 0.4]},
            seeds=[1, 2],
            out=str(tmp_path / "py"),
        )
        pd.testing.assert_frame_equal(got, expected)



def test_a_seed_given_twice_is_refused_and_a_huge_job_count_is_capped(tmp_path):
    fast = {"manoeuvre.lead_in_s": 0.0, "manoeuvre.speed_kmh": 20.0}
    # The road seed varied by the grid: the default seeds give way to it.
    t = iwmsim.sweep(set=fast, grid={"seed": [1, 2]})
    assert sorted(t["seed"].tolist()) == [1, 2]
    # Given beside it, the seed would be varied twice: refused, naming both.
    with pytest.raises(iwmsim.ScenarioError, match="road seed is varied twice"):
        iwmsim.sweep(set=fast, grid={"seed": [1, 2]}, seeds=2)
    with pytest.warns(UserWarning, match="workers asked for, capped at"):
        t = iwmsim.sweep(set=fast, jobs=10**6)
    assert len(t) == 1


def test_finish_after_a_failed_step_says_it_failed():
    # A bearing mode RK4 cannot take at 1 ms: the state diverges in the lead-in.
    sim = iwmsim.Simulation(set={"suspension.traditional.k_sa": 1e10, "simulation.dt": 1e-3, "motor.enabled": False, "brake.controller.sample_period": 1e-3})
    with pytest.raises(Exception) as failed:
        sim.advance_to(1.0)
    done = sim.finish()
    assert done["stop_reason"] == "failed"
    assert done["error"] and done["error"] in str(failed.value)

def test_params_and_presets_list_the_library_tables():
    rows = {p["path"]: p for p in iwmsim.params()}
    assert rows["quarter_car.m_b"]["unit"] == "kg" and rows["quarter_car.m_b"]["default"] == "332.0"
    assert rows["road.profile.height"]["kind"] == "bump"
    assert "paper-equations" in iwmsim.presets()


SHARD_SWEEP = 'name = "shards"\nseeds = [1, 2]\n[set]\n"manoeuvre.lead_in_s" = 0.2\n[grid]\n"manoeuvre.speed_kmh" = [20.0, 30.0]\n"motor.eccentricity.static_x" = [0.0, 0.4]\n'


def test_three_shards_merged_equal_the_unsharded_sweep(tmp_path):
    (tmp_path / "s.toml").write_text(SHARD_SWEEP)
    cli("sweep", "s.toml", "--out", "whole", "-q", cwd=tmp_path)
    for k in (1, 2, 3):
        cli("sweep", "s.toml", "--shard", f"{k}/3", "--out", f"shard{k}", "-q", cwd=tmp_path)
    cli("sweep", "merge", "shard1", "shard2", "shard3", "--out", "merged", "-q", cwd=tmp_path)
    whole = (tmp_path / "whole" / "results.csv").read_text()
    assert (tmp_path / "merged" / "results.csv").read_text() == whole
    # Idempotent: merging again, into one of the shards, gives the same table.
    cli("sweep", "merge", "shard1", "shard2", "shard3", "--out", "merged", "-q", cwd=tmp_path)
    assert (tmp_path / "merged" / "results.csv").read_text() == whole
    # A different sweep is refused.
    (tmp_path / "t.toml").write_text(SHARD_SWEEP.replace("[1, 2]", "[1, 3]"))
    cli("sweep", "t.toml", "--shard", "1/3", "--out", "other", "-q", cwd=tmp_path)
    done = subprocess.run([BIN, "sweep", "merge", "shard1", "other", "--out", "bad"], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 2 and "not shards of one sweep" in done.stderr


def test_a_dask_sweep_on_a_local_cluster_equals_the_local_sweep(tmp_path):
    import distributed
    import iwmsim.dask

    grid = {"manoeuvre.speed_kmh": [20.0, 30.0], "motor.eccentricity.static_x": [0.0, 0.4]}
    overrides = {"manoeuvre.lead_in_s": 0.2}
    local = iwmsim.sweep(set=overrides, grid=grid, seeds=[1, 2], out=str(tmp_path / "local"))
    assert len(local) == 8
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = iwmsim.dask.sweep(client, set=overrides, grid=grid, seeds=[1, 2], out=str(tmp_path / "dask"))
    import pandas as pd

    pd.testing.assert_frame_equal(remote, local)
    for c in ("c0001", "c0008"):
        a = json.loads((tmp_path / "local" / "cases" / c / "summary.json").read_text())
        b = json.loads((tmp_path / "dask" / "cases" / c / "summary.json").read_text())
        for key in ("case_key", "metrics", "scenario", "sets", "status"):
            assert a[key] == b[key], (c, key)


def test_paper_srm_map_and_stability_run_from_python(tmp_path):
    s = iwmsim.stability(out=str(tmp_path / "stab"), from_kmh=60.0, to_kmh=70.0, step_kmh=0.5)
    assert len(s["speeds_kmh"]) == 21 and len(s["growth_rate"]) == 21
    assert (tmp_path / "stab" / "stability.csv").exists()
    m = iwmsim.srm_map(out=str(tmp_path / "map"))
    assert m["strongest"] == (28.0, 60.0), "the paper's choice at 10 km/h"
    p = iwmsim.paper(str(tmp_path / "paper"), quick=True, seeds=1)
    assert p["runs"] == 20 and os.path.exists(p["index"])


def test_the_vehicle_study_runs_from_python(tmp_path):
    """``iwmsim.vehicle_study`` is the command's study: its tables, the runs whose air gap closed
    named, an override applied to every run, and a bad setting refused by name."""
    v = iwmsim.vehicle_study(str(tmp_path / "vs"), quick=True, seeds=1, eccentricity=0.3, set={"vehicle.cg_height": 0.5})
    assert v["runs"] == 20 and os.path.exists(v["index"])
    assert {os.path.basename(f) for f in v["files"]} == {"load_transfer.csv", "load_transfer.md", "eccentric_motor.csv", "eccentric_motor.md"}
    assert any("air gap closed" in f for f in v["failures"])
    index = open(v["index"], encoding="utf-8").read()
    assert "front left ε_x = 0.3" in index and "`vehicle.cg_height=0.5`" in index and "height of 0.5 m" in index
    with pytest.raises(iwmsim.ScenarioError, match="eccentricity = 1.5"):
        iwmsim.vehicle_study(str(tmp_path / "bad"), quick=True, eccentricity=1.5)
    assert not (tmp_path / "bad").exists()


def test_a_machine_preset_runs_with_its_own_phases(tmp_path):
    """The 6/4 preset has three phase channels and brakes with the paper machine's mean torque
    (the presets share its rating); its Fig. 5 optimum is the paper's 28/60 deg on its 90 deg pitch."""
    r = iwmsim.run(preset="srm-6-4", set={"manoeuvre.lead_in_s": 0.0})
    paper = iwmsim.run(set={"manoeuvre.lead_in_s": 0.0}, timeseries=False)
    assert {"i_1", "i_2", "i_3", "u_3"} <= set(r.timeseries) and "i_4" not in r.timeseries
    t, t0 = r.metrics["motor_torque_mean_n_m"], paper.metrics["motor_torque_mean_n_m"]
    assert abs(t / t0 - 1.0) < 0.01, (t, t0)
    m = iwmsim.srm_map(preset="srm-6-4", out=str(tmp_path / "map"))
    assert m["strongest"] == (42.0, 90.0)
    p = iwmsim.paper(str(tmp_path / "paper"), preset="srm-6-4", quick=True, seeds=1, speeds=[20.0])
    assert "of the 6/4 machine (3 phases)" in open(p["index"], encoding="utf-8").read()


def test_the_motor_drives_a_cruise_and_an_acceleration():
    """A cruise drives by default: the speed is held near 60 km/h, the mean torque is the road
    load (26.35 N m for Table 2, closed form), the energy balance closes; idle prescribes the speed.
    An acceleration on snow with the traction preset reaches its target with the spin bounded."""
    cruise = {"manoeuvre.kind": "cruise", "manoeuvre.speed_kmh": 60.0, "manoeuvre.duration_s": 3.0, "manoeuvre.lead_in_s": 0.2}
    r = iwmsim.run(set=cruise)
    m = r.metrics
    assert abs(m["motor_torque_mean_n_m"] / 26.351 - 1.0) < 0.02, m["motor_torque_mean_n_m"]
    v = r.timeseries["v"]
    assert max(abs(x - 60.0 / 3.6) for x in v) < 0.5 / 3.6
    assert max(r.timeseries["motor_torque_cmd"]) > 0.0
    residual = m["bus_energy_j"] - m["motor_work_j"] - m["copper_loss_j"] - m["magnetic_energy_change_j"]
    assert abs(residual) < 1e-3 * m["bus_energy_j"] and 0.5 < m["motor_efficiency"] < 1.0
    idle = iwmsim.run(set={**cruise, "motor.mode": "idle"}, timeseries=False)
    assert idle.metrics["motor_torque_mean_n_m"] == 0.0 and idle.metrics["motor_efficiency"] is None
    a = iwmsim.run(preset="traction-8-6", set={"manoeuvre.kind": "acceleration", "road.surface": "snow", "manoeuvre.lead_in_s": 0.2}, timeseries=False)
    assert a.stop_reason == "target_reached", a.stop_reason
    assert a.metrics["peak_spin"] < 0.14 and a.metrics["acceleration_time_s"] > 0.0


def test_a_stepped_driven_cruise_takes_a_torque_demand():
    """Simulation.inputs["motor_torque_demand"] replaces the speed loop: the command in use is the
    demand and the car speeds up; unset, the loop takes over. The bearing force is a channel and a
    metric (its peak covers the recorded steps)."""
    sim = iwmsim.Simulation(set={"manoeuvre.kind": "cruise", "manoeuvre.speed_kmh": 40.0, "manoeuvre.duration_s": 3.0, "manoeuvre.lead_in_s": 0.2, "road.profile.class": "A"})
    assert "motor_torque_demand" in sim.inputs and sim.inputs["motor_torque_demand"] is None
    sim.advance_to(1.0)
    held, v1 = sim.outputs["motor_torque_cmd"], sim.outputs["v"]
    sim.inputs = {"motor_torque_demand": held + 5.0}
    sim.advance_to(2.0)
    assert sim.outputs["motor_torque_cmd"] == pytest.approx(held + 5.0, abs=1e-12)
    assert sim.outputs["v"] - v1 > 0.02, "5 N*m more for 1 s speeds the car up by about 0.035 m/s"
    sim.inputs = {}
    assert sim.inputs["motor_torque_demand"] is None
    forces = []
    while not sim.done:
        sim.step()
        forces.append(sim.outputs["bearing_force"])
    m = sim.finish()["metrics"]
    # The metric's peak is over every step's start: the recorded states but the last one.
    assert m["bearing_force_peak_n"] >= max(abs(f) for f in forces[:-1]) * (1 - 1e-12) > 0.0
    assert m["bearing_force_rms_n"] > 0.0
    with pytest.raises(iwmsim.ScenarioError):
        sim.inputs = {"motor_torque": 1.0}


def test_ctrl_c_stops_a_long_run_cleanly(tmp_path):
    """A 10-minute cruise interrupted after a second raises KeyboardInterrupt in a few seconds."""
    import signal
    import time

    code = "import iwmsim\ntry:\n    iwmsim.run(set={'manoeuvre.kind': 'cruise', 'manoeuvre.duration_s': 600.0, 'simulation.t_max': 700.0}, timeseries=False)\nexcept KeyboardInterrupt:\n    print('interrupted')\n"
    proc = subprocess.Popen([os.sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    time.sleep(1.5)
    started = time.time()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    assert "interrupted" in out and time.time() - started < 10


def test_a_full_vehicle_runs_with_every_corners_channels():
    r = iwmsim.run(set={"vehicle.kind": "full", "suspension.structure": "dvas", "manoeuvre.speed_kmh": 40.0})
    assert len(r.metrics["corners"]) == 4 and r.metrics["braking_distance_m"] > 5.0
    for name in ["slip_fl", "slip_rr", "yaw_rate", "roll"]:
        assert name in r.timeseries


def test_the_energy_ledger_balances_a_half_cars_stop():
    """The stepping API's energy ledger: over the first 0.2 s of a half car's ABS stop on a rough
    road, the trapezoid integral of the total power over every step equals the change of the
    stored energy within 1e-3 of the brakes' work (the library's test holds every manoeuvre to
    1e-3 over the whole window)."""
    sim = iwmsim.Simulation(set={"vehicle.kind": "half", "suspension.structure": "dvas", "road.profile.class": "C", "manoeuvre.lead_in_s": 0.1})
    sim.advance_to(0.0)
    sim.step()
    ledger = sim.energy()
    assert set(ledger["power_w"]) >= {"brakes", "tyre_slip", "body_moments", "total"}
    e0, p0, t0 = ledger["stored_j"]["total"], ledger["power_w"], sim.time
    work, brakes = 0.0, 0.0
    while sim.time < 0.2:
        sim.step()
        p1 = sim.energy()["power_w"]
        work += 0.5 * (p0["total"] + p1["total"]) * (sim.time - t0)
        brakes += 0.5 * (p0["brakes"] + p1["brakes"]) * (sim.time - t0)
        p0, t0 = p1, sim.time
    de = sim.energy()["stored_j"]["total"] - e0
    assert brakes < -1e3, "the brakes work"
    assert abs(de - work) < 1e-3 * abs(brakes), (de, work, brakes)


def test_a_vehicles_corners_take_their_own_inputs():
    """Each corner's own brake command reaches only its corner: the left wheels braked, the
    right ones rolling, and the car yaws to the left (toward the braked side); an input the
    model cannot take is refused by name."""
    sets = {"vehicle.kind": "full", "suspension.structure": "dvas", "brake.controller.kind": "external", "road.profile.kind": "flat", "manoeuvre.speed_kmh": 60.0}
    sim = iwmsim.Simulation(set=sets)
    names = [n for n, _, _ in sim.input_vars()]
    assert {"brake_torque_cmd_fl", "motor_torque_demand_rr", "steer"} <= set(names)
    sim.advance_to(0.0)
    sim.inputs = {"brake_torque_cmd_fl": -400.0, "brake_torque_cmd_rl": -400.0}
    sim.advance_to(0.5)
    o = sim.outputs
    assert (o["brake_torque_cmd_fl"], o["brake_torque_cmd_fr"]) == (-400.0, 0.0)
    assert o["yaw_rate"] > 1e-3
    with pytest.raises(iwmsim.ScenarioError) as e:
        sim.inputs = {"steer": 2.0}
    assert e.value.field == "inputs.steer"
    half = iwmsim.Simulation(set={"vehicle.kind": "half"})
    assert "brake_torque_cmd_r" in [n for n, _, _ in half.input_vars()]
    with pytest.raises(iwmsim.ScenarioError) as e:
        half.inputs = {"steer": 0.01}  # a half car does not steer: not one of its inputs
    assert e.value.field == "steer" and "brake_torque_cmd_f" in e.value.allowed


def test_a_vehicles_modes_and_frf(tmp_path):
    m = iwmsim.modes(set={"vehicle.kind": "full"}, out=str(tmp_path / "m"))
    labels = [mode["label"] for mode in m["modes"]]
    assert {"bounce", "pitch", "roll"} <= set(labels)
    f = iwmsim.frf(set={"vehicle.kind": "half"}, out=str(tmp_path / "f"))
    assert f["kind"] == "half car" and f["rms"]["pitch_accel_rad_s2"] > 0.0


@pytest.mark.parametrize(
    "name, expect",
    [("abs_controller.py", "braking_distance_m"), ("design_study.py", "knee:"), ("dvas_tradeoff.py", "sma_rms_m_s2"), ("torque_vectoring.py", "torque vectoring")],
)
def test_the_examples_run(name, expect, tmp_path):
    here = os.path.dirname(os.path.abspath(__file__))
    example = os.path.join(here, "..", "..", "..", "examples", "python", name)
    done = subprocess.run([os.sys.executable, example], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert expect in done.stdout


def test_polars_reads_the_time_series_with_its_defaults(tmp_path):
    """Regression: polars inferred the lead-in's zeros as integers and failed on the first float.
    The CLI's timeseries.csv and Result.to_polars both give float columns."""
    import polars as pl

    cli("run", "--out", "r", "-q", cwd=tmp_path)
    df = pl.read_csv(tmp_path / "r" / "timeseries.csv")
    assert df["accel [m/s^2]"].dtype == pl.Float64 and df["t [s]"].dtype == pl.Float64
    r = iwmsim.run()
    frame = r.to_polars()
    assert frame.shape == (len(r.timeseries["t"]), len(r.units))
    assert frame["v [m/s]"].to_list() == r.timeseries["v"].tolist()


def test_plot_and_compare_from_python_are_the_cli_s(tmp_path):
    for name, ecc in [("a", "0.0"), ("b", "0.4")]:
        cli("run", "--set", "manoeuvre.speed_kmh=20", "--set", "manoeuvre.lead_in_s=0.2", "--set", f"motor.eccentricity.static_x={ecc}", "--out", name, "-q", cwd=tmp_path)
    files = iwmsim.plot(str(tmp_path / "a"))
    assert [os.path.basename(f) for f in files] == ["dashboard.svg", "dashboard.png", "dashboard.pdf"]
    c = iwmsim.compare(str(tmp_path / "a"), str(tmp_path / "b"), out=str(tmp_path / "cmp"))
    assert c["differences"] == {"motor.eccentricity.static_x": ["0.0", "0.4"]}
    row = next(m for m in c["metrics"] if m["metric"] == "braking_distance_m")
    with open(tmp_path / "a" / "summary.json") as f:
        base = json.load(f)["metrics"]["braking_distance_m"]
    assert row["values"][0] == base and row["diff"][1] == row["values"][1] - base


def test_design_studies_from_python_are_the_cli_s(tmp_path):
    """modes, frf and optimize give the command line's numbers; a re-run optimisation replays."""
    done = cli("modes", "--set", "suspension.structure=dvas", "--speed-kmh", "40", "--json", "--out", "m", cwd=tmp_path)
    m = iwmsim.modes(set={"suspension.structure": "dvas"}, speed_kmh=40.0, out=str(tmp_path / "pm"))
    assert m == json.loads(done.stdout)
    assert len(m["modes"]) == 4 and m["modes_with_uemf"][3]["frequency_hz"] < m["modes"][3]["frequency_hz"]
    done = cli("frf", "--iso-class", "C", "--speed-kmh", "60", "--json", "--out", "f", cwd=tmp_path)
    f = iwmsim.frf(iso_class="C", speed_kmh=60.0, out=str(tmp_path / "pf"))
    assert f == json.loads(done.stdout)
    assert f["rms"]["sma_m_s2"] > 0 and os.path.exists(tmp_path / "pf" / "frf.csv")
    # The command line's overwrite policy: other inputs need force=True.
    with pytest.raises(iwmsim.ScenarioError, match=r'class: "C" there, "A" here'):
        iwmsim.frf(iso_class="A", speed_kmh=60.0, out=str(tmp_path / "pf"))
    assert iwmsim.frf(iso_class="A", speed_kmh=60.0, out=str(tmp_path / "pf"), force=True)["rms"]["sma_m_s2"] < f["rms"]["sma_m_s2"]
    with pytest.raises(iwmsim.ScenarioError, match="ISO 8608 class"):
        iwmsim.frf(iso_class="Z", out=str(tmp_path / "bad"))
    problem = tmp_path / "p.toml"
    problem.write_text(
        '[set]\n"suspension.structure" = "dvas"\n'
        '[parameters]\n"suspension.dvas.k_d" = [20000.0, 120000.0]\n'
        '[[objective]]\nminimize = { "linear.sma_rms_m_s2" = 1.0 }\n'
        '[swarm]\nparticles = 4\niterations = 2\n'
    )
    o = iwmsim.optimize(str(problem), out=str(tmp_path / "opt"))
    assert o["evaluations"] == 12 and o["computed"] == 12
    assert o["best"]["objectives"]["objective_1"] == o["best"]["figures"]["linear.sma_rms_m_s2"]
    again = iwmsim.optimize(str(problem), out=str(tmp_path / "opt"))
    assert again["computed"] == 0 and again["best"] == o["best"]
    # The same problem as a dict, with a logarithmic parameter.
    d = iwmsim.optimize(
        {
            "set": {"suspension.structure": "dvas"},
            "parameters": {"suspension.dvas.k_d": [20000.0, 120000.0, "log"]},
            "objective": [{"minimize": {"linear.sma_rms_m_s2": 1.0}}],
            "swarm": {"particles": 4, "iterations": 2},
        },
        out=str(tmp_path / "optd"),
    )
    assert d["evaluations"] == 12 and d["parameters"][0]["scale"] == "log"
    assert 20000.0 <= d["best"]["parameters"]["suspension.dvas.k_d"] <= 120000.0
    with pytest.raises(iwmsim.ScenarioError, match="unknown figure"):
        iwmsim.optimize({"parameters": {"suspension.dvas.k_d": [2e4, 1e5]}, "objective": [{"minimize": {"nope": 1.0}}]}, out=str(tmp_path / "bad"))


def test_python_values_no_parameter_takes_are_scenario_errors():
    for bad, shown in [(float("nan"), "nan"), (float("inf"), "inf"), (None, "None"), (object(), "object")]:
        with pytest.raises(iwmsim.ScenarioError) as e:
            iwmsim.run(set={"manoeuvre.speed_kmh": bad}, timeseries=False)
        assert e.value.field == "manoeuvre.speed_kmh" and shown in str(e.value), str(e.value)
    # Text where a number belongs, an emoji included, is the library's error on that field.
    with pytest.raises(iwmsim.ScenarioError) as e:
        iwmsim.run(set={"road.surface": "\N{GRINNING FACE}"}, timeseries=False)
    assert e.value.field == "road.surface", str(e.value)
    # Seeds are whole numbers: no silent truncation of 1.7, no True for 1.
    for seeds in ([1.7], [True], 2.5, "3"):
        with pytest.raises(iwmsim.ScenarioError) as e:
            iwmsim.sweep(set={"manoeuvre.lead_in_s": 0.2}, seeds=seeds)
        assert e.value.field == "seeds", str(e.value)


def test_a_missing_scenario_file_is_file_not_found(tmp_path):
    for missing in [str(tmp_path / "missing.toml"), "missing.toml", tmp_path / "nope.toml"]:
        with pytest.raises(FileNotFoundError):
            iwmsim.run(missing, timeseries=False)
    # One line of TOML text is still text.
    assert iwmsim.run('name = "one-liner"', timeseries=False).scenario["name"] == "one-liner"


def test_ctrl_c_interrupts_a_long_advance():
    import signal
    import threading

    sim = iwmsim.Simulation(set={"manoeuvre.kind": "cruise", "manoeuvre.duration_s": 600.0, "simulation.t_max": 700.0, "road.profile.kind": "flat"})
    # Python's own Ctrl-C handler (a Dask cluster started by an earlier test replaces it).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, lambda: signal.raise_signal(signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.advance_to(600.0)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert 0.0 < sim.time < 600.0, sim.time


def test_a_magic_formula_tyre_runs_and_sweeps_by_its_coefficients_names(tmp_path):
    """A .tir beside a scenario file is read relative to it; a sweep axis is a coefficient by its
    property-file name (tire.mf.LMUX); less friction, a longer stop; an unknown coefficient is a
    ScenarioError naming it."""
    import pandas as pd

    tyre = os.path.join(os.path.dirname(__file__), "..", "..", "..", "scenarios", "tires", "burckhardt-dry-asphalt.tir")
    (tmp_path / "tyres").mkdir()
    (tmp_path / "tyres" / "t.tir").write_text(open(tyre).read())
    (tmp_path / "s.toml").write_text('[tire]\nkind = "magic_formula"\nfile = "tyres/t.tir"\n')
    r = iwmsim.run(str(tmp_path / "s.toml"), set={"manoeuvre.lead_in_s": 0.2}, timeseries=False)
    preset = iwmsim.run(preset="mf-dry-asphalt", set={"manoeuvre.lead_in_s": 0.2}, timeseries=False)
    assert r.metrics["braking_distance_m"] == preset.metrics["braking_distance_m"]
    t = iwmsim.sweep(str(tmp_path / "s.toml"), set={"manoeuvre.lead_in_s": 0.2}, grid={"tire.mf.LMUX": [1.0, 0.7]}, out=str(tmp_path / "sw"))
    d = t.set_index("tire.mf.LMUX")["braking_distance_m"]
    assert d[0.7] > 1.3 * d[1.0], d
    with pytest.raises(iwmsim.ScenarioError) as e:
        iwmsim.run(preset="mf-dry-asphalt", set={"tire.mf.PCX9": 1.0})
    assert "tire.mf.PCX9" in str(e.value)


def test_tire_reports_the_peaks_and_names_a_bad_key(tmp_path):
    """``iwmsim.tire`` is ``iwmsim tire``: the shipped dry tyre peaks at mu 1.187 at kappa
    -0.155 (scenarios/tires/derive.py); a non-numeric value raises ScenarioError naming its key."""
    tyre = os.path.join(os.path.dirname(__file__), "..", "..", "..", "scenarios", "tires", "burckhardt-dry-asphalt.tir")
    r = iwmsim.tire(tyre, out=str(tmp_path / "t"))
    assert r["version"] == "MF 6.1" and len(r["peaks"]) == 3
    nominal = r["peaks"][1]
    assert abs(nominal["mu_x_braking"] - 1.18704) < 1e-4 and abs(nominal["kappa_braking"] + 0.1546) < 1e-3
    assert (tmp_path / "t" / "friction_ellipse.svg").exists()
    bad = tmp_path / "bad.tir"
    bad.write_text(open(tyre).read().replace("PCX1                     =", "PCX1                     = x", 1))
    with pytest.raises(iwmsim.ScenarioError) as e:
        iwmsim.tire(str(bad), out=str(tmp_path / "b"))
    assert e.value.field == "PCX1" and "line" in str(e.value)
