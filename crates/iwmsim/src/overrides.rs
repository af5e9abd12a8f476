//! Typed overrides: `path = value` applied to a scenario's value tree, each checked against the
//! parameter metadata ([`iwmsim_core::PARAMS`]) before it is applied, so an error names the
//! override as it was written, its field, its unit and what is allowed.
//!
//! - An unknown path is refused with the nearest known one.
//! - A key of a tagged section (`road.profile.class`) applies only to its `kind`.
//! - Setting a `kind` switches the section to that kind with every other key at the new kind's
//!   defaults (`road.profile.kind = "bump"` drops the ISO keys).
//! - A table value sets each of its keys (`road.friction = {c1 = 1.2, c2 = 25, c3 = 0.5}`).

use std::fmt;

use iwmsim_core::{Allowed, PARAMS, ParamInfo, param};

use crate::error::{Error, Result};
use crate::scenario_file::suggestion;

/// One override: a parameter path and a typed value.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    path: String,
    value: toml::Value,
}

impl Override {
    /// `path = value`.
    pub fn new(path: impl Into<String>, value: impl Into<toml::Value>) -> Self {
        Self { path: path.into(), value: value.into() }
    }

    /// Parses the command-line form `path=value`: the value is a TOML literal (number,
    /// boolean, quoted string, array, inline table) or else a bare string.
    pub fn parse(set: &str) -> Result<Self> {
        let bad = |message: String| Error::Override { set: set.to_string(), field: String::new(), message, allowed: "path=value".into() };
        let (path, raw) = set.split_once('=').ok_or_else(|| bad("expected path=value, e.g. manoeuvre.speed_kmh=60".into()))?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(str::is_empty) {
            return Err(bad(format!("the path `{path}` is not a dotted key such as quarter_car.m_b")));
        }
        let raw = raw.trim();
        let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(raw.to_string()));
        Ok(Self::new(path, value))
    }

    /// The parameter path.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The value.
    pub fn value(&self) -> &toml::Value {
        &self.value
    }

    fn error(&self, message: impl Into<String>, allowed: impl Into<String>) -> Error {
        Error::Override { set: self.to_string(), field: self.path.clone(), message: message.into(), allowed: allowed.into() }
    }
}

/// `path=value`, the value as a TOML literal: the form `--set` accepts, and the form recorded in
/// sweep records.
impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.path, self.value)
    }
}

/// The entries of a table (whose order is alphabetical) with every `kind` key first: a key that
/// belongs to a kind (`manoeuvre.duration_s` to `manoeuvre.kind = "cruise"`) is applied after
/// the kind it needs, as `--set` applies them in the order given.
pub fn kinds_first<'a>(entries: impl Iterator<Item = (&'a String, &'a toml::Value)>) -> Vec<(&'a String, &'a toml::Value)> {
    let is_kind = |k: &str| k == "kind" || k.ends_with(".kind");
    let (mut kinds, rest): (Vec<_>, Vec<_>) = entries.partition(|(k, _)| is_kind(k));
    kinds.extend(rest);
    kinds
}

/// The overrides of a `[set]` table (a sweep's, an optimisation's), every `kind` first
/// ([`kinds_first`]).
pub fn of_table(set: &toml::Table) -> Vec<Override> {
    kinds_first(set.iter()).into_iter().map(|(k, v)| Override::new(k.clone(), v.clone())).collect()
}

