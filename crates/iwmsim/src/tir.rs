//! Tyre property files (`.tir`, the MF-Tyre / ADAMS format) read into a
//! [`MagicFormula`].
//!
//! A property file is a list of sections (`[LONGITUDINAL_COEFFICIENTS]`) of `KEY = value`
//! lines. The reader takes:
//! - comments: a line starting with `!` or `$`, and the rest of a line after a `$` or `!`
//!   outside quotes;
//! - values that are numbers (`1.5`, `-2.1e-3`, Fortran's `1.0D+02`) or quoted strings
//!   (`'meter'`, `"PAC2002"`);
//! - keys in any order and any letter case; a table section (`[SHAPE]`, whose first line is
//!   `{radial width}`) is skipped.
//!
//! Every value is converted to SI by the file's `[UNITS]` (LENGTH, FORCE, ANGLE, MASS, TIME
//! and PRESSURE, which defaults to FORCE/LENGTH²), each key by its dimension
//! ([`MF_KEYS`]). A key the file leaves out takes the MF documentation's default and is listed
//! in [`TireFile::defaulted`]; INFLPRES defaults to NOMPRES. An unknown key or section is a
//! warning naming its line ([`TireFile::warnings`]); a line that does not parse, a value that
//! is not a number, an unknown unit, an unknown FITTYP, or a missing `[MODEL]`, `[DIMENSION]`,
//! `[VERTICAL]` or `[LONGITUDINAL_COEFFICIENTS]` is an [`Error::Tire`] naming the file, the
//! line and the key.

use std::collections::BTreeMap;
use std::path::Path;

use iwmsim_core::tire::mf::{Dimension, MF_IGNORED_SECTIONS, MF_KEYS, MagicFormula, MfCoefficients, mf_key};

use crate::error::{Error, Result};

/// A property file, read.
#[derive(Debug, Clone, PartialEq)]
pub struct TireFile {
    /// The file as given.
    pub file: String,
    /// The tyre, in SI.
    pub tire: MagicFormula,
    /// The keys the file leaves out, each at its default ([`MF_KEYS`]).
    pub defaulted: Vec<&'static str>,
    /// What the reader passed over: unknown keys and sections, keys given twice.
    pub warnings: Vec<String>,
    /// `[MODEL] TYRESIDE`, as written (`LEFT`, `RIGHT`), where given.
    pub tyre_side: Option<String>,
    /// `[MODEL] USE_MODE`, where given.
    pub use_mode: Option<f64>,
    /// The comment lines (`!`, `$`) before the first section: where the file says what tyre it
    /// is, its source and its licence.
    pub header: Vec<String>,
}

/// `[MODEL]` keys the reader knows and the model does not need (bookkeeping of the solvers the
/// file was written for).
const MODEL_KEYS: &[&str] = &[
    "PROPERTY_FILE_FORMAT",
    "USE_MODE",
    "TYRESIDE",
    "MF_VERSION",
    "ROAD_INCREMENT",
    "ROAD_DIRECTION",
    "CONTACT_MODEL",
    "FE_FILE",
    "FUNCTION_NAME",
    "N_TIRE_STATES",
    "USER_SUB_ID",
    "HMAX_LOCAL",
    "TIME_SWITCH_INTEG",
    "SWITCH_INTEG",
    "TYPE",
];

/// The sections without which a file describes no braking tyre.
const REQUIRED: &[&str] = &["MODEL", "DIMENSION", "VERTICAL", "LONGITUDINAL_COEFFICIENTS"];

/// A value as written: a number or a string.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    Number(f64),
    Text(String),
}

/// Reads the property file at `path` (module docs).
pub fn read_tir(path: &Path) -> Result<TireFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io("cannot read the tyre file", path, e))?;
    parse_tir(&text, &path.display().to_string())
}

