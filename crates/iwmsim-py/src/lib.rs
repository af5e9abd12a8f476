//! `iwmsim._native`: the Python module's native half, a thin shell over the `iwmsim` study
//! library. Every piece of logic lives in the library; this file converts arguments and results
//! and releases the GIL while the library works. The Python half (`python/iwmsim/`) gives the
//! documented API: numpy arrays, pandas frames, `ScenarioError`.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use iwmsim::core::control::BrakeControllerSpec;
use iwmsim::{ExternalInputs, Override, ResolvedScenario, Source, Stepper, VecRecorder, scenario_file};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

pyo3::create_exception!(_native, ScenarioFailure, PyValueError, "A scenario error: args are (message, field, value, allowed).");

/// Steps between checks for Ctrl-C during a run.
const SIGNAL_EVERY: u64 = 100_000;

/// The library's error as a Python exception: a scenario or override error names its field.
fn to_py(e: iwmsim::Error) -> PyErr {
    let message = e.to_string();
    match &e {
        iwmsim::Error::Scenario { error: iwmsim::core::Error::InvalidParameter { name, value, expected, .. }, .. } => {
            ScenarioFailure::new_err((message, name.clone(), value.clone(), expected.clone()))
        }
        // Python's words, not the command line's: `set={...}` names the field and its value.
        iwmsim::Error::Override { set, field, message: m, allowed } => {
            let value = set.split_once('=').map_or("", |(_, v)| v).to_string();
            let shown = if field.is_empty() { format!("set {set}: {m}") } else { format!("set {field} = {value}: {m}") };
            ScenarioFailure::new_err((shown, field.clone(), value, allowed.clone()))
        }
        iwmsim::Error::Key { field, allowed, .. } => ScenarioFailure::new_err((message, field.clone(), String::new(), allowed.clone())),
        iwmsim::Error::Tire { key, .. } => ScenarioFailure::new_err((message, key.clone(), String::new(), String::new())),
        iwmsim::Error::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err(message),
        iwmsim::Error::Parse { .. } | iwmsim::Error::Input(_) => {
            ScenarioFailure::new_err((message, String::new(), String::new(), String::new()))
        }
        _ => PyRuntimeError::new_err(message),
    }
}

/// The scenario source from the Python half: `("file", path)`, `("text", toml)`, `("json",
/// table)` (a dict), `("preset", name)`, or None for the embedded default.
fn source(src: Option<(String, String)>) -> PyResult<Source> {
    Ok(match src {
        None => Source::Default,
        Some((kind, value)) => match kind.as_str() {
            "file" => Source::File(PathBuf::from(value)),
            "text" => Source::Text(value),
            "preset" => Source::Preset(value),
            "json" => {
                let bad = |e: String| PyValueError::new_err(format!("scenario dict: {e}"));
                let value: serde_json::Value = serde_json::from_str(&value).map_err(|e| bad(e.to_string()))?;
                let table = toml::Value::try_from(value).map_err(|e| bad(e.to_string()))?;
                Source::Text(toml::to_string(&table).map_err(|e| bad(e.to_string()))?)
            }
            other => return Err(PyValueError::new_err(format!("unknown scenario source `{other}`"))),
        },
    })
}

/// Overrides from `(path, JSON value)` pairs: typed values, no text round trip.
fn overrides(sets: Vec<(String, String)>) -> PyResult<Vec<Override>> {
    sets.into_iter()
        .map(|(path, json)| {
            let value: serde_json::Value = serde_json::from_str(&json).map_err(|e| PyValueError::new_err(format!("set {path}: {e}")))?;
            let value = toml::Value::try_from(value).map_err(|e| {
                ScenarioFailure::new_err((
                    format!("set {path}: {e}"),
                    path.clone(),
                    json.clone(),
                    "a number, flag, text or list".to_string(),
                ))
            })?;
            Ok(Override::new(path, value))
        })
        .collect()
}

/// The resolved scenario, of any vehicle (`run`, `Simulation`, `modes`, `frf`).
fn resolve_any(src: &Source, ovs: &[Override]) -> PyResult<ResolvedScenario> {
    scenario_file::resolve(src, ovs).map_err(to_py)
}

