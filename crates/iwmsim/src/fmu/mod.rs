//! The corner as an FMI 2.0 Co-Simulation FMU: its variables, `modelDescription.xml`, the
//! co-simulation instance the `iwmsim-fmu` shared library wraps, and the archive.
//!
//! Everything an importer sees is decided here, once: the C shell (`crates/iwmsim-fmu`)
//! translates the FMI calls to [`Slave`] and back, and `iwmsim fmu` calls [`write_fmu`].
//!
//! - [`ModelVariables`]: every scalar scenario parameter, the external inputs and every
//!   time-series channel, from the library's metadata tables.
//! - [`model_description`]: the XML, with the units in `UnitDefinitions`.
//! - [`Slave`]: one instance (state machine, checks, the communication-step grid, the end of the
//!   window, FMU states and their serialisation, logging).
//! - [`write_fmu`]: the `.fmu` archive with the binary, the resolved scenario as a resource and
//!   a documentation page.

mod description;
mod slave;
pub mod units;
mod variables;
mod zip;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::ResolvedScenario;

pub use description::model_description;
pub use slave::{LogEntry, Phase, Slave, StepStatus};
pub use variables::{BaseType, Causality, FmiVariability, ModelVariables, Role, Value, Variable, inputs_of, tunable};
pub use zip::{ZipEntry, zip};

use crate::error::{Error, IoContext, Result};
use crate::{scenario_file, write};

/// The FMU's model identifier: the name of its shared library and the prefix of nothing (the
/// FMI 2.0 functions are exported under their standard names).
pub const MODEL_IDENTIFIER: &str = "iwmsim_corner";

/// The file name of the shared library that `crates/iwmsim-fmu` builds on this platform.
pub const LIBRARY_FILE: &str = if cfg!(windows) {
    "iwmsim_fmu.dll"
} else if cfg!(target_os = "macos") {
    "libiwmsim_fmu.dylib"
} else {
    "libiwmsim_fmu.so"
};

/// The FMI 2.0 platform folder and library extension of this platform (Linux is the one built
/// and tested).
pub const PLATFORM: (&str, &str) = if cfg!(windows) {
    ("win64", "dll")
} else if cfg!(target_os = "macos") {
    ("darwin64", "dylib")
} else {
    ("linux64", "so")
};

/// A log category of the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// What the run does: initialisation, the end of the window with its metrics.
    Events,
    /// The FMI calls made, with their arguments.
    Calls,
    /// A warning: a result flagged as implausible.
    Warning,
    /// A step that ended early: the window ended inside it (the normal end of a run, which the
    /// step's `fmi2Discard` and `fmi2Terminated` report; logged only with debug logging on).
    Discard,
    /// A refused call, a failed step or an internal error caught at the C boundary, with the
    /// reason.
    Error,
    /// Every category.
    All,
}

impl Category {
    /// Every category, in `modelDescription.xml` order.
    pub const ALL: [Category; 6] =
        [Category::Events, Category::Calls, Category::Warning, Category::Discard, Category::Error, Category::All];

    /// The name in `LogCategories`.
    pub fn name(self) -> &'static str {
        LOG_CATEGORIES[self as usize].0
    }

    /// Whether it reports a problem (a warning or an error): such messages are always logged.
    /// The normal end of a run is not one.
    pub fn is_status(self) -> bool {
        matches!(self, Category::Warning | Category::Error)
    }
}

/// The log categories: name and meaning, in [`Category`] order.
pub const LOG_CATEGORIES: [(&str, &str); 6] = [
    ("logEvents", "what the run does: initialisation, the end of the window with its metrics (debug logging)"),
    ("logCalls", "every FMI call with its arguments (debug logging)"),
    ("logStatusWarning", "a result flagged as physically implausible (always logged)"),
    ("logStatusDiscard", "a step cut short: the window ended inside it, the normal end of a run (debug logging)"),
    ("logStatusError", "a refused call, a failed step or an internal error caught at the C boundary, with the reason (always logged)"),
    ("logAll", "every category"),
];

/// The GUID of the FMU of a resolved scenario text: a hash of the text and the crate version,
/// in GUID form, so the same scenario and build give the same GUID.
pub fn guid(text: &str) -> String {
    // FNV-1a, 64 bit, twice with different offsets: 128 bits.
    let fnv = |offset: u64| {
        let mut h = offset;
        for b in env!("CARGO_PKG_VERSION").bytes().chain([0]).chain(text.bytes()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x6c62_272e_07bb_0142));
    format!("{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}", a >> 32, (a >> 16) & 0xffff, a & 0xffff, b >> 48, b & 0xffff_ffff_ffff)
}