/// Applies `ov` to a scenario's value tree `table`; `defaults` is the default scenario's tree
/// (for the kind of a section the table does not spell out).
pub fn apply(table: &mut toml::Table, ov: &Override, defaults: &toml::Value) -> Result<()> {
    if let toml::Value::Table(sub) = &ov.value
        && param(&ov.path).is_none()
    {
        // A table value sets each of its keys, its `kind` first (the keys of a kind need it).
        for (key, value) in kinds_first(sub.iter()) {
            apply(table, &Override::new(format!("{}.{key}", ov.path), value.clone()), defaults)?;
        }
        return Ok(());
    }
    let (section, key) = ov.path.rsplit_once('.').map_or(("", ov.path.as_str()), |(s, k)| (s, k));
    let info = param(&ov.path).ok_or_else(|| {
        let paths: Vec<&str> = PARAMS.iter().map(|p| p.path).collect();
        ov.error(
            format!("unknown parameter `{}`{} (`iwmsim params` lists them all)", ov.path, suggestion(&ov.path, &paths)),
            section_keys(section),
        )
    })?;
    if info.variant.is_some() {
        let kind = current_kind(table, defaults, section);
        if !info.of_kind(kind.as_deref()) {
            let kinds = info.kinds_text();
            return Err(ov.error(
                format!(
                    "`{}` applies only when {section}.kind = {kinds} ({}); set {section}.kind first",
                    ov.path,
                    kind.map_or("here it is not set, so the default".to_string(), |k| format!("here it is \"{k}\""))
                ),
                format!("{section}.kind = {kinds}"),
            ));
        }
    }
    check_value(ov, info)?;
    let keys: Vec<&str> = ov.path.split('.').collect();
    let mut default_node = Some(defaults);
    let mut node = table;
    for k in &keys[..keys.len() - 1] {
        default_node = default_node.and_then(|d| d.get(k));
        let entry = node.entry(k.to_string()).or_insert_with(|| {
            // A table an override creates takes the default's kind.
            let mut t = toml::Table::new();
            if let Some(kind) = default_node.and_then(|d| d.get("kind")) {
                t.insert("kind".into(), kind.clone());
            }
            toml::Value::Table(t)
        });
        node = entry.as_table_mut().ok_or_else(|| ov.error(format!("`{k}` is a value, not a table"), ""))?;
    }
    if key == "kind" && node.get("kind") != Some(&ov.value) {
        // Switching a kind: every key of the old kind goes, the new kind's defaults apply (the
        // keys every kind has stay).
        node.retain(|k, _| param(&format!("{section}.{k}")).is_none_or(|p| p.variant.is_none()));
    }
    node.insert(key.to_string(), ov.value.clone());
    Ok(())
}

/// The `kind` of the tagged section at `section`: as the table has it, else the default's.
fn current_kind(table: &toml::Table, defaults: &toml::Value, section: &str) -> Option<String> {
    let kind = |node: &toml::Value| node.get("kind").and_then(|k| k.as_str()).map(str::to_string);
    let mut keys = section.split('.');
    let here = keys.next().and_then(|first| table.get(first)).and_then(|v| keys.try_fold(v, |n, k| n.get(k)));
    match here.and_then(kind) {
        Some(k) => Some(k),
        None => section.split('.').try_fold(defaults, |n, k| n.get(k)).and_then(kind),
    }
}

/// Checks the type and the range of the value against the metadata.
fn check_value(ov: &Override, info: &ParamInfo) -> Result<()> {
    check_leaf(info, &ov.value).map_err(|message| ov.error(message, info.allowed.describe(info.unit)))
}

/// Checks a value's type and range against its metadata; the error says what is allowed.
pub(crate) fn check_leaf(info: &ParamInfo, v: &toml::Value) -> std::result::Result<(), String> {
    let expected = info.allowed.describe(info.unit);
    let type_error = || format!("expected {expected}, got {}", type_name(v));
    let number = |x: &toml::Value| match x {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    match info.allowed {
        Allowed::Range(..) | Allowed::Positive | Allowed::Rule(_) => {
            let values: Vec<f64> = match v {
                // An array parameter (the phase structure angles): each element.
                toml::Value::Array(a) => a.iter().map(number).collect::<Option<_>>().ok_or_else(type_error)?,
                other => vec![number(other).ok_or_else(type_error)?],
            };
            for x in values {
                info.check(x).map_err(|e| core_message(&e))?;
            }
            Ok(())
        }
        Allowed::Integer(lo, hi) => match v {
            toml::Value::Integer(i) if *i >= 0 && (*i as u64) >= lo && (*i as u64) <= hi => Ok(()),
            _ => Err(type_error()),
        },
        Allowed::Choice(names) => match v {
            toml::Value::String(s) if names.contains(&s.as_str()) => Ok(()),
            toml::Value::String(s) => Err(format!("expected {expected}, got \"{s}\"{}", suggestion(s, names))),
            _ => Err(type_error()),
        },
        Allowed::Flag => match v {
            toml::Value::Boolean(_) => Ok(()),
            _ => Err(type_error()),
        },
        Allowed::Text => match v {
            toml::Value::String(_) => Ok(()),
            _ => Err(type_error()),
        },
        Allowed::Numbers(_) => match v {
            toml::Value::Array(_) => Ok(()),
            _ => Err(type_error()),
        },
    }
}

/// Checks every key of a scenario's value tree against the parameter metadata: an unknown key,
/// a key of another `kind` than its section's, or a value of the wrong type or range is an
/// error naming the key (as a dotted path) and what is allowed. A tagged section without a
/// `kind` is given the default scenario's first.
/// A key's error: the key, what is wrong, and what is allowed alone.
pub(crate) type KeyError = (String, String, String);

pub(crate) fn check_tree(table: &mut toml::Table, defaults: &toml::Value) -> std::result::Result<(), KeyError> {
    add_default_kinds(table, defaults);
    walk(table, "")
}

/// The tagged sections (`manoeuvre`, `road.profile`, …): the sections of every `*.kind` key.
fn tagged_sections() -> impl Iterator<Item = &'static str> {
    PARAMS.iter().filter_map(|p| p.path.strip_suffix(".kind"))
}