/// The resolved scenario of a quarter car: what models the quarter car only so far refuses a
/// vehicle by name.
fn resolve(src: &Source, ovs: &[Override], what: &str) -> PyResult<ResolvedScenario> {
    let resolved = resolve_any(src, ovs)?;
    iwmsim::quarter_car_only(&resolved, what).map_err(to_py)?;
    Ok(resolved)
}

/// Steps to the end, checking for Ctrl-C every `SIGNAL_EVERY` steps (the GIL is released).
fn run_stepper(py: Python<'_>, mut st: Stepper, rec: &mut VecRecorder) -> PyResult<iwmsim::Outcome> {
    py.detach(|| {
        while !st.done() {
            st.step(rec).map_err(|e| to_py(iwmsim::Error::Run(e)))?;
            if st.steps().is_multiple_of(SIGNAL_EVERY) {
                Python::attach(|py| py.check_signals())?;
            }
        }
        Ok(st.finish(rec))
    })
}

/// Runs a scenario; returns a dict with the summary (JSON text) and the time series as a flat
/// row-major buffer of f64 with its column names and units.
#[pyfunction]
#[pyo3(signature = (source=None, sets=Vec::new(), timeseries=true))]
fn run<'py>(
    py: Python<'py>,
    source: Option<(String, String)>,
    sets: Vec<(String, String)>,
    timeseries: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let resolved = resolve_any(&self::source(source)?, &overrides(sets)?)?;
    let sim = resolved.build().map_err(|error| to_py(iwmsim::Error::Scenario { origin: resolved.name.clone(), error }))?;
    let started = std::time::Instant::now();
    let mut rec = VecRecorder::default();
    let outcome = run_stepper(py, sim.start(), &mut rec)?;
    let summary = iwmsim::summary::RunSummary::of(&resolved, &sim, &outcome, started.elapsed().as_secs_f64());
    let out = PyDict::new(py);
    out.set_item("summary", summary.to_value().to_string())?;
    let columns = sim.columns();
    out.set_item("columns", columns.iter().map(|c| c.name).collect::<Vec<_>>())?;
    out.set_item("units", columns.iter().map(|c| c.unit).collect::<Vec<_>>())?;
    let samples = if timeseries { rec.samples } else { Vec::new() };
    let mut data = Vec::with_capacity(samples.len() * columns.len() * 8);
    for s in &samples {
        for c in &columns {
            data.extend_from_slice(&c.value(s).to_ne_bytes());
        }
    }
    out.set_item("rows", samples.len())?;
    out.set_item("data", PyBytes::new(py, &data))?;
    Ok(out)
}

/// Tells Python (a `UserWarning`) when `jobs` is past the workers the library runs
/// (`iwmsim::sweep::capped_jobs`).
fn warn_jobs(py: Python<'_>, jobs: Option<usize>) -> PyResult<()> {
    if let (_, Some(note)) = iwmsim::sweep::capped_jobs(jobs) {
        py.import("warnings")?.call_method1("warn", (format!("jobs: {note}"),))?;
    }
    Ok(())
}