/// The shared library to pack: `IWMSIM_FMU_LIB` if set, else `libiwmsim_fmu.so` beside the
/// running executable, in its `deps/` (where cargo builds it with the `iwmsim` command), or in
/// `build_deps`, the build tree's `deps/` folder the executable was compiled in (so that a binary
/// installed by `cargo install --path` finds the library of its own build).
pub fn find_binary(build_deps: Option<&Path>) -> Result<PathBuf> {
    if let Some(path) = std::env::var_os("IWMSIM_FMU_LIB") {
        let path = PathBuf::from(path);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(Error::Input(format!(
                "IWMSIM_FMU_LIB = {} is not a file: expected the FMU's shared library {LIBRARY_FILE}",
                path.display()
            )))
        };
    }
    let exe = std::env::current_exe().map_err(|e| Error::Input(format!("cannot locate the running executable: {e}")))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let mut candidates = vec![dir.join(LIBRARY_FILE), dir.join("deps").join(LIBRARY_FILE)];
    candidates.extend(build_deps.map(|d| d.join(LIBRARY_FILE)));
    candidates.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
        let looked: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
        Error::Input(format!(
            "the FMU's shared library {LIBRARY_FILE} was not found for {} (looked in {}): build it with `cargo build --release -p \
             iwmsim-fmu` in the source tree (a `cargo clean` removes it) or point IWMSIM_FMU_LIB at it",
            exe.display(),
            looked.join(", ")
        ))
    })
}

/// The directory of an `fmuResourceLocation` URI (`file:///path`, `file://localhost/path` or
/// `file:/path`, percent-encoded), or of a plain path, which some importers pass.
pub fn resource_path(location: &str) -> Result<PathBuf> {
    let bad = |why: &str| Error::Input(format!("fmuResourceLocation `{location}`: {why}"));
    let path = match location.strip_prefix("file:") {
        Some(rest) => {
            let rest = rest.strip_prefix("//localhost").or_else(|| rest.strip_prefix("//")).unwrap_or(rest);
            if !rest.starts_with('/') {
                return Err(bad("expected a file URI with an absolute path, e.g. file:///tmp/fmu/resources"));
            }
            let bytes = rest.as_bytes();
            let mut out = Vec::with_capacity(bytes.len());
            let mut i = 0;
            while i < bytes.len() {
                if bytes[i] == b'%' {
                    let hex =
                        bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok()).and_then(|h| u8::from_str_radix(h, 16).ok());
                    out.push(hex.ok_or_else(|| bad("a % not followed by two hexadecimal digits"))?);
                    i += 3;
                } else {
                    out.push(bytes[i]);
                    i += 1;
                }
            }
            PathBuf::from(String::from_utf8(out).map_err(|_| bad("the decoded path is not UTF-8"))?)
        }
        None if location.contains("://") => return Err(bad("only file URIs are supported")),
        None => PathBuf::from(location),
    };
    Ok(path)
}

/// What [`write_fmu`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuReport {
    /// The archive.
    pub path: PathBuf,
    /// Its GUID.
    pub guid: String,
    /// Parameters, inputs and outputs.
    pub counts: (usize, usize, usize),
    /// Size of the archive \[bytes\].
    pub bytes: usize,
}

/// Writes the FMU of `resolved` to `out` (atomically: a failed write leaves no partial file),
/// packing the shared library `binary`.
pub fn write_fmu(resolved: &ResolvedScenario, binary: &Path, out: &Path) -> Result<FmuReport> {
    let text = scenario_file::to_toml(resolved.scenario())?;
    let vars = ModelVariables::new(resolved)?;
    // The instance reads the scenario back from the archive: it must see the same variables.
    let check = Slave::new(&text, None)?;
    if check.variables() != &vars {
        return Err(Error::Input("the scenario does not read back to the same FMU variables (a bug in iwmsim)".into()));
    }
    let guid = guid(&text);
    let sim = resolved.build().map_err(|error| Error::Scenario { origin: "the FMU's scenario".into(), error })?;
    let plan = sim.plan();
    let xml = model_description(resolved, plan, &vars, &guid)?;
    let so = std::fs::read(binary).io("read the FMU's shared library", binary)?;
    let page = documentation(resolved, &vars, &guid, plan.dt * plan.macro_every as f64);
    let entries = vec![
        ZipEntry { name: "modelDescription.xml".into(), bytes: xml.into_bytes(), executable: false },
        ZipEntry { name: format!("binaries/{}/{MODEL_IDENTIFIER}.{}", PLATFORM.0, PLATFORM.1), bytes: so, executable: true },
        ZipEntry { name: "resources/scenario.toml".into(), bytes: text.clone().into_bytes(), executable: false },
        ZipEntry { name: "documentation/index.html".into(), bytes: page.into_bytes(), executable: false },
        ZipEntry { name: "documentation/scenario.toml".into(), bytes: text.into_bytes(), executable: false },
    ];
    let bytes = zip(&entries)?;
    write::write_atomic(out, &bytes)?;
    let count = |c| vars.list().iter().filter(|v| v.causality == c).count();
    Ok(FmuReport {
        path: out.to_path_buf(),
        guid,
        counts: (count(Causality::Parameter), count(Causality::Input), count(Causality::Output)),
        bytes: bytes.len(),
    })
}

/// What the FMU models, in its name and description: `corner` (the quarter car), `half car`
/// or `full vehicle`.
pub fn model_kind(resolved: &ResolvedScenario) -> &'static str {
    match resolved.vehicle.corners() {
        1 => "corner",
        2 => "half car",
        _ => "full vehicle",
    }
}

