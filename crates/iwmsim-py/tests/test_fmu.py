"""The FMU (`iwmsim fmu`) in FMPy: it validates, reproduces `iwmsim run` bit for bit, takes an
external brake command, closes an ABS loop written in Python, rolls back through FMU states and
runs as several independent instances in one process."""

import os
import subprocess

import numpy as np
import pandas as pd
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Discard
from fmpy.simulation import FMICallException
from fmpy.validation import validate_fmu

import iwmsim
from slip_pid import SlipPid

BIN = os.environ.get("IWMSIM_BIN", "iwmsim")
CHANNELS = ["v", "x", "slip", "i_1", "f_uv"]


def cli(*args, cwd):
    done = subprocess.run([BIN, *args], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """The FMUs of the default scenario and of its external-brake variant."""
    d = tmp_path_factory.mktemp("fmu")
    cli("fmu", "--out", "corner.fmu", "-q", cwd=d)
    cli("fmu", "--set", "brake.controller.kind=external", "--out", "external.fmu", "-q", cwd=d)
    return d


def window(run_dir):
    """timeseries.csv of a run from the brake onset on, indexed by whole milliseconds."""
    df = pd.read_csv(run_dir / "timeseries.csv")
    df = df[df["t [s]"] >= 0]
    df.columns = [c.split(" [")[0] for c in df.columns]
    return df.set_index(np.round(df["t"] / 1e-3).astype(int))


def close(a, b, rtol):
    """Equal within `rtol` of each value, or of the channel's scale where it crosses zero."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(np.max(np.abs(a)), 1e-300)
    return np.all(np.abs(a - b) <= rtol * np.maximum(np.abs(a), 1e-6 * scale))


class Instance:
    """An FMU instance through FMPy's stepping API, with a logger that keeps the messages."""

    def __init__(self, fmu, name, start=None, hold=False):
        self.dir = extract(str(fmu))
        md = read_model_description(self.dir)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.logger = fmi2CallbackLoggerTYPE(log)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = self.logger
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.dir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=callbacks)
        self.fmu.setupExperiment(startTime=0.0)
        for key, value in (start or {}).items():
            self.fmu.setReal([self.vr[key]], [value])
        if hold:
            self.fmu.setBoolean([self.vr["fmu.hold_after_end"]], [True])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def step(self, h):
        """One communication step; False once the window has ended inside it."""
        try:
            self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        except FMICallException as e:
            assert e.status == fmi2Discard
            self.t = self.fmu.getRealStatus(2)  # fmi2LastSuccessfulTime
            return False
        self.t = round((self.t + h) / h) * h
        return True

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def test_the_fmu_validates(fmus):
    assert validate_fmu(str(fmus / "corner.fmu")) == []
    assert validate_fmu(str(fmus / "external.fmu")) == []
    md = read_model_description(str(fmus / "corner.fmu"))
    names = {v.name: v for v in md.modelVariables}
    m_b = names["quarter_car.m_b"]
    assert (m_b.causality, m_b.variability, m_b.unit) == ("parameter", "fixed", "kg")
    assert names["motor.control.theta_on_deg"].variability == "tunable"
    assert names["brake_torque_cmd"].causality == "input" and names["f_uv"].unit == "N"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


def test_simulate_fmu_reproduces_the_cli_time_series(fmus, tmp_path, capfd):
    cli("run", "--out", "run", "-q", cwd=tmp_path)
    csv = window(tmp_path / "run")
    capfd.readouterr()
    r = simulate_fmu(str(fmus / "corner.fmu"), output_interval=1e-3, output=CHANNELS)
    printed = capfd.readouterr()
    assert printed.out + printed.err == "", "a normal stop logs nothing without debug logging"
    fmu = pd.DataFrame({c: r[c] for c in CHANNELS}, index=np.round(r["time"] / 1e-3).astype(int))
    common = csv.index.intersection(fmu.index)
    assert len(common) == len(csv) == len(fmu), "the same instants, the stop included"
    for c in CHANNELS:
        assert close(csv.loc[common, c], fmu.loc[common, c], 1e-9), c
    assert r["time"][-1] == csv["t"].iloc[-1], "the FMU ends where the run stops"