/// Runs a sweep file's definition (TOML text) on a base scenario into `out`; returns the path
/// of `results.csv`.
#[pyfunction]
#[pyo3(signature = (spec, out, source=None, jobs=None))]
#[allow(clippy::too_many_arguments)]
fn sweep(py: Python<'_>, spec: String, out: String, source: Option<(String, String)>, jobs: Option<usize>) -> PyResult<String> {
    let spec = sweep_spec(&spec)?;
    let base = self::source(source)?;
    let out = PathBuf::from(out);
    warn_jobs(py, jobs)?;
    let options = iwmsim::sweep::SweepOptions { jobs, shard: None };
    // The sweep runs on its own thread; this (the Python main) thread watches for Ctrl-C and
    // tells the sweep to stop, which it does after the cases in progress (all recorded).
    let cancel = AtomicBool::new(false);
    let mut interrupt = None;
    let report = py.detach(|| {
        std::thread::scope(|scope| {
            let worker =
                scope.spawn(|| iwmsim::sweep::run_sweep(&spec, &base, "python", &out, &options, &|_, _| !cancel.load(Ordering::Relaxed)));
            while !worker.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(50));
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    cancel.store(true, Ordering::Relaxed);
                    interrupt = Some(e);
                }
            }
            worker.join().unwrap_or_else(|_| Err(iwmsim::Error::Input("the sweep thread panicked".into())))
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    Ok(report.map_err(to_py)?.out.join("results.csv").display().to_string())
}

fn sweep_spec(spec: &str) -> PyResult<iwmsim::sweep::SweepFile> {
    toml::from_str(spec).map_err(|e| ScenarioFailure::new_err((format!("sweep: {e}"), String::new(), String::new(), String::new())))
}

/// The number of cases of a sweep definition.
#[pyfunction]
fn sweep_size(spec: String) -> PyResult<usize> {
    Ok(iwmsim::sweep::expand(&sweep_spec(&spec)?).map_err(to_py)?.len())
}

/// Runs case `index` of a sweep alone into `out`, recorded exactly as the local sweep records it
/// (a worker of `iwmsim.dask.sweep`); returns its status.
#[pyfunction]
#[pyo3(signature = (spec, out, index, source=None))]
#[allow(clippy::too_many_arguments)]
fn sweep_case(py: Python<'_>, spec: String, out: String, index: usize, source: Option<(String, String)>) -> PyResult<String> {
    let spec = sweep_spec(&spec)?;
    let base = self::source(source)?;
    let out = PathBuf::from(out);
    let r = py.detach(|| iwmsim::sweep::run_one(&spec, &base, index, &out)).map_err(to_py)?;
    Ok(r.status.as_str().to_string())
}

/// Regenerates the paper's study into `out`; returns the report as a dict.
#[pyfunction]
#[pyo3(signature = (out=None, seeds=None, speeds=None, quick=false, sets=Vec::new(), jobs=None, source=None, extended=false, force=false))]
#[allow(clippy::too_many_arguments)]
fn paper<'py>(
    py: Python<'py>,
    out: Option<String>,
    seeds: Option<u64>,
    speeds: Option<Vec<f64>>,
    quick: bool,
    sets: Vec<(String, String)>,
    jobs: Option<usize>,
    source: Option<(String, String)>,
    extended: bool,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut settings = iwmsim::paper::Settings::of(quick, extended);
    if let Some(s) = seeds {
        settings.seeds = s;
    }
    if let Some(v) = speeds {
        settings.speeds = v;
    }
    settings.base = overrides(sets)?;
    settings.source = self::source(source)?;
    resolve(&settings.source, &settings.base, "`paper`")?;
    let out = match out {
        Some(out) => PathBuf::from(out),
        None => settings.default_out_dir().map_err(to_py)?,
    };
    warn_jobs(py, jobs)?;
    let report = py.detach(|| iwmsim::paper::run(&out, &settings, jobs, force, &|_, _| true)).map_err(to_py)?;
    study_report(py, report)
}

/// A study's report (`paper`, `vehicle_study`) as a dict.
fn study_report(py: Python<'_>, report: iwmsim::paper::PaperReport) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("index", report.index.display().to_string())?;
    d.set_item("runs", report.runs)?;
    d.set_item("seeds", report.seeds)?;
    d.set_item("files", report.files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>())?;
    d.set_item("failures", report.failures)?;
    d.set_item("failure_summary", report.failure_summary)?;
    Ok(d)
}

/// Runs the vehicle study into `out`; returns the report as a dict.
#[pyfunction]
#[pyo3(signature = (out=None, seeds=None, quick=false, eccentricity=None, sets=Vec::new(), jobs=None, source=None, force=false))]
#[allow(clippy::too_many_arguments)]
fn vehicle_study<'py>(
    py: Python<'py>,
    out: Option<String>,
    seeds: Option<u64>,
    quick: bool,
    eccentricity: Option<f64>,
    sets: Vec<(String, String)>,
    jobs: Option<usize>,
    source: Option<(String, String)>,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut study = iwmsim::paper::vehicle::VehicleStudy::of(quick);
    if let Some(s) = seeds {
        study.seeds = s;
    }
    if let Some(e) = eccentricity {
        study.eccentricity_x = e;
    }
    study.base = overrides(sets)?;
    study.source = self::source(source)?;
    study.validate().map_err(to_py)?;
    let out = match out {
        Some(out) => PathBuf::from(out),
        None => study.default_out_dir().map_err(to_py)?,
    };
    warn_jobs(py, jobs)?;
    let report = py.detach(|| iwmsim::paper::vehicle::run(&out, &study, jobs, force, &|_, _| true)).map_err(to_py)?;
    study_report(py, report)
}

