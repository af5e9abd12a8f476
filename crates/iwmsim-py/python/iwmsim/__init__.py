"""iwmsim: coupled longitudinal-vertical dynamics of an in-wheel-motor EV corner.

A thin Python shell over the iwmsim Rust library (the same engine as the ``iwmsim`` command):

- :func:`run` runs a scenario and returns a :class:`Result` (metrics, resolved scenario,
  warnings, the time series as numpy arrays);
- :class:`Simulation` steps a run from Python, with external inputs between steps (a
  controller written in Python closes the brake loop through ``brake_torque_cmd``);
- :func:`sweep` runs a grid of variants times road seeds in parallel, resumable in ``out``;
- :func:`params` and :func:`presets` list what can be configured.

A scenario is given as a path to a TOML file, a TOML string or a dict; ``set`` is a dict of
``path -> value`` overrides, the paths of ``iwmsim run --set`` (``iwmsim.params()`` lists them).
Bad input raises :class:`ScenarioError`, whose ``.field``, ``.value`` and ``.allowed`` name the
problem. The GIL is released while the engine runs.
"""

from __future__ import annotations

import csv
import errno
import json
import math
import os
import tempfile
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from . import _native

__all__ = ["ScenarioError", "Result", "Simulation", "run", "sweep", "params", "presets", "paper", "vehicle_study", "srm_map", "stability", "modes", "tire", "frf", "optimize", "plot", "compare", "stats", "sensitivity"]


class ScenarioError(ValueError):
    """An invalid scenario, override or input: ``field`` is the parameter path (empty when the
    error is not about one field), ``value`` the offending value, ``allowed`` what is allowed."""

    def __init__(self, message: str, field: str = "", value: str = "", allowed: str = ""):
        super().__init__(message)
        self.field = field
        self.value = value
        self.allowed = allowed