def test_an_external_constant_command_is_the_constant_brake(fmus, tmp_path):
    torque = 800.0
    cli("run", "--set", "brake.controller.kind=constant", "--set", f"brake.controller.torque={torque}", "--out", "run", "-q", cwd=tmp_path)
    csv = window(tmp_path / "run")
    r = simulate_fmu(str(fmus / "external.fmu"), output_interval=1e-3, output=CHANNELS, start_values={"brake_torque_cmd": -torque})
    fmu = pd.DataFrame({c: r[c] for c in CHANNELS}, index=np.round(r["time"] / 1e-3).astype(int))
    assert list(fmu.index) == list(csv.index)
    for c in CHANNELS:
        assert close(csv[c], fmu[c], 1e-12), c


def test_a_python_abs_through_the_fmu_stops_like_the_built_in_one(fmus, tmp_path):
    cli("run", "--out", "run", "-q", cwd=tmp_path)
    csv = window(tmp_path / "run")
    pid = SlipPid(iwmsim.run(timeseries=False))
    fmu = Instance(fmus / "external.fmu", "abs")
    v = [fmu.get("v")[0]]
    while True:
        slip, speed = fmu.get("slip", "v")
        fmu.fmu.setReal([fmu.vr["brake_torque_cmd"]], [pid.command(slip, speed)])
        if not fmu.step(pid.ts):
            break
        v.append(fmu.get("v")[0])
    x_end = fmu.get("x")[0]
    fmu.close()
    assert abs(fmu.t / csv["t"].iloc[-1] - 1.0) < 1e-6, "stop instant"
    assert abs((x_end - csv["x"].iloc[0]) / (csv["x"].iloc[-1] - csv["x"].iloc[0]) - 1.0) < 1e-6, "braking distance"
    assert close(csv["v"].iloc[: len(v) - 1], v[:-1], 1e-6), "speed trajectory"


def test_rolling_back_replays_the_trajectory_bit_for_bit(fmus):
    fmu = Instance(fmus / "corner.fmu", "rollback")
    for _ in range(300):
        fmu.step(1e-3)
    t0 = fmu.t
    state = fmu.fmu.getFMUstate()
    blob = fmu.fmu.serializeFMUstate(state)

    def run():
        fmu.t = t0
        out = []
        for _ in range(200):
            fmu.step(1e-3)
            out.append(fmu.get(*CHANNELS))
        return out

    first = run()
    fmu.fmu.setFMUstate(state)
    second = run()
    restored = fmu.fmu.deSerializeFMUstate(blob)
    fmu.fmu.setFMUstate(restored)
    third = run()
    fmu.fmu.freeFMUstate(state)
    fmu.fmu.freeFMUstate(restored)
    fmu.close()
    assert first == second, "fmi2SetFMUstate"
    assert first == third, "fmi2DeSerializeFMUstate"


def test_two_instances_in_one_process_keep_their_own_parameters(fmus):
    def alone(speed):
        r = simulate_fmu(str(fmus / "corner.fmu"), output_interval=1e-3, output=["v", "x"], start_values={"manoeuvre.speed_kmh": speed})
        return list(zip(r["v"], r["x"]))

    a, b = Instance(fmus / "corner.fmu", "a", {"manoeuvre.speed_kmh": 30.0}), Instance(fmus / "corner.fmu", "b", {"manoeuvre.speed_kmh": 50.0})
    got = {30.0: [tuple(a.get("v", "x"))], 50.0: [tuple(b.get("v", "x"))]}
    live = {30.0: a, 50.0: b}
    while live:
        for speed, inst in list(live.items()):
            if not inst.step(1e-3):
                del live[speed]
            got[speed].append(tuple(inst.get("v", "x")))
    a.close()
    b.close()
    assert got[30.0] == alone(30.0) and got[50.0] == alone(50.0)
    assert got[30.0] != got[50.0]


def test_refused_calls_are_logged_through_the_callback(fmus):
    fmu = Instance(fmus / "corner.fmu", "log")
    with pytest.raises(FMICallException):
        fmu.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.234e-4)
    status, category, message = fmu.messages[-1]
    assert (status, category) == (3, "logStatusError")
    assert "whole multiple of the internal step" in message and "0.0001234" in message
    with pytest.raises(FMICallException):
        fmu.fmu.setReal([fmu.vr["quarter_car.m_b"]], [400.0])
    assert "fixed parameter `quarter_car.m_b`" in fmu.messages[-1][2]
    fmu.close()