/// The motor's Fig. 3 and Fig. 5 into `out`; returns the map's cells and the files.
#[pyfunction]
#[pyo3(signature = (out=None, source=None, sets=Vec::new(), speed_kmh=iwmsim::srm_map::DEFAULT_SPEED_KMH, dt=iwmsim::srm_map::DEFAULT_DT, force=false))]
#[allow(clippy::too_many_arguments)]
fn srm_map<'py>(
    py: Python<'py>,
    out: Option<String>,
    source: Option<(String, String)>,
    sets: Vec<(String, String)>,
    speed_kmh: f64,
    dt: f64,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let resolved = resolve(&self::source(source)?, &overrides(sets)?, "`srm_map`")?;
    let out = match out {
        Some(out) => PathBuf::from(out),
        None => iwmsim::srm_map::default_out(&resolved, speed_kmh, dt).map_err(to_py)?,
    };
    let r = py.detach(|| iwmsim::srm_map::run(&resolved, speed_kmh, dt, &out, force)).map_err(to_py)?;
    let d = PyDict::new(py);
    let cells: Vec<(f64, f64, f64, f64, f64)> =
        r.cells.iter().map(|c| (c.theta_on_deg, c.theta_off_deg, c.stats.mean, c.stats.std, c.stats.peak_current)).collect();
    d.set_item("cells", cells)?;
    d.set_item("strongest", (r.strongest.theta_on_deg, r.strongest.theta_off_deg))?;
    d.set_item("smoothest", (r.smoothest.theta_on_deg, r.smoothest.theta_off_deg))?;
    d.set_item("files", r.files)?;
    Ok(d)
}

/// The Floquet stability of the air gap over a speed range; returns speeds, growth rates,
/// multipliers and the unstable bands, and writes the table and plot into `out`.
#[pyfunction]
#[pyo3(signature = (out=None, source=None, sets=Vec::new(), from_kmh=iwmsim::stability::DEFAULT_RANGE.0, to_kmh=iwmsim::stability::DEFAULT_RANGE.1, step_kmh=iwmsim::stability::DEFAULT_RANGE.2, mode="auto", force=false))]
#[allow(clippy::too_many_arguments)]
fn stability<'py>(
    py: Python<'py>,
    out: Option<String>,
    source: Option<(String, String)>,
    sets: Vec<(String, String)>,
    from_kmh: f64,
    to_kmh: f64,
    step_kmh: f64,
    mode: &str,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let resolved = resolve(&self::source(source)?, &overrides(sets)?, "`stability`")?;
    let (range, mode) = ((from_kmh, to_kmh, step_kmh), iwmsim::stability::Mode::parse(mode).map_err(to_py)?);
    let out = match out {
        Some(out) => PathBuf::from(out),
        None => iwmsim::stability::default_out(&resolved, range, mode).map_err(to_py)?,
    };
    let (scan, _) = py.detach(|| iwmsim::stability::run(&resolved, range, mode, &out, force)).map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("speeds_kmh", scan.speeds_kmh.clone())?;
    d.set_item("growth_rate", scan.results.iter().map(|f| f.growth_rate).collect::<Vec<_>>())?;
    d.set_item("multiplier", scan.results.iter().map(|f| f.multiplier).collect::<Vec<_>>())?;
    d.set_item("bands", scan.bands.clone())?;
    Ok(d)
}