fn add_default_kinds(table: &mut toml::Table, defaults: &toml::Value) {
    for section in tagged_sections() {
        let keys: Vec<&str> = section.split('.').collect();
        let Some(node) = section_mut(table, &keys) else { continue };
        if !node.contains_key("kind")
            && let Some(kind) = keys.iter().try_fold(defaults, |d, k| d.get(*k)).and_then(|d| d.get("kind"))
        {
            node.insert("kind".into(), kind.clone());
        }
    }
}

/// The table at `keys` inside `table`, if every level is a table.
fn section_mut<'a>(table: &'a mut toml::Table, keys: &[&str]) -> Option<&'a mut toml::Table> {
    match keys.split_first() {
        None => Some(table),
        Some((first, rest)) => section_mut(table.get_mut(*first)?.as_table_mut()?, rest),
    }
}

/// The keys of `section` (its parameters' paths, of every kind), as a list to choose from.
fn section_keys(section: &str) -> String {
    let keys: Vec<&str> = PARAMS.iter().map(|p| p.path).filter(|p| p.rsplit_once('.').map_or("", |(s, _)| s) == section).collect();
    keys.join(", ")
}

fn walk(table: &toml::Table, prefix: &str) -> std::result::Result<(), KeyError> {
    let kind = table.get("kind").and_then(|k| k.as_str());
    for (key, value) in table {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match param(&path) {
            Some(info) => {
                if !info.of_kind(kind) {
                    let kinds = info.kinds_text();
                    return Err((
                        path.clone(),
                        format!(
                            "is a key of {prefix}.kind = {kinds}, not of {}",
                            kind.map_or("the default (no kind set)".to_string(), |k| format!("\"{k}\""))
                        ),
                        format!("{prefix}.kind = {kinds}"),
                    ));
                }
                check_leaf(info, value).map_err(|m| (path.clone(), m, info.allowed.describe(info.unit)))?;
            }
            None => match value {
                toml::Value::Table(sub) if iwmsim_core::is_section(&path) => walk(sub, &path)?,
                _ => {
                    // Suggest among the keys of the same section (of any kind).
                    let siblings: Vec<&str> = PARAMS
                        .iter()
                        .filter_map(|p| p.path.strip_prefix(&format!("{prefix}.")).or(if prefix.is_empty() { Some(p.path) } else { None }))
                        .map(|rest| rest.split('.').next().unwrap_or(rest))
                        .collect();
                    return Err((path.clone(), format!("is not a parameter{}", suggestion(key, &siblings)), section_keys(prefix)));
                }
            },
        }
    }
    Ok(())
}

/// The core error's "= value unit: expected …" part, for an override message.
fn core_message(e: &iwmsim_core::Error) -> String {
    match e {
        iwmsim_core::Error::InvalidParameter { value, unit, expected, .. } => {
            let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
            format!("{value}{unit} is out of range: expected {expected}")
        }
        other => other.to_string(),
    }
}