def _call(fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except _native.ScenarioFailure as e:
        raise ScenarioError(*e.args) from None


def _source(scenario: Any, preset: Optional[str]) -> dict:
    """The native keyword argument for a scenario given as a path, TOML text or a dict."""
    if scenario is not None and preset is not None:
        raise ScenarioError("give a scenario or a preset, not both", "scenario", "", "one of scenario or preset")
    if scenario is None:
        return {"source": None if preset is None else ("preset", preset)}
    if isinstance(scenario, Mapping):
        return {"source": ("json", json.dumps(scenario))}
    if isinstance(scenario, os.PathLike) or (isinstance(scenario, str) and "\n" not in scenario and os.path.exists(scenario)):
        path = os.fspath(scenario)
        if not os.path.exists(path):
            raise FileNotFoundError(errno.ENOENT, "no such scenario file", path)
        return {"source": ("file", path)}
    # One line without `=` and not a table header is not TOML text: a path that does not exist.
    if isinstance(scenario, str) and "\n" not in scenario and (scenario.strip().endswith(".toml") or ("=" not in scenario and not scenario.lstrip().startswith("["))):
        raise FileNotFoundError(errno.ENOENT, "no such scenario file (and not TOML text)", scenario)
    if isinstance(scenario, str):
        return {"source": ("text", scenario)}
    raise ScenarioError(f"scenario must be a path, a TOML string or a dict, not {type(scenario).__name__}", "scenario", repr(scenario), "a path, a TOML string or a dict")


def _check_value(field: str, v: Any) -> None:
    """Refuses a Python value no scenario parameter takes, naming the field."""
    allowed = "a finite number, a whole number, true/false, text, or a list of these"
    if isinstance(v, bool) or isinstance(v, int) or isinstance(v, str):
        return
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ScenarioError(f"invalid `{field}` = {v!r}: expected a finite number", field, repr(v), "a finite number")
        return
    if isinstance(v, (list, tuple)):
        for x in v:
            _check_value(field, x)
        return
    if v is None:
        raise ScenarioError(f"invalid `{field}` = None: leave the key out to keep its default", field, "None", allowed)
    raise ScenarioError(f"invalid `{field}` = {v!r}: a {type(v).__name__} is not a scenario value; expected {allowed}", field, repr(v), allowed)


def _sets(set: Optional[Mapping[str, Any]]) -> list:
    out = []
    for k, v in (set or {}).items():
        if not isinstance(k, str):
            raise ScenarioError(f"a parameter path must be text, not {k!r}", "set", repr(k), "a dotted path such as manoeuvre.speed_kmh")
        _check_value(k, v)
        out.append((k, json.dumps(v)))
    return out


def _seed(s: Any) -> int:
    """A road seed: a whole number (not a bool, not a fraction)."""
    if isinstance(s, bool) or not isinstance(s, (int, float)) or (isinstance(s, float) and not s.is_integer()):
        raise ScenarioError(f"invalid seeds: {s!r} is not a whole number", "seeds", repr(s), "a whole number >= 0, a list of them, or a count N for 1..=N")
    return int(s)


class Result:
    """The result of :func:`run`.

    ``metrics`` (dict, SI units, the names of ``summary.json``), ``scenario`` (the fully resolved
    scenario as a dict), ``status`` (``"ok"``), ``stop_reason``, ``warnings`` (what is implausible
    about the result), ``summary`` (the whole summary), ``timeseries`` (dict of numpy arrays by
    channel name) and ``units`` (dict of units by channel name).
    """

    def __init__(self, raw: dict):
        self.summary = json.loads(raw["summary"])
        self.metrics = self.summary["metrics"]
        self.scenario = self.summary["scenario"]
        self.status = self.summary["status"]
        self.stop_reason = self.summary["stop_reason"]
        self.warnings = self.summary["warnings"]
        names, units, rows = raw["columns"], raw["units"], raw["rows"]
        data = np.frombuffer(raw["data"], dtype=np.float64).reshape(rows, len(names))
        self.timeseries = {n: data[:, k].copy() for k, n in enumerate(names)}
        self.units = dict(zip(names, units))

    def to_pandas(self):
        """The time series as a pandas DataFrame (columns named as in ``timeseries.csv``)."""
        pd = _optional("pandas", "Result.to_pandas()")
        return pd.DataFrame({f"{n} [{u}]": self.timeseries[n] for n, u in self.units.items()})

    def to_polars(self):
        """The time series as a polars DataFrame."""
        pl = _optional("polars", "Result.to_polars()")
        return pl.DataFrame({f"{n} [{u}]": self.timeseries[n] for n, u in self.units.items()})

    def __repr__(self) -> str:
        d = self.metrics.get("braking_distance_m")
        return f"<iwmsim.Result {self.status} stop={self.stop_reason} braking_distance_m={d}>"


def run(scenario: Any = None, *, preset: Optional[str] = None, set: Optional[Mapping[str, Any]] = None, timeseries: bool = True) -> Result:
    """Runs a scenario (the embedded default if none) and returns its :class:`Result`.

    ``scenario``: a path, a TOML string or a dict; ``preset``: an embedded preset's name
    (``iwmsim.presets()``); ``set``: overrides ``{"manoeuvre.speed_kmh": 60}``; ``timeseries``:
    keep the time series (one sample per output interval, lead-in included at negative times).
    """
    return Result(_call(_native.run, sets=_sets(set), timeseries=timeseries, **_source(scenario, preset)))


def sweep(
    base: Any = None,
    *,
    preset: Optional[str] = None,
    set: Optional[Mapping[str, Any]] = None,
    grid: Optional[Mapping[str, Sequence[Any]]] = None,
    seeds: Any = (1,),
    zip: Optional[Mapping[str, Sequence[Any]]] = None,
    sample: Optional[Mapping[str, Any]] = None,
    jobs: Optional[int] = None,
    out: Optional[str] = None,
):
    """Runs a sweep on the base scenario, in parallel on ``jobs`` threads (all cores if None), and
    returns the table of the CLI's ``results.csv`` as a pandas DataFrame (a dict of numpy arrays
    without pandas). The design is that of a sweep file (docs/SWEEPS.md): ``grid`` (``{"path":
    [values]}``, cartesian), ``zip`` (axes varied together), ``sample`` (``{"n": 64, "method":
    "sobol", "path": "uniform(0, 0.4)"}``) and ``seeds`` (a list, or a count N for 1..=N).
    With ``out`` the sweep is resumable there, exactly like ``iwmsim sweep``."""
    text = _sweep_spec(set, grid, seeds, zip, sample)
    with tempfile.TemporaryDirectory() as tmp:
        path = _call(_native.sweep, text, out or tmp, jobs=jobs, **_source(base, preset))
        return _read_table(path)


def _sweep_spec(set, grid, seeds, zip=None, sample=None) -> str:
    """A sweep definition in the sweep file's TOML (the format `iwmsim sweep` reads)."""
    # The default seeds (1,) give way to a road seed the design names itself; seeds given
    # beside one are refused by the sweep (the seed would be varied twice).
    names_seed = any("seed" in (t or {}) for t in (set, grid, zip))
    if seeds == (1,) and names_seed:
        seeds = None
    elif seeds is not None:
        if isinstance(seeds, (str, bytes)) or not hasattr(seeds, "__iter__"):
            seeds = _seed(seeds)
        else:
            seeds = [_seed(s) for s in seeds]
    spec = {"seeds": seeds, "set": dict(set or {}), "grid": {k: list(v) for k, v in (grid or {}).items()}}
    spec["zip"] = {k: list(v) for k, v in (zip or {}).items()}
    spec["sample"] = dict(sample) if sample else None
    return _toml(spec)


def _toml(spec: dict) -> str:
    lines = [] if spec["seeds"] is None else [f"seeds = {json.dumps(spec['seeds'])}"]
    for section in ("set", "grid", "zip", "sample"):
        if spec.get(section) is None:
            continue
        lines.append(f"[{section}]")
        for k, v in spec[section].items():
            lines.append(f"{json.dumps(k)} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return json.dumps(v)


def _optional(module: str, what: str):
    """Import an optional dependency, or say which extra of the package installs it (each
    extra is named after its module)."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ModuleNotFoundError(
            f"{what} needs {module}, which is not installed: pip install {module} "
            f"(or the package's extra: pip install './crates/iwmsim-py[{module}]' from the source tree, "
            f"'[all]' for every optional dependency)",
            name=module,
        ) from e


def _read_table(path: str):
    try:
        import pandas as pd

        return pd.read_csv(path)
    except ImportError:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        out = {}
        for k, name in enumerate(rows[0]):
            col = [r[k] for r in rows[1:]]
            try:
                out[name] = np.array([float(x) if x != "" else np.nan for x in col])
            except ValueError:
                out[name] = np.array(col, dtype=object)
        return out


class Simulation:
    """One run in progress, stepped from Python (co-simulation, a controller in the loop).

    ``step()`` advances one integration step, ``advance_to(t)`` to a time on the step grid
    (negative times are the constant-speed lead-in; t = 0 is the brake onset). Between steps set
    ``inputs`` (a dict: ``brake_torque_cmd`` [N*m, <= 0 brakes], used with
    ``brake.controller.kind = "external"``; ``road_z`` [m] with ``road.profile.kind =
    "external"``; ``motor_torque_demand`` [N*m] replaces the drive's own demand in a driven
    cruise or an acceleration; with the SRM, ``theta_on_deg``, ``theta_off_deg`` and
    ``current_limit`` override its braking chopper). A half car's or a full vehicle's corners
    also take their own ``brake_torque_cmd_fl`` ... and ``motor_torque_demand_fl`` ... (suffixes
    ``_f``, ``_r`` for a half car), each replacing the shared input at its corner, and a full
    vehicle ``steer`` [rad], the front wheels' angle (examples/python/torque_vectoring.py).
    ``input_vars()`` lists this simulation's.
    ``outputs`` has every time-series channel by name; ``time`` and ``done`` say where the run is;
    ``finish()`` returns the metrics.
    """

    def __init__(self, scenario: Any = None, *, preset: Optional[str] = None, set: Optional[Mapping[str, Any]] = None):
        self._sim = _call(_native.Simulation, sets=_sets(set), **_source(scenario, preset))
        self.scenario = json.loads(self._sim.scenario_json())
        self.units = dict(self._sim.units)

    def step(self) -> None:
        """Advances by one integration step."""
        _call(self._sim.step)

    def advance_to(self, t: float) -> None:
        """Steps until the time reaches ``t`` [s] (a time on the step grid) or the window ends."""
        _call(self._sim.advance_to, float(t))

    @property
    def time(self) -> float:
        """Time of the current state [s]."""
        return self._sim.time

    @property
    def done(self) -> bool:
        """Whether the window has ended."""
        return self._sim.done

    @property
    def outputs(self) -> dict:
        """Every time-series channel at the current state, by name (SI units, ``units``)."""
        return dict(self._sim.outputs)

    def energy(self) -> dict:
        """The mechanical energy ledger at the current state (docs/MODEL.md §16, "The energy
        ledger"): ``stored_j``, the stored energy by part (``body``, ``wheels``, ``vertical``,
        ``slope``) and its ``total`` [J], and ``power_w``, the power of every force into the
        system (``motors``, ``brakes``, ``tyre_slip``, ``rolling``, ``aero``, ``dampers``,
        ``tyre_damping``, ``road``, ``uemf``, ``body_moments``) and its ``total`` [W]. Where the
        speed is free (not the lead-in or an idle cruise) the total power is the rate of the
        total stored energy."""
        return {k: dict(v) for k, v in self._sim.energy().items()}

    @property
    def inputs(self) -> dict:
        """The external inputs in force; assign a dict (missing keys take their defaults)."""
        return dict(self._sim.get_inputs())

    @inputs.setter
    def inputs(self, values: Mapping[str, Any]) -> None:
        known = [name for name, _, _ in self._sim.input_vars()]
        unknown = set(values) - set(known)
        if unknown:
            name = sorted(unknown)[0]
            raise ScenarioError(f"unknown input `{name}`", name, "", ", ".join(known))
        _call(self._sim.set_inputs, {k: (None if v is None else float(v)) for k, v in values.items()})

    def input_vars(self) -> list:
        """This simulation's external inputs, from their declarations: (name, unit, meaning)."""
        return list(self._sim.input_vars())

    def abs_settings(self) -> Optional[dict]:
        """The scenario's slip PID settings and target (None if its brake is not the ABS)."""
        return json.loads(self._sim.brake_json())

    def finish(self) -> dict:
        """Ends the run; returns ``{"metrics", "stop_reason", "warnings"}``."""
        return json.loads(_call(self._sim.finish))


def params() -> list:
    """Every scenario parameter: dicts with path, symbol, unit, allowed, description, source,
    kind (the tagged section's kind it belongs to, or "") and default."""
    keys = ("path", "symbol", "unit", "allowed", "description", "source", "kind", "default")
    return [dict(zip(keys, row)) for row in _native.params()]


def presets() -> dict:
    """The embedded scenario presets: name -> description."""
    return dict(_native.presets())


def paper(out: Optional[str] = None, *, scenario: Any = None, preset: Optional[str] = None, seeds: Optional[int] = None, speeds: Optional[Sequence[float]] = None, quick: bool = False, extended: bool = False, set: Optional[Mapping[str, Any]] = None, jobs: Optional[int] = None, force: bool = False) -> dict:
    """Regenerates the paper's study into ``out`` (``iwmsim paper``; default ``out/paper``, or
    ``out/paper-quick``, ``out/paper-extended``, ``out/paper-<hash>`` as the command's), every run starting from
    ``scenario`` or ``preset`` (default: the embedded one, the paper's machine; e.g.
    ``preset="srm-6-4"`` for another topology); ``extended`` adds the driven cruise
    (``iwmsim paper --extended``: ride, UEMF, bearing load and energy per km against speed, the
    vertical UEMF spectrum). Returns the report: ``index`` (the index page), ``runs``, ``seeds``,
    ``files``, ``failures``, ``failure_summary``. ``force`` replaces a study of other settings in
    ``out`` (``--force``; the same settings replace their own without it)."""
    return _call(_native.paper, out, seeds=seeds, speeds=None if speeds is None else [float(v) for v in speeds], quick=quick, sets=_sets(set), jobs=jobs, extended=extended, force=force, **_source(scenario, preset))


def vehicle_study(out: Optional[str] = None, *, scenario: Any = None, preset: Optional[str] = None, seeds: Optional[int] = None, quick: bool = False, eccentricity: Optional[float] = None, set: Optional[Mapping[str, Any]] = None, jobs: Optional[int] = None, force: bool = False) -> dict:
    """Runs the vehicle study into ``out`` (``iwmsim vehicle-study``; default
    ``out/vehicle-study``, ``out/vehicle-study-quick`` or ``out/vehicle-study-<hash>`` as the
    command's): the half car's load transfer against the quarter car (each motor's air gap and
    UEMF, both structures) and the full vehicle's yaw from one eccentric front motor
    (``eccentricity``, default 0.4) in an ABS stop, as predictions, every run starting from
    ``scenario`` or ``preset`` with ``set`` applied. Returns the report: ``index``, ``runs``,
    ``seeds``, ``files`` (the tables), ``failures``, ``failure_summary``. ``force`` replaces a
    study of other settings in ``out``."""
    return _call(_native.vehicle_study, out, seeds=seeds, quick=quick, eccentricity=None if eccentricity is None else float(eccentricity), sets=_sets(set), jobs=jobs, force=force, **_source(scenario, preset))


def stats(results: str, *, by: Sequence[str] = (), metrics: Sequence[str] = (), out: Optional[str] = None) -> list:
    """Statistics of a results table (``iwmsim stats``) into ``out`` (default ``stats/`` beside
    it): ``stats.csv`` (per group and metric: count, failed, mean, std, min, q05, q50, q95, max),
    ``stats.md`` and an ECDF per metric given; returns the files."""
    out = os.path.join(os.path.dirname(results), "stats") if out is None else out
    return _call(_native.stats, results, list(by), list(metrics), out)


def sensitivity(results: str, metric: str, *, resamples: int = 1000, out: Optional[str] = None) -> dict:
    """Sobol indices of ``metric`` from a Saltelli sweep's results (``iwmsim sensitivity``), or
    Morris's measures from a Morris sweep's: ``kind`` ("sobol" or "morris") and per parameter
    ``s1``, ``s1_ci``, ``st``, ``st_ci`` (for Morris: mu* in ``s1``, sigma in ``st``) and
    ``implausible`` (a sentence when a Sobol index's whole interval lies outside [0, 1], else
    None), and ``files``."""
    out = os.path.join(os.path.dirname(results), "sensitivity") if out is None else out
    return json.loads(_call(_native.sensitivity, results, metric, resamples, out))


def modes(scenario: Any = None, *, preset: Optional[str] = None, set: Optional[Mapping[str, Any]] = None, out: Optional[str] = None, speed_kmh: Optional[float] = None, force: bool = False) -> dict:
    """The damped modes of the vertical structure (``iwmsim modes``): ``modes``, a list of
    ``frequency_hz``, ``damped_frequency_hz``, ``damping_ratio``, ``eigenvalue``, ``shape`` and
    ``phase_deg`` (dicts by body); with ``speed_kmh`` also ``modes_with_uemf`` and
    ``uemf_stiffness_n_m``. A half car's or a full vehicle's modes have a ``label`` each
    (``bounce``, ``pitch``, ``roll``, ``wheel hop, front axle, opposed``, ...) and ``corners``
    their structures and, with ``speed_kmh``, UEMF stiffnesses. Writes ``modes.csv`` and ``modes.json`` into ``out`` (default as the
    command's: ``out/modes``, or ``out/modes-<hash>`` for other inputs; ``force``: replace the
    modes of other inputs there, as ``--force``)."""
    return json.loads(_call(_native.modes, out, sets=_sets(set), speed_kmh=speed_kmh, force=force, **_source(scenario, preset)))


def tire(file: str, *, out: Optional[str] = None, force: bool = False) -> dict:
    """A Magic Formula tyre's characteristics from its property file (``iwmsim tire``):
    ``version``, ``fnomin_n``, ``unloaded_radius_m``, ``peaks`` at three loads (``f_z_n``,
    ``mu_x_braking`` at ``kappa_braking``, ``mu_x_driving`` at ``kappa_driving``, ``mu_y`` at
    ``alpha_rad``, and the relaxation lengths ``sigma_kappa_m`` and ``sigma_alpha_m``, None where
    the file gives none), the ``defaulted`` keys and the reader's ``warnings``. Writes ``report.json``
    and the curves' CSV and plots into ``out`` (default as the command's: ``out/tire-<file
    name>``). A file that cannot be read raises ScenarioError naming the key (``field``)."""
    return json.loads(_call(_native.tire, str(file), out=out, force=force))


def frf(scenario: Any = None, *, preset: Optional[str] = None, set: Optional[Mapping[str, Any]] = None, out: Optional[str] = None, speed_kmh: Optional[float] = None, iso_class: Optional[str] = None, uemf: bool = False, from_hz: float = 0.1, to_hz: float = 1000.0, points: int = 600, force: bool = False) -> dict:
    """Frequency responses, peaks and the analytic ISO 8608 ride RMS (``iwmsim frf``): ``rms``
    (``sma_m_s2``, ``rs_m``, ``td_m``, ``eps_y_m``), ``peaks`` and the band; a half car's or a
    full vehicle's ``rms`` has the body's ``body_accel_m_s2``, ``pitch_accel_rad_s2``,
    ``roll_accel_rad_s2`` and each corner's ``rs_fl_m``, ``td_fl_m``, ... (docs/DESIGN-STUDIES.md). The responses are in
    ``frf.csv`` of ``out`` (``pandas.read_csv``), the Bode plots beside it (default as the
    command's: ``out/frf``, or ``out/frf-<hash>`` for other inputs; ``force``: replace the
    responses of other inputs there, as ``--force``)."""
    return json.loads(_call(_native.frf, out, sets=_sets(set), speed_kmh=speed_kmh, iso_class=iso_class, uemf=uemf, from_hz=from_hz, to_hz=to_hz, points=points, force=force, **_source(scenario, preset)))


def optimize(problem: Any, *, out: Optional[str] = None, jobs: Optional[int] = None, force: bool = False) -> dict:
    """Runs an optimisation problem (``iwmsim optimize``, docs/DESIGN-STUDIES.md), a TOML file or
    the same table as a dict (paths in it relative to the working directory), and returns its
    ``optimization.json``: the chosen point (``best``) with its parameters, objectives and
    figures, and the files (``history.csv``, ``best.toml``, ``front.csv`` ...). Resumable."""
    if isinstance(problem, Mapping):
        return json.loads(_call(_native.optimize, problem_json=json.dumps(problem), out=out, jobs=jobs, force=force))
    return json.loads(_call(_native.optimize, os.fspath(problem), out=out, jobs=jobs, force=force))


def srm_map(scenario: Any = None, *, preset: Optional[str] = None, set: Optional[Mapping[str, Any]] = None, out: Optional[str] = None, speed_kmh: float = 10.0, dt: float = 1e-5, force: bool = False) -> dict:
    """The motor's static characteristics (Fig. 3) and theta_on/theta_off map (Fig. 5) into
    ``out`` (default as the command's: ``out/srm-map``, or ``out/srm-map-<hash>``); returns ``cells`` (theta_on, theta_off, mean torque, std, peak current),
    ``strongest``, ``smoothest`` and ``files`` (``force``: replace a map of other inputs there, as
    ``--force``)."""
    return _call(_native.srm_map, out, sets=_sets(set), speed_kmh=speed_kmh, dt=dt, force=force, **_source(scenario, preset))


def plot(run_dir: str, *, out: Optional[str] = None, channels: Optional[Sequence[str]] = None, lead_in: bool = False) -> list:
    """The dashboard of a run folder (``iwmsim plot``: speeds, slip, torques, currents, UEMF, air
    gap, ride), or one panel per channel of ``channels``, as SVG, 300 dpi PNG and PDF into ``out``
    (default ``run_dir/plots``), over the window (t >= 0), with the lead-in before it if
    ``lead_in`` (``--lead-in``); returns the files."""
    out = os.path.join(run_dir, "plots") if out is None else out
    return _call(_native.plot, run_dir, out, channels=None if channels is None else list(channels), lead_in=lead_in)


def compare(*runs: str, out: str = "out/compare", lead_in: bool = False) -> dict:
    """Compares run folders (``iwmsim compare``; the first is the base): ``metrics`` (each with
    ``values``, ``diff`` and ``relative`` per run), ``differences`` (the scenario parameters that
    differ: path -> values) and the ``files`` written into ``out`` (the overlays over the window,
    with the lead-in before it if ``lead_in``)."""
    return json.loads(_call(_native.compare, list(runs), out, lead_in))


def stability(scenario: Any = None, *, preset: Optional[str] = None, set: Optional[Mapping[str, Any]] = None, out: Optional[str] = None, from_kmh: float = 20.0, to_kmh: float = 80.0, step_kmh: float = 0.5, mode: str = "auto", force: bool = False) -> dict:
    """The Floquet stability of the air gap over speed (``iwmsim stability``); returns
    ``speeds_kmh``, ``growth_rate`` [1/s] (> 0 unstable), ``multiplier`` and ``bands``. ``mode``:
    the chopping analysed, ``"braking"``, ``"drive"`` or ``"auto"`` (the scenario's own);
    ``out`` defaults as the command's (``out/stability``, or ``out/stability-<hash>``);
    ``force``: replace a scan of other inputs in ``out``, as ``--force``."""
    return _call(_native.stability, out, sets=_sets(set), from_kmh=from_kmh, to_kmh=to_kmh, step_kmh=step_kmh, mode=mode, force=force, **_source(scenario, preset))