/// A Magic Formula tyre's report (`iwmsim tire`) of the property file `file`, written into
/// `out` (the command's default folder if None); returns its JSON.
#[pyfunction]
#[pyo3(signature = (file, out=None, force=false))]
fn tire(py: Python<'_>, file: String, out: Option<String>, force: bool) -> PyResult<String> {
    py.detach(|| {
        let report = iwmsim::tire_report::tire_report(std::path::Path::new(&file))?;
        let out = out.map_or_else(|| report.default_out(), PathBuf::from);
        report.write(&out, force)?;
        Ok::<_, iwmsim::Error>(report.to_json().to_string())
    })
    .map_err(to_py)
}

/// The damped modes (`iwmsim modes`), written into `out`; returns their JSON.
#[pyfunction]
#[pyo3(signature = (out=None, source=None, sets=Vec::new(), speed_kmh=None, force=false))]
fn modes(
    py: Python<'_>,
    out: Option<String>,
    source: Option<(String, String)>,
    sets: Vec<(String, String)>,
    speed_kmh: Option<f64>,
    force: bool,
) -> PyResult<String> {
    let resolved = resolve_any(&self::source(source)?, &overrides(sets)?)?;
    py.detach(|| {
        let out = match out {
            Some(out) => PathBuf::from(out),
            None => iwmsim::linear::modes_default_out(&resolved, speed_kmh)?,
        };
        let report = iwmsim::linear::modes_report(&resolved, speed_kmh)?;
        report.write(&out, force)?;
        Ok::<_, iwmsim::Error>(report.to_json().to_string())
    })
    .map_err(to_py)
}

/// The frequency responses and the analytic ride RMS (`iwmsim frf`), written into `out`;
/// returns the RMS and peaks as JSON.
#[pyfunction]
#[pyo3(signature = (out=None, source=None, sets=Vec::new(), speed_kmh=None, iso_class=None, uemf=false, from_hz=iwmsim::linear::FRF_DEFAULT_RANGE.0, to_hz=iwmsim::linear::FRF_DEFAULT_RANGE.1, points=iwmsim::linear::FRF_DEFAULT_RANGE.2, force=false))]
#[allow(clippy::too_many_arguments)]
fn frf(
    py: Python<'_>,
    out: Option<String>,
    source: Option<(String, String)>,
    sets: Vec<(String, String)>,
    speed_kmh: Option<f64>,
    iso_class: Option<String>,
    uemf: bool,
    from_hz: f64,
    to_hz: f64,
    points: usize,
    force: bool,
) -> PyResult<String> {
    let resolved = resolve_any(&self::source(source)?, &overrides(sets)?)?;
    let class = iso_class.map(|c| iwmsim::linear::parse_class(&c)).transpose().map_err(to_py)?;
    py.detach(|| {
        let range = (from_hz, to_hz, points);
        let out = match out {
            Some(out) => PathBuf::from(out),
            None => iwmsim::linear::frf_default_out(&resolved, speed_kmh, class, uemf, range)?,
        };
        if !resolved.vehicle.is_quarter() {
            let report = iwmsim::linear::vehicle_frf_report(&resolved, speed_kmh, class, uemf, range)?;
            report.write(&out, force)?;
            return Ok(report.to_json().to_string());
        }
        let report = iwmsim::linear::frf_report(&resolved, speed_kmh, class, uemf, range)?;
        report.write(&out, force)?;
        Ok::<_, iwmsim::Error>(report.to_json().to_string())
    })
    .map_err(to_py)
}

/// Runs an optimisation problem (`iwmsim optimize`), a file or (`problem_json`) the same table
/// as JSON, into `out` (default `out/<name>`); returns the text of its `optimization.json`.
#[pyfunction]
#[pyo3(signature = (problem=None, problem_json=None, out=None, jobs=None, force=false))]
fn optimize(
    py: Python<'_>,
    problem: Option<String>,
    problem_json: Option<String>,
    out: Option<String>,
    jobs: Option<usize>,
    force: bool,
) -> PyResult<String> {
    warn_jobs(py, jobs)?;
    py.detach(|| {
        let p = match (problem, problem_json) {
            (Some(path), _) => iwmsim::optimize::Problem::read(&PathBuf::from(path))?,
            (None, Some(text)) => {
                let spec = serde_json::from_str(&text).map_err(|e| iwmsim::Error::Input(format!("invalid optimisation problem: {e}")))?;
                iwmsim::optimize::Problem::new(spec, std::path::Path::new("."), "optimize")?
            }
            (None, None) => return Err(iwmsim::Error::Input("give an optimisation problem: a file or a dict".into())),
        };
        let out = out.map_or_else(|| iwmsim::run::study_out_dir(&p.name), PathBuf::from);
        iwmsim::optimize::run(&p, &out, iwmsim::optimize::Options { jobs, force }, &|_, _, _| {})?;
        let manifest = out.join("optimization.json");
        std::fs::read_to_string(&manifest).map_err(|e| iwmsim::Error::Input(format!("cannot read {}: {e}", manifest.display())))
    })
    .map_err(to_py)
}