def test_hold_after_end_keeps_stepping_at_the_final_state(fmus):
    fmu = Instance(fmus / "corner.fmu", "hold", hold=True)
    while fmu.fmu.getBoolean([fmu.vr["done"]])[0] == 0:
        assert fmu.step(0.01)
    final = fmu.get(*CHANNELS)
    for _ in range(10):
        assert fmu.step(0.01)
        assert fmu.get(*CHANNELS) == final
    assert fmu.fmu.getBooleanStatus(3)  # fmi2Terminated
    fmu.close()


def test_a_torque_demand_through_the_fmu_drives_the_motor(fmus):
    """A driven cruise's FMU: until `motor_torque_demand` is set the speed loop holds 40 km/h;
    set, the command in use (`motor_torque_cmd`) is the demand and the car speeds up; a demand
    below the road load slows it."""
    cli("fmu", "--preset", "cruise-iso-c-60kmh", "--set", "motor.mode=drive", "--set", "road.profile.class=A",
        "--set", "manoeuvre.speed_kmh=40", "--set", "manoeuvre.duration_s=4", "--set", "manoeuvre.lead_in_s=0.5",
        "--out", "driven.fmu", "-q", cwd=fmus)
    runs = {}
    for name, extra in [("held", None), ("more", 8.0), ("less", -8.0)]:
        fmu = Instance(fmus / "driven.fmu", name)
        for _ in range(100):
            assert fmu.step(1e-2)
        cmd, v1 = fmu.get("motor_torque_cmd", "v")
        assert abs(v1 * 3.6 - 40.0) < 0.5, "the speed loop holds the speed"
        if extra is not None:
            fmu.fmu.setReal([fmu.vr["motor_torque_demand"]], [cmd + extra])
        for _ in range(100):
            assert fmu.step(1e-2)
        runs[name] = (cmd, *fmu.get("motor_torque_cmd", "v"))
        fmu.close()
    held, more, less = runs["held"], runs["more"], runs["less"]
    assert more[1] == pytest.approx(held[0] + 8.0, abs=1e-12) and less[1] == pytest.approx(less[0] - 8.0, abs=1e-12)
    # 8 N*m over 1 s on (M + J/R_e^2) of about 142 kg per N*m/m: about 0.056 m/s either way.
    assert more[2] - held[2] > 0.04 and held[2] - less[2] > 0.04, (held, more, less)


def test_a_full_vehicles_fmu_takes_each_corners_inputs_through_fmpy(fmus):
    """A full vehicle's FMU validates; each corner's brake command and the steering are inputs,
    the corners' channels outputs; with the left wheels braked through their own inputs it is
    the Python stepping API's run with the same inputs, bit for bit, and the car yaws to the
    braked side."""
    sets = {"vehicle.kind": "full", "suspension.structure": "dvas", "brake.controller.kind": "external", "road.profile.kind": "flat", "manoeuvre.speed_kmh": 60.0}
    args = [a for k, v in sets.items() for a in ("--set", f"{k}={v}")]
    cli("fmu", *args, "--out", "full.fmu", "-q", cwd=fmus)
    assert validate_fmu(str(fmus / "full.fmu")) == []
    md = read_model_description(str(fmus / "full.fmu"))
    names = {v.name: v for v in md.modelVariables}
    assert md.modelName.startswith("iwmsim full vehicle: ")
    assert all(names[n].causality == "input" for n in ["brake_torque_cmd_fl", "brake_torque_cmd_rr", "motor_torque_demand_rl", "steer"])
    assert names["steer"].unit == "rad" and names["omega_rr"].causality == "output"
    fmu = Instance(fmus / "full.fmu", "full")
    fmu.fmu.setReal([fmu.vr["brake_torque_cmd_fl"], fmu.vr["brake_torque_cmd_rl"]], [-400.0, -400.0])
    for _ in range(500):
        assert fmu.step(1e-3)
    got = fmu.get("yaw_rate", "omega_fl", "omega_fr", "v")
    fmu.close()
    sim = iwmsim.Simulation(set=sets)
    sim.advance_to(0.0)
    sim.inputs = {"brake_torque_cmd_fl": -400.0, "brake_torque_cmd_rl": -400.0}
    sim.advance_to(0.5)
    o = sim.outputs
    assert got == [o["yaw_rate"], o["omega_fl"], o["omega_fr"], o["v"]]
    assert got[0] > 1e-3 and got[1] < got[2], "yaws to the braked left side, whose wheels turn slower"
