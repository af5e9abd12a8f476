//! Scenario files: the embedded presets; reading a scenario from a file, a preset, TOML text
//! or the embedded default, with typed [`Override`]s applied; unknown keys reported with a
//! suggestion; and writing a scenario back as TOML.

use std::path::{Path, PathBuf};

use iwmsim_core::{ResolvedScenario, Scenario};

use crate::error::{Error, IoContext, Result};
use crate::overrides::{Override, apply, check_tree};

/// An embedded scenario preset: name and TOML text.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// The name `--preset` takes.
    pub name: &'static str,
    /// The scenario file.
    pub text: &'static str,
}

/// The scenario files shipped in `scenarios/`, embedded so they work on any machine.
pub const PRESETS: &[Preset] = &[
    Preset { name: "default", text: include_str!("../../../scenarios/default.toml") },
    Preset { name: "fig7-cobblestone-40kmh", text: include_str!("../../../scenarios/fig7-cobblestone-40kmh.toml") },
    Preset { name: "dvas-asphalt-60kmh", text: include_str!("../../../scenarios/dvas-asphalt-60kmh.toml") },
    Preset { name: "cruise-iso-c-60kmh", text: include_str!("../../../scenarios/cruise-iso-c-60kmh.toml") },
    Preset { name: "locked-wheel-asphalt-80kmh", text: include_str!("../../../scenarios/locked-wheel-asphalt-80kmh.toml") },
    Preset { name: "bump-dvas-cruise", text: include_str!("../../../scenarios/bump-dvas-cruise.toml") },
    Preset { name: "paper-equations", text: include_str!("../../../scenarios/paper-equations.toml") },
    Preset { name: "srm-6-4", text: include_str!("../../../scenarios/srm-6-4.toml") },
    Preset { name: "srm-8-6", text: include_str!("../../../scenarios/srm-8-6.toml") },
    Preset { name: "srm-10-8", text: include_str!("../../../scenarios/srm-10-8.toml") },
    Preset { name: "srm-12-8", text: include_str!("../../../scenarios/srm-12-8.toml") },
    Preset { name: "traction-8-6", text: include_str!("../../../scenarios/traction-8-6.toml") },
    Preset { name: "map-default", text: include_str!("../../../scenarios/map-default.toml") },
    Preset { name: "mf-dry-asphalt", text: include_str!("../../../scenarios/mf-dry-asphalt.toml") },
    Preset { name: "mf-wet-asphalt", text: include_str!("../../../scenarios/mf-wet-asphalt.toml") },
];

/// Where a scenario comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A scenario file.
    File(PathBuf),
    /// An embedded preset by name.
    Preset(String),
    /// TOML text.
    Text(String),
    /// The embedded default scenario.
    Default,
}

impl Source {
    /// The folder a file the scenario names (`motor.map.file`) is read relative to: the
    /// scenario file's, or the working folder for a preset or text.
    pub fn base_dir(&self) -> PathBuf {
        match self {
            Source::File(path) => path.parent().unwrap_or(Path::new("")).to_path_buf(),
            _ => PathBuf::new(),
        }
    }

    /// Where it came from, in words (for messages).
    pub fn origin(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::Preset(n) => format!("preset {n}"),
            Source::Text(_) => "scenario text".into(),
            Source::Default => "the embedded default scenario".into(),
        }
    }

    /// The TOML text.
    pub fn text(&self) -> Result<String> {
        match self {
            Source::File(path) => std::fs::read_to_string(path).io("read scenario file", path),
            Source::Preset(name) => preset(name).map(|p| p.text.to_string()),
            Source::Text(t) => Ok(t.clone()),
            Source::Default => Ok(PRESETS[0].text.to_string()),
        }
    }
}

/// The embedded preset `name`.
pub fn preset(name: &str) -> Result<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
        Error::Input(format!("unknown preset `{name}`: expected one of {}{}", names.join(", "), suggestion(name, &names)))
    })
}

/// Loads a scenario and applies the overrides in order (not yet validated). A map file the
/// scenario names (`motor.map.file`) is read relative to the scenario file's folder (the working
/// folder for a preset or text) and its tables put in ([`crate::torque_map::inline`]).
pub fn load(source: &Source, overrides: &[Override]) -> Result<Scenario> {
    let text = source.text()?;
    parse_in(&text, &source.origin(), &source.base_dir(), overrides)
}