/// One row of the parameter listing: path, symbol, unit, allowed values, meaning, source, kind,
/// default.
type ParamRow = (String, String, String, String, String, String, String, String);

/// Every parameter: path, symbol, unit, allowed values, meaning, source, kind, default.
#[pyfunction]
fn params() -> PyResult<Vec<ParamRow>> {
    Ok(iwmsim::params_with_defaults()
        .map_err(to_py)?
        .into_iter()
        .map(|(p, d)| {
            (
                p.path.to_string(),
                p.symbol.to_string(),
                p.unit.to_string(),
                p.allowed.describe(p.unit),
                p.description.to_string(),
                p.source.to_string(),
                p.variant.unwrap_or("").to_string(),
                d,
            )
        })
        .collect())
}

/// The embedded scenario presets: (name, description).
#[pyfunction]
fn presets() -> Vec<(String, String)> {
    iwmsim::PRESETS
        .iter()
        .map(|p| (p.name.to_string(), scenario_file::parse(p.text, p.name, &[]).map(|s| s.description).unwrap_or_default()))
        .collect()
}

/// The stepping API's external inputs of every machine: (name, unit, meaning), the library's
/// declarations ([`ExternalInputs::all_vars`]).
#[pyfunction]
fn input_vars() -> Vec<(&'static str, &'static str, &'static str)> {
    let vehicles = ExternalInputs::vehicle_vars(2).iter().chain(ExternalInputs::vehicle_vars(4));
    ExternalInputs::all_vars().chain(vehicles).map(|v| (v.name, v.unit, v.description)).collect()
}

/// One run in progress, stepped from Python (the library's `Stepper`).
#[pyclass(module = "iwmsim._native")]
struct Simulation {
    stepper: Option<Stepper>,
    resolved: ResolvedScenario,
    columns: Vec<iwmsim::core::Column>,
    inputs: Vec<&'static iwmsim::core::InputVar>,
}