fn type_name(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("the text \"{s}\""),
        toml::Value::Integer(i) => format!("the integer {i}"),
        toml::Value::Float(f) => format!("the number {f}"),
        toml::Value::Boolean(b) => format!("the flag {b}"),
        toml::Value::Datetime(d) => format!("the date {d}"),
        toml::Value::Array(_) => "an array".into(),
        toml::Value::Table(_) => "a table".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn defaults() -> toml::Value {
        toml::Value::try_from(iwmsim_core::Scenario::default()).unwrap()
    }

    fn apply_all(sets: &[&str]) -> Result<toml::Table> {
        let mut t = toml::Table::new();
        let d = defaults();
        for s in sets {
            apply(&mut t, &Override::parse(s)?, &d)?;
        }
        Ok(t)
    }

    #[test]
    fn parse_and_display_round_trip() {
        let o = Override::parse("manoeuvre.speed_kmh=60.5").unwrap();
        assert_eq!((o.path(), o.value()), ("manoeuvre.speed_kmh", &toml::Value::Float(60.5)));
        assert_eq!(o.to_string(), "manoeuvre.speed_kmh=60.5");
        assert_eq!(Override::parse("road.surface=snow").unwrap().value(), &toml::Value::String("snow".into()));
        assert!(Override::parse("manoeuvre.speed_kmh").is_err());
    }

    #[test]
    fn unknown_paths_wrong_types_and_ranges_name_the_override() {
        let e = apply_all(&["quarter_car.m_bb=300"]).unwrap_err().to_string();
        assert!(e.contains("--set `quarter_car.m_bb=300`") && e.contains("did you mean `quarter_car.m_b`"), "{e}");
        let e = apply_all(&["manoeuvre.speed_kmh=\"fast\""]).unwrap_err().to_string();
        assert!(e.contains("expected a finite number in [1, 300] km/h") && e.contains("\"fast\""), "{e}");
        let e = apply_all(&["motor.eccentricity.static_x=40"]).unwrap_err().to_string();
        assert!(e.contains("fraction of the air gap") && e.contains("[-0.95, 0.95]"), "{e}");
        let e = apply_all(&["road.surface=snoww"]).unwrap_err().to_string();
        assert!(e.contains("did you mean `snow`"), "{e}");
    }

    #[test]
    fn switching_a_kind_takes_its_defaults_and_variant_keys_need_their_kind() {
        let t = apply_all(&["road.profile.kind=bump", "road.profile.height=0.1"]).unwrap();
        let profile = t["road"]["profile"].as_table().unwrap();
        assert_eq!(profile.len(), 2, "{profile:?}");
        let e = apply_all(&["road.profile.height=0.1"]).unwrap_err();
        assert_eq!(e.field(), Some("road.profile.height"));
        assert!(e.to_string().contains("applies only when road.profile.kind = \"bump\""), "{e}");
        let e = apply_all(&["brake.controller.kind=none", "brake.controller.kp=5"]).unwrap_err().to_string();
        assert!(e.contains("applies only when brake.controller.kind = \"abs_pid\""), "{e}");
    }

    /// Every declared parameter is a real path of the scenario (of its kind): setting it to a
    /// valid value is accepted by the override check and by the scenario's own deserialisation,
    /// which refuses unknown keys.
    #[test]
    fn every_declared_parameter_is_a_real_path() {
        let d = defaults();
        for p in PARAMS {
            let mut t = toml::Table::new();
            if let Some(kind) = p.variant.and_then(|v| v.split('|').next()) {
                let section = p.path.rsplit_once('.').unwrap().0;
                apply(&mut t, &Override::new(format!("{section}.kind"), kind), &d).unwrap();
            }
            let value: toml::Value = match p.allowed {
                Allowed::Range(lo, hi) if p.path.ends_with("phase_structure_deg") => vec![toml::Value::Float(0.5 * (lo + hi)); 4].into(),
                Allowed::Range(lo, hi) => (0.5 * (lo + hi)).into(),
                Allowed::Positive | Allowed::Rule(_) => 0.5.into(),
                Allowed::Integer(lo, _) => (lo.max(1) as i64).into(),
                Allowed::Choice(names) => names[0].into(),
                Allowed::Flag => true.into(),
                Allowed::Text => "x".into(),
                Allowed::Numbers(_) => vec![toml::Value::Float(0.1)].into(),
            };
            apply(&mut t, &Override::new(p.path, value), &d).unwrap_or_else(|e| panic!("{}: {e}", p.path));
            if let Err(e) = toml::Value::Table(t).try_into::<iwmsim_core::Scenario>() {
                let e = e.to_string();
                // A kind switched in alone may miss its other required keys; never an unknown one.
                assert!(!e.contains("unknown field"), "{}: {e}", p.path);
            }
        }
    }

    #[test]
    fn a_table_value_sets_each_key() {
        let t = apply_all(&["road.friction={c1 = 1.2, c2 = 25.0, c3 = 0.5}"]).unwrap();
        assert_eq!(t["road"]["friction"]["c2"].as_float(), Some(25.0));
    }
}