/// Loads, overrides and resolves (validates) a scenario.
pub fn resolve(source: &Source, overrides: &[Override]) -> Result<ResolvedScenario> {
    load(source, overrides)?.resolve().map_err(|error| Error::Scenario { origin: source.origin(), error })
}

/// Parses TOML text, applies the overrides to its value tree and deserialises. `origin` names
/// the text in errors; a map file it names is read relative to the working folder.
pub fn parse(text: &str, origin: &str, overrides: &[Override]) -> Result<Scenario> {
    parse_in(text, origin, Path::new(""), overrides)
}

/// [`parse`] with a map file (`motor.map.file`) read relative to `base`.
pub fn parse_in(text: &str, origin: &str, base: &Path, overrides: &[Override]) -> Result<Scenario> {
    let parse_error = |message: String| Error::Parse { what: "scenario", origin: origin.to_string(), message: explain(&message) };
    let mut table: toml::Table = toml::from_str(text).map_err(|e| parse_error(e.to_string()))?;
    let defaults = toml::Value::try_from(Scenario::default()).map_err(|e| parse_error(e.to_string()))?;
    for ov in overrides {
        apply(&mut table, ov, &defaults)?;
    }
    let map_file = crate::torque_map::inline(&mut table, base, &defaults)?;
    let tire_file = crate::tir::inline(&mut table, base)?;
    lay_axles_over(&mut table, &defaults);
    // Every key against the metadata first: the error names the key, its unit and range.
    check_tree(&mut table, &defaults).map_err(|(field, message, allowed)| Error::Key {
        origin: origin.to_string(),
        field,
        message,
        allowed,
    })?;
    if overrides.is_empty() && map_file.is_none() && tire_file.is_none() && !added_kind(text, &table) {
        // Untouched text: serde's own errors point at the line.
        return toml::from_str::<Scenario>(text).map_err(|e| parse_error(e.to_string()));
    }
    toml::Value::Table(table).try_into::<Scenario>().map_err(|e| {
        let sets: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
        parse_error(format!("{} (after the overrides {})", e.to_string().trim_end(), sets.join(", ")))
    })
}

/// Lays each vehicle axle's own sections over the scenario's: `[vehicle.rear.quarter_car]
/// k_s = 2e4` becomes the scenario's `[quarter_car]` (as the text gives it; the defaults fill
/// the rest) with that k_s; a full vehicle's corner's (`[vehicle.rear_left.quarter_car]`) over
/// its axle's, where that gives the section, else over the scenario's. A section whose `kind` the axle changes starts from the axle's keys
/// alone; a section without a kind takes the default's, as the scenario's own sections do.
fn lay_axles_over(table: &mut toml::Table, defaults: &toml::Value) {
    let at = |t: &toml::Table, path: &str| -> Option<toml::Table> {
        let mut node = t;
        for k in path.split('.') {
            node = node.get(k)?.as_table()?;
        }
        Some(node.clone())
    };
    // The axles first, then each corner over its axle's (laid already) or the scenario's.
    for axle in iwmsim_core::AXLES {
        let under = axle.split('_').next().filter(|a| *a != axle);
        for section in iwmsim_core::AXLE_SECTIONS {
            let Some(own) = at(table, &format!("vehicle.{axle}.{section}")) else { continue };
            let base = under.and_then(|a| at(table, &format!("vehicle.{a}.{section}"))).or_else(|| at(table, section)).unwrap_or_default();
            let default = section.split('.').try_fold(defaults, |d, k| d.get(k));
            let merged = lay_over(&base, &own, default);
            // Back into vehicle.<axle>.<section>, whose tables exist (`own` was read there).
            let mut node = &mut *table;
            for k in format!("vehicle.{axle}.{section}").split('.') {
                node = node.get_mut(k).and_then(toml::Value::as_table_mut).expect("read above");
            }
            *node = merged;
        }
    }
}