/// Reads a property file's `text`; `file` names it in errors and warnings.
pub fn parse_tir(text: &str, file: &str) -> Result<TireFile> {
    let err = |line: Option<usize>, key: &str, message: String| Error::Tire { file: file.into(), line, key: key.into(), message };
    let mut section: Option<(String, usize)> = None;
    let mut table = false;
    let mut read_keys = false;
    let mut seen_sections: BTreeMap<String, usize> = BTreeMap::new();
    let mut values: BTreeMap<String, (Value, usize, String)> = BTreeMap::new();
    let mut warnings = Vec::new();
    let mut header = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('!') || line.starts_with('$') {
            if section.as_ref().is_none_or(|(s, _)| s == "MDI_HEADER") {
                header.push(line.to_string());
            }
            continue;
        }
        let line = strip_comment(line).trim();
        if line.is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix('[') {
            let name = rest.strip_suffix(']').ok_or_else(|| err(Some(n), "", format!("`{line}`: a section header is `[NAME]`")))?;
            let name = name.trim().to_ascii_uppercase();
            if let Some(first) = seen_sections.insert(name.clone(), n) {
                warnings.push(format!("line {n}: section [{name}] again (first on line {first}); its keys are read as if one section"));
            }
            let known = MF_KEYS.iter().any(|k| k.section == name)
                || MF_IGNORED_SECTIONS.iter().any(|(s, _)| *s == name)
                || name == "MODEL"
                || name == "UNITS";
            if !known {
                warnings
                    .push(format!("line {n}: section [{name}] is not part of the Magic Formula's property file; its keys are not read"));
            }
            read_keys = name == "UNITS" || seen_known(&name);
            section = Some((name, n));
            table = false;
            continue;
        }
        let Some((name, _)) = &section else {
            return Err(err(Some(n), "", format!("`{line}` comes before the first section")));
        };
        if line.starts_with('{') {
            table = true;
            continue;
        }
        if !read_keys {
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            if table {
                continue;
            }
            return Err(err(Some(n), "", format!("`{line}`: expected `KEY = value`")));
        };
        let key = key.trim().to_ascii_uppercase();
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(err(Some(n), &key, format!("`{line}`: a key is letters, digits and `_`")));
        }
        let value = parse_value(value.trim())
            .ok_or_else(|| err(Some(n), &key, format!("`{}` is neither a number nor a quoted string", value.trim())))?;
        if let Some((_, first, _)) = values.get(&key) {
            warnings.push(format!("line {n}: {key} again (first on line {first}); the later value is used"));
        }
        values.insert(key, (value, n, name.clone()));
    }
    for s in REQUIRED {
        if !seen_sections.contains_key(*s) {
            return Err(err(
                None,
                "",
                format!("no [{s}] section (a Magic Formula file needs [MODEL], [DIMENSION], [VERTICAL] and [LONGITUDINAL_COEFFICIENTS])"),
            ));
        }
    }
    let units = Units::from_values(&values, &err)?;

    let mut c = MfCoefficients::default();
    let mut given = Vec::new();
    let (mut format, mut tyre_side, mut use_mode) = (None, None, None);
    for (key, (value, n, sec)) in &values {
        if sec == "UNITS" {
            continue;
        }
        if let Some(k) = mf_key(key) {
            let Value::Number(x) = value else {
                return Err(err(Some(*n), key, format!("{key} must be a number ({}), not a string", k.dimension.si_unit())));
            };
            c.set(k.name, x * units.factor(k.dimension));
            given.push(k.name);
            continue;
        }
        match (key.as_str(), value) {
            ("PROPERTY_FILE_FORMAT", Value::Text(t)) => format = Some(t.to_ascii_uppercase()),
            ("TYRESIDE", Value::Text(t)) => tyre_side = Some(t.clone()),
            ("USE_MODE", Value::Number(x)) => use_mode = Some(*x),
            _ if sec == "MODEL" && MODEL_KEYS.contains(&key.as_str()) => {}
            _ => warnings.push(format!("line {n}: {key} in [{sec}] is not a key of the Magic Formula; ignored")),
        }
    }
    if !given.contains(&"FITTYP") {
        match format.as_deref() {
            Some("PAC2002" | "MF_05" | "MF-TYRE 5.2") => c.FITTYP = 52.0,
            _ => {
                return Err(err(
                    None,
                    "FITTYP",
                    "no FITTYP in [MODEL] (and no PROPERTY_FILE_FORMAT = 'PAC2002' to take MF 5.2 from)".into(),
                ));
            }
        }
    }
    for required in ["FNOMIN", "UNLOADED_RADIUS"] {
        if !given.contains(&required) {
            return Err(err(None, required, format!("no {required}: the Magic Formula divides by it")));
        }
    }
    if !given.contains(&"INFLPRES") {
        c.INFLPRES = c.NOMPRES;
    }
    let tire = MagicFormula::new(c).map_err(|e| err(values.get(e.key).map(|v| v.1), e.key, e.message))?;
    let defaulted = MF_KEYS.iter().map(|k| k.name).filter(|k| !given.contains(k)).collect();
    Ok(TireFile { file: file.into(), tire, defaulted, warnings, tyre_side, use_mode, header })
}