/// `documentation/index.html`: how the FMU behaves (its internal step `step` \[s\]) and every
/// variable.
fn documentation(resolved: &ResolvedScenario, vars: &ModelVariables, guid: &str, step: f64) -> String {
    use description::xml_escape as esc;
    let mut h = String::new();
    let _ = write!(
        h,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>iwmsim {kind} FMU: {name}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}}code{{font-size:95%}}</style></head><body>
<h1>iwmsim {kind} FMU: {name}</h1>
<p>{description}</p>
<p>FMI 2.0 Co-Simulation, model identifier <code>{MODEL_IDENTIFIER}</code>, GUID <code>{guid}</code>, iwmsim {version}.
The scenario it was generated from, with every default filled in, is <a href="scenario.toml">scenario.toml</a>; the
structure (suspension, road kind, brake controller kind, integrator) is fixed by it: generate another FMU to change it.</p>
<h2>Behaviour</h2>
<ul>
<li><b>Time.</b> <code>fmi2ExitInitializationMode</code> runs the scenario's constant-speed lead-in; the start time is the brake
onset (t = 0 of <code>iwmsim run</code>).</li>
<li><b>Steps.</b> <code>fmi2DoStep</code> takes any communication step that is a whole multiple of the internal step
({step} s here), so the smallest communication step is {step} s; any other is refused with a logged error.</li>
<li><b>The end of the window</b> (the stop below <code>simulation.v_stop</code>, a complete cruise, the time limit):
the step returns <code>fmi2Discard</code>, <code>fmi2GetBooleanStatus(fmi2Terminated)</code> is true and
<code>fmi2LastSuccessfulTime</code> is the end. With <code>fmu.hold_after_end = true</code> the FMU holds the final state and
keeps stepping instead: set it for masters that take <code>fmi2Discard</code> as a failure (libcosim) or run to their own
stop time (Simulink).</li>
<li><b>Inputs.</b> <code>brake_torque_cmd</code> is used with <code>brake.controller.kind = "external"</code>, <code>road_z</code>
with <code>road.profile.kind = "external"</code>; <code>theta_on_deg</code>, <code>theta_off_deg</code> and <code>current_limit</code>
override the chopping controller once set (until then the tunable parameters of the same name apply).{corners}</li>
<li><b>States.</b> <code>fmi2GetFMUstate</code>/<code>fmi2SetFMUstate</code> copy the whole run; a serialised state is the
parameters, the inputs and the journal of the run, replayed on deserialisation (bit for bit the same state).</li>
</ul>
<h2>Variables</h2>
<table><tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>
"#,
        name = esc(&resolved.name),
        kind = model_kind(resolved),
        corners = corner_inputs(resolved),
        description = esc(&resolved.description),
        version = env!("CARGO_PKG_VERSION"),
    );
    for v in vars.list() {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&v.name),
            v.causality,
            v.variability.as_str(),
            v.base.as_str(),
            v.unit.map(esc).unwrap_or_default(),
            v.start.as_ref().map(|s| esc(&s.to_xml())).unwrap_or_default(),
            esc(&v.description)
        );
    }
    h.push_str("</table></body></html>\n");
    h
}

/// The documentation's sentence on a vehicle's own inputs (nothing for the quarter car).
fn corner_inputs(resolved: &ResolvedScenario) -> String {
    let vars = iwmsim_core::ExternalInputs::vehicle_vars(resolved.vehicle.corners());
    if vars.is_empty() {
        return String::new();
    }
    let names: Vec<String> = vars.iter().filter(|v| v.name != "steer").map(|v| format!("<code>{}</code>", v.name)).collect();
    let steer = if vars.iter().any(|v| v.name == "steer") {
        " <code>steer</code> replaces the scenario's steering (open loop or driver) while set."
    } else {
        ""
    };
    format!(
        " Each corner's own inputs ({}) replace the shared <code>brake_torque_cmd</code> and <code>motor_torque_demand</code> \
         at that corner while set (a corner's brake command with its brake's <code>kind = \"external\"</code>).{steer}",
        names.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_locations_decode_to_paths() {
        assert_eq!(resource_path("file:///tmp/a%20b/resources").unwrap(), PathBuf::from("/tmp/a b/resources"));
        assert_eq!(resource_path("file://localhost/tmp/x/").unwrap(), PathBuf::from("/tmp/x/"));
        assert_eq!(resource_path("file:/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resource_path("/plain/path").unwrap(), PathBuf::from("/plain/path"));
        assert!(resource_path("http://host/x").is_err());
        assert!(resource_path("file:///tmp/%zz").is_err());
    }

    #[test]
    fn the_guid_is_a_guid_of_the_text() {
        let (a, b) = (guid("a = 1"), guid("a = 2"));
        assert_ne!(a, b);
        assert_eq!(a, guid("a = 1"));
        let hex: String = a.chars().filter(char::is_ascii_hexdigit).collect();
        assert_eq!((a.len(), hex.len()), (38, 32), "{a}");
    }
}