/// `own`'s keys over `base` (module docs of [`lay_axles_over`]), `default` the default tree there.
fn lay_over(base: &toml::Table, own: &toml::Table, default: Option<&toml::Value>) -> toml::Table {
    let default_kind = default.and_then(|d| d.get("kind"));
    let base_kind = base.get("kind").or(default_kind);
    let mut out = match own.get("kind") {
        Some(kind) if Some(kind) != base_kind => toml::Table::new(),
        _ => base.clone(),
    };
    for (key, value) in own {
        let merged = match (out.get(key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => toml::Value::Table(lay_over(b, o, default.and_then(|d| d.get(key)))),
            (None, toml::Value::Table(o)) => toml::Value::Table(lay_over(&toml::Table::new(), o, default.and_then(|d| d.get(key)))),
            _ => value.clone(),
        };
        out.insert(key.clone(), merged);
    }
    if let Some(kind) = default_kind
        && !out.contains_key("kind")
    {
        out.insert("kind".into(), kind.clone());
    }
    out
}

/// Whether the key check filled in a `kind` the text did not have.
fn added_kind(text: &str, table: &toml::Table) -> bool {
    toml::from_str::<toml::Table>(text).map(|t| &t != table).unwrap_or(true)
}

/// A scenario as a TOML file that [`parse`] reads back to the same scenario.
pub fn to_toml(scenario: &Scenario) -> Result<String> {
    toml::to_string(scenario).map_err(|e| Error::Input(format!("cannot write the scenario as TOML: {e}")))
}

/// Adds a "did you mean" to serde's unknown-field and unknown-variant messages.
fn explain(message: &str) -> String {
    for (marker, kind) in [("unknown field `", "field"), ("unknown variant `", "variant")] {
        if let Some(start) = message.find(marker) {
            let rest = &message[start + marker.len()..];
            let Some(end) = rest.find('`') else { continue };
            let unknown = &rest[..end];
            let expected: Vec<&str> = rest[end..].split('`').skip(2).step_by(2).collect();
            let hint = suggestion(unknown, &expected);
            if !hint.is_empty() {
                return format!("{message}\nhelp: unknown {kind} `{unknown}`{hint}");
            }
        }
    }
    message.to_string()
}

/// ", did you mean `x`?" for the closest candidate, or "".
pub fn suggestion(word: &str, candidates: &[&str]) -> String {
    if word.chars().count() < 3 {
        return String::new();
    }
    // A name the word begins (`manoeuvre.speed` of `manoeuvre.speed_kmh`: the unit left off) is
    // the likeliest meaning, whatever the edit distance; then the nearest by edit distance, ties
    // going to the longer common prefix.
    if let Some(c) = candidates.iter().filter(|c| c.starts_with(word) && c.len() > word.len()).min_by_key(|c| c.len()) {
        return format!(", did you mean `{c}`?");
    }
    let common = |c: &str| word.chars().zip(c.chars()).take_while(|(a, b)| a == b).count();
    let best = candidates
        .iter()
        .map(|c| (levenshtein(word, c), usize::MAX - common(c), *c))
        .min_by_key(|(d, p, _)| (*d, *p))
        .map(|(d, _, c)| (d, c));
    match best {
        Some((d, c)) if d <= (word.len().max(3) / 2) => format!(", did you mean `{c}`?"),
        _ => String::new(),
    }
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levenshtein_distances() {
        assert_eq!(levenshtein("m_bb", "m_b"), 1);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("", "abc"), 3);
    }

    #[test]
    fn suggestion_picks_nearest_and_refuses_far() {
        assert_eq!(suggestion("m_bb", &["m_b", "k_s"]), ", did you mean `m_b`?");
        assert_eq!(suggestion("zzzzzzzz", &["m_b", "k_s"]), "");
        // The unit left off: the name it begins, not the nearest by edits (`kind` was suggested).
        let paths: Vec<&str> = iwmsim_core::PARAMS.iter().map(|p| p.path).collect();
        assert_eq!(suggestion("manoeuvre.speed", &paths), ", did you mean `manoeuvre.speed_kmh`?");
        assert_eq!(suggestion("quarter_car.m_bb", &paths), ", did you mean `quarter_car.m_b`?");
    }

    #[test]
    fn set_overrides_nested_values_and_creates_tables() {
        let sets = [Override::parse("manoeuvre.speed_kmh=60").unwrap(), Override::parse("road.surface=snow").unwrap()];
        let s = parse("", "test", &sets).unwrap();
        assert_eq!(s.manoeuvre.speed_kmh(), 60.0);
        assert_eq!(s.road.surface, "snow");
    }

    #[test]
    fn a_scenario_written_as_toml_reads_back_equal() {
        let r = resolve(&Source::Preset("dvas-asphalt-60kmh".into()), &[]).unwrap();
        let text = to_toml(r.scenario()).unwrap();
        assert_eq!(&parse(&text, "written", &[]).unwrap(), r.scenario());
    }
}