/// Whether a section's keys are read (a section of the table or `[MODEL]`).
fn seen_known(section: &str) -> bool {
    section == "MODEL" || MF_KEYS.iter().any(|k| k.section == section)
}

/// The line without a trailing `$` or `!` comment outside quotes.
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    for (i, ch) in line.char_indices() {
        match (quote, ch) {
            (None, '\'' | '"') => quote = Some(ch),
            (Some(q), c) if c == q => quote = None,
            (None, '$' | '!') => return &line[..i],
            _ => {}
        }
    }
    line
}

/// A value: a quoted string, or a number (Fortran's `D` exponent read as `E`).
fn parse_value(v: &str) -> Option<Value> {
    for q in ['\'', '"'] {
        if let Some(rest) = v.strip_prefix(q) {
            return rest.strip_suffix(q).map(|t| Value::Text(t.trim().to_string()));
        }
    }
    let number = v.replace(['D', 'd'], "e");
    number.parse::<f64>().ok().filter(|x| !x.is_nan()).map(Value::Number)
}

/// The file's `[UNITS]` as factors to SI.
#[derive(Debug, Clone, Copy)]
struct Units {
    length: f64,
    force: f64,
    angle: f64,
    mass: f64,
    time: f64,
    pressure: f64,
}

/// The units a `[UNITS]` key may name, with their factors to SI.
const UNIT_NAMES: &[(&str, &[(&str, f64)])] = &[
    (
        "LENGTH",
        &[
            ("meter", 1.0),
            ("metre", 1.0),
            ("m", 1.0),
            ("millimeter", 1e-3),
            ("mm", 1e-3),
            ("centimeter", 1e-2),
            ("cm", 1e-2),
            ("km", 1e3),
            ("inch", 0.0254),
            ("in", 0.0254),
            ("foot", 0.3048),
            ("ft", 0.3048),
        ],
    ),
    (
        "FORCE",
        &[
            ("newton", 1.0),
            ("n", 1.0),
            ("kilonewton", 1e3),
            ("kn", 1e3),
            ("pound_force", 4.448_221_615_260_5),
            ("lbf", 4.448_221_615_260_5),
            ("kg_force", 9.806_65),
            ("kgf", 9.806_65),
        ],
    ),
    (
        "ANGLE",
        &[
            ("radian", 1.0),
            ("radians", 1.0),
            ("rad", 1.0),
            ("degree", std::f64::consts::PI / 180.0),
            ("degrees", std::f64::consts::PI / 180.0),
            ("deg", std::f64::consts::PI / 180.0),
        ],
    ),
    (
        "MASS",
        &[("kg", 1.0), ("kilogram", 1.0), ("gram", 1e-3), ("g", 1e-3), ("tonne", 1e3), ("pound_mass", 0.453_592_37), ("lbm", 0.453_592_37)],
    ),
    (
        "TIME",
        &[
            ("second", 1.0),
            ("seconds", 1.0),
            ("s", 1.0),
            ("millisecond", 1e-3),
            ("ms", 1e-3),
            ("minute", 60.0),
            ("min", 60.0),
            ("hour", 3600.0),
            ("h", 3600.0),
        ],
    ),
    (
        "PRESSURE",
        &[
            ("pascal", 1.0),
            ("pa", 1.0),
            ("kilopascal", 1e3),
            ("kpa", 1e3),
            ("bar", 1e5),
            ("psi", 6_894.757_293_168),
            ("megapascal", 1e6),
            ("mpa", 1e6),
        ],
    ),
];

impl Units {
    fn from_values(values: &BTreeMap<String, (Value, usize, String)>, err: &impl Fn(Option<usize>, &str, String) -> Error) -> Result<Self> {
        let mut f = [1.0; 6];
        for (slot, (key, names)) in UNIT_NAMES.iter().enumerate() {
            let Some((value, n, sec)) = values.get(*key) else { continue };
            if sec != "UNITS" {
                continue;
            }
            let Value::Text(t) = value else {
                return Err(err(Some(*n), key, format!("{key} must name a unit in quotes ('{}')", names[0].0)));
            };
            let lower = t.to_ascii_lowercase();
            f[slot] = names.iter().find(|(u, _)| *u == lower).map(|(_, x)| *x).ok_or_else(|| {
                let allowed: Vec<&str> = names.iter().map(|(u, _)| *u).collect();
                err(Some(*n), key, format!("{key} = '{t}': allowed are {}", allowed.join(", ")))
            })?;
        }
        let pressure_given = values.get("PRESSURE").is_some_and(|v| v.2 == "UNITS");
        let [length, force, angle, mass, time, pressure] = f;
        Ok(Self { length, force, angle, mass, time, pressure: if pressure_given { pressure } else { force / (length * length) } })
    }