impl Simulation {
    fn st(&self) -> PyResult<&Stepper> {
        self.stepper.as_ref().ok_or_else(|| PyRuntimeError::new_err("the simulation was finished"))
    }
    fn st_mut(&mut self) -> PyResult<&mut Stepper> {
        self.stepper.as_mut().ok_or_else(|| PyRuntimeError::new_err("the simulation was finished"))
    }
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (source=None, sets=Vec::new()))]
    fn new(source: Option<(String, String)>, sets: Vec<(String, String)>) -> PyResult<Self> {
        let resolved = resolve_any(&self::source(source)?, &overrides(sets)?)?;
        let sim = resolved.build().map_err(|error| to_py(iwmsim::Error::Scenario { origin: resolved.name.clone(), error }))?;
        Ok(Self { stepper: Some(sim.start()), columns: sim.columns(), inputs: sim.input_vars(), resolved })
    }

    /// One integration step.
    fn step(&mut self) -> PyResult<()> {
        self.st_mut()?.step(&mut iwmsim::NoRecorder).map_err(|e| to_py(iwmsim::Error::Run(e)))
    }

    /// Steps until the time reaches `t` [s] (on the step grid) or the window ends.
    fn advance_to(&mut self, py: Python<'_>, t: f64) -> PyResult<()> {
        let st = self.stepper.as_mut().ok_or_else(|| PyRuntimeError::new_err("the simulation was finished"))?;
        // In parts of 2000 steps (about 0.2 s of simulated time, a few milliseconds), so that
        // Ctrl-C is seen between them; the steps are the same as in one advance.
        loop {
            let reached = py.detach(|| st.advance_toward(t, 2000, &mut iwmsim::NoRecorder)).map_err(|e| match e {
                iwmsim::core::Error::InvalidParameter { name, value, expected, .. } => {
                    ScenarioFailure::new_err((format!("invalid `{name}` = {value}: expected {expected}"), name, value, expected))
                }
                other => to_py(iwmsim::Error::Run(other)),
            })?;
            if reached {
                return Ok(());
            }
            py.check_signals()?;
        }
    }

    /// Time of the current state [s].
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.st()?.time())
    }

    /// Whether the window has ended.
    #[getter]
    fn done(&self) -> PyResult<bool> {
        Ok(self.st()?.done())
    }

    /// Every time-series channel at the current state, by name.
    #[getter]
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sample = self.st()?.sample();
        let d = PyDict::new(py);
        for c in &self.columns {
            d.set_item(c.name, c.value(&sample))?;
        }
        Ok(d)
    }

    /// The mechanical energy ledger at the current state (`Stepper::energy`): `stored_j`, the
    /// stored energy's parts and total \[J\], and `power_w`, every force's power into the system
    /// and their sum \[W\], with the inputs held over the last step.
    fn energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (stored, flows) = self.st()?.energy();
        let (e, p, d) = (PyDict::new(py), PyDict::new(py), PyDict::new(py));
        for (name, value) in stored.named() {
            e.set_item(name, value)?;
        }
        e.set_item("total", stored.total())?;
        for (name, value) in flows.named() {
            p.set_item(name, value)?;
        }
        p.set_item("total", flows.total())?;
        d.set_item("stored_j", e)?;
        d.set_item("power_w", p)?;
        Ok(d)
    }

    /// The units of the channels, by name.
    #[getter]
    fn units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for c in &self.columns {
            d.set_item(c.name, c.unit)?;
        }
        Ok(d)
    }

    /// This simulation's external inputs: (name, unit, meaning), from their declarations.
    fn input_vars(&self) -> Vec<(&'static str, &'static str, &'static str)> {
        self.inputs.iter().map(|v| (v.name, v.unit, v.description)).collect()
    }

    /// The external inputs in force, by name (through their declarations).
    fn get_inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.st()?.inputs();
        let d = PyDict::new(py);
        for v in &self.inputs {
            d.set_item(v.name, v.get(i))?;
        }
        Ok(d)
    }

    /// Sets the external inputs by name (each checked; an invalid one changes nothing): a
    /// missing input takes its default (an override unset, a command zero).
    fn set_inputs(&mut self, values: std::collections::HashMap<String, Option<f64>>) -> PyResult<()> {
        if let Some(name) = values.keys().find(|k| !self.inputs.iter().any(|v| v.name == k.as_str())) {
            let known: Vec<&str> = self.inputs.iter().map(|v| v.name).collect();
            return Err(ScenarioFailure::new_err((format!("unknown input `{name}`"), name.clone(), String::new(), known.join(", "))));
        }
        let mut inputs = ExternalInputs::default();
        for v in &self.inputs {
            v.set(&mut inputs, values.get(v.name).copied().flatten());
        }
        self.st_mut()?.set_inputs(inputs).map_err(|error| to_py(iwmsim::Error::Scenario { origin: "inputs".into(), error }))
    }

    /// The resolved scenario, as JSON text.
    fn scenario_json(&self) -> String {
        serde_json::to_string(&self.resolved).unwrap_or_default()
    }

    /// The ABS's slip PID settings and target, if the scenario's brake is (or was) one: JSON text.
    fn brake_json(&self) -> String {
        match self.resolved.brake.controller {
            BrakeControllerSpec::AbsPid(p) => serde_json::json!({ "params": p, "target": self.resolved.abs_target() }).to_string(),
            _ => "null".into(),
        }
    }

    /// Ends the run and returns its metrics and warnings as JSON text.
    fn finish(&mut self) -> PyResult<String> {
        let st = self.stepper.take().ok_or_else(|| PyRuntimeError::new_err("the simulation was finished"))?;
        let o = st.finish(&mut iwmsim::NoRecorder);
        let warnings: Vec<String> = o.warnings.iter().map(|w| w.to_string()).collect();
        let error = o.failure.as_ref().map(|e| e.to_string());
        Ok(serde_json::json!({ "metrics": o.metrics, "stop_reason": o.stop.as_str(), "warnings": warnings, "error": error }).to_string())
    }
}