    fn factor(&self, d: Dimension) -> f64 {
        let Self { length: l, force: f, angle: a, mass: m, time: t, pressure: p } = *self;
        match d {
            Dimension::None => 1.0,
            Dimension::Length => l,
            Dimension::Force => f,
            Dimension::Angle => a,
            Dimension::Speed => l / t,
            Dimension::Pressure => p,
            Dimension::Mass => m,
            Dimension::Inertia => m * l * l,
            Dimension::Acceleration => l / (t * t),
            Dimension::Stiffness => f / l,
            Dimension::Damping => f * t / l,
            Dimension::RotationalStiffness => f * l / a,
            Dimension::Frequency => 1.0 / t,
        }
    }
}

/// The property files shipped with iwmsim (`scenarios/tires/`), by the name the shipped
/// scenarios give them: [`inline`] takes one of these where its name is given and no such file
/// is on disk (a preset, a scenario copied elsewhere).
pub const SHIPPED_TIRES: &[(&str, &str)] = &[
    ("tires/burckhardt-dry-asphalt.tir", include_str!("../../../scenarios/tires/burckhardt-dry-asphalt.tir")),
    ("tires/burckhardt-wet-asphalt.tir", include_str!("../../../scenarios/tires/burckhardt-wet-asphalt.tir")),
];

/// Reads the property file that `table`'s `tire.file` names (a scenario's TOML tree), relative
/// to `base` (the scenario file's folder; the working folder for a preset or scenario text),
/// and puts its values into `tire.mf`, under the keys the scenario does not set itself (so that
/// `--set tire.mf.LMUX=0.9` scales the file's tyre). Removes `tire.file`, sets `tire.kind =
/// "magic_formula"` where the scenario leaves it out, and writes into `tire.source` the file,
/// its version and what the reader passed over. Returns the file read, if any.
pub fn inline(table: &mut toml::Table, base: &Path) -> Result<Option<TireFile>> {
    let Some(tire) = table.get_mut("tire").and_then(|t| t.as_table_mut()) else { return Ok(None) };
    let Some(file) = tire.remove("file") else { return Ok(None) };
    let Some(name) = file.as_str() else {
        return Err(Error::Input(format!("tire.file = {file}: expected the path of a .tir property file, as a string")));
    };
    match tire.get("kind").map(|k| k.as_str()) {
        None => {
            tire.insert("kind".into(), toml::Value::String("magic_formula".into()));
        }
        Some(Some("magic_formula")) => {}
        Some(other) => {
            return Err(Error::Input(format!(
                "tire.file = \"{name}\" is read with tire.kind = \"magic_formula\", not {}",
                other.map_or("a non-text kind".to_string(), |k| format!("\"{k}\""))
            )));
        }
    }
    let path = base.join(name);
    let read = match std::fs::read_to_string(&path) {
        Ok(text) => parse_tir(&text, &path.display().to_string())?,
        Err(e) => match SHIPPED_TIRES.iter().find(|(shipped, _)| *shipped == name) {
            Some((_, text)) if e.kind() == std::io::ErrorKind::NotFound => parse_tir(text, &format!("{name} (shipped with iwmsim)"))?,
            _ => return Err(Error::io("cannot read the tyre file (tire.file)", &path, e)),
        },
    };
    let mf = tire.entry("mf").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(mf) = mf.as_table_mut() else {
        return Err(Error::Input("tire.mf must be a table of Magic Formula coefficients".into()));
    };
    for k in MF_KEYS.iter().filter(|k| !read.defaulted.contains(&k.name)) {
        if !mf.contains_key(k.name) {
            mf.insert(k.name.into(), toml::Value::Float(read.tire.c.get(k.name).unwrap_or(k.default)));
        }
    }
    if !tire.contains_key("source") {
        let mut source = format!("{name} ({})", read.tire.version.as_str());
        if !read.warnings.is_empty() {
            source += &format!("; the reader passed over: {}", read.warnings.join("; "));
        }
        tire.insert("source".into(), toml::Value::String(source));
    }
    Ok(Some(read))
}

#[cfg(test)]
mod tests;