/// Statistics of a results table into `out`; returns the files.
#[pyfunction]
fn stats(results: String, by: Vec<String>, metrics: Vec<String>, out: String) -> PyResult<Vec<String>> {
    let (_, files) =
        iwmsim::stats::write_stats(std::path::Path::new(&results), &by, &metrics, std::path::Path::new(&out)).map_err(to_py)?;
    Ok(files.iter().map(|f| f.display().to_string()).collect())
}

/// Sensitivity indices of a results table into `out`, as JSON text.
#[pyfunction]
fn sensitivity(results: String, metric: String, resamples: usize, out: String) -> PyResult<String> {
    let (kind, idx, files) =
        iwmsim::sensitivity::analyze(std::path::Path::new(&results), &metric, resamples, std::path::Path::new(&out)).map_err(to_py)?;
    let rows: serde_json::Map<String, serde_json::Value> = idx
        .iter()
        .map(|x| {
            (
                x.name.clone(),
                serde_json::json!({
                    "s1": x.s1, "s1_ci": [x.s1_ci.0, x.s1_ci.1], "st": x.st, "st_ci": [x.st_ci.0, x.st_ci.1],
                    "implausible": if kind == iwmsim::sensitivity::Kind::Sobol { x.implausible() } else { None },
                }),
            )
        })
        .collect();
    let kind = match kind {
        iwmsim::sensitivity::Kind::Sobol => "sobol",
        iwmsim::sensitivity::Kind::Morris => "morris",
    };
    let files: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    Ok(serde_json::json!({ "kind": kind, "indices": rows, "files": files }).to_string())
}

/// The dashboard of a run folder (or the given channels) into `out`; returns the files.
#[pyfunction]
#[pyo3(signature = (run_dir, out, channels=None, lead_in=false))]
fn plot(run_dir: String, out: String, channels: Option<Vec<String>>, lead_in: bool) -> PyResult<Vec<String>> {
    let (run_dir, out) = (std::path::Path::new(&run_dir), std::path::Path::new(&out));
    let files = iwmsim::view::plot_run(run_dir, out, channels.as_deref(), lead_in).map_err(to_py)?;
    Ok(files.iter().map(|f| f.display().to_string()).collect())
}

/// The comparison of run folders into `out`, as JSON text.
#[pyfunction]
fn compare(runs: Vec<String>, out: String, lead_in: bool) -> PyResult<String> {
    let dirs: Vec<std::path::PathBuf> = runs.iter().map(std::path::PathBuf::from).collect();
    let c = iwmsim::view::compare(&dirs, std::path::Path::new(&out), lead_in).map_err(to_py)?;
    let metrics: Vec<serde_json::Value> = c
        .metrics
        .iter()
        .map(|m| serde_json::json!({ "metric": m.name, "values": m.values, "diff": m.diffs(), "relative": m.relative() }))
        .collect();
    let differences: serde_json::Map<String, serde_json::Value> =
        c.differences.iter().map(|(p, v)| (p.clone(), serde_json::json!(v))).collect();
    let files: Vec<String> = c.files.iter().map(|f| f.display().to_string()).collect();
    Ok(serde_json::json!({ "runs": c.runs, "metrics": metrics, "differences": differences, "files": files }).to_string())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_size, m)?)?;
    m.add_function(wrap_pyfunction!(paper, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle_study, m)?)?;
    m.add_function(wrap_pyfunction!(srm_map, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(tire, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_case, m)?)?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(input_vars, m)?)?;
    m.add_function(wrap_pyfunction!(plot, m)?)?;
    m.add_function(wrap_pyfunction!(stats, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_class::<Simulation>()?;
    m.add("ScenarioFailure", m.py().get_type::<ScenarioFailure>())?;
    Ok(())
}
