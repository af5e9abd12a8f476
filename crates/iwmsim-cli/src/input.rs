//! Reading scenarios: a file, an embedded preset or the embedded default; `--set path=value`
//! overrides; unknown keys reported with a suggestion.

use anyhow::{Context, Result, anyhow, bail};
use iwmsim_core::Scenario;

/// An embedded scenario preset: name, file name, TOML text.
pub struct Preset {
    pub name: &'static str,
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
];

/// Where a scenario comes from.
pub enum Source<'a> {
    File(&'a std::path::Path),
    Preset(&'a str),
    Default,
}

/// Loads, overrides and deserialises a scenario (not yet validated).
pub fn load(source: Source<'_>, sets: &[String]) -> Result<Scenario> {
    let (text, origin) = match source {
        Source::File(path) => (
            std::fs::read_to_string(path).with_context(|| format!("cannot read scenario file {}", path.display()))?,
            path.display().to_string(),
        ),
        Source::Preset(name) => {
            let p = PRESETS.iter().find(|p| p.name == name).ok_or_else(|| {
                let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
                anyhow!("unknown preset `{name}`: expected one of {}{}", names.join(", "), suggestion(name, &names))
            })?;
            (p.text.to_string(), format!("preset {}", p.name))
        }
        Source::Default => (PRESETS[0].text.to_string(), "the embedded default scenario".to_string()),
    };
    parse(&text, sets).with_context(|| format!("invalid scenario ({origin})"))
}

/// Parses TOML text, applies the overrides and deserialises.
pub fn parse(text: &str, sets: &[String]) -> Result<Scenario> {
    let text = if sets.is_empty() {
        text.to_string()
    } else {
        let mut table: toml::Table = toml::from_str(text).map_err(|e| anyhow!("{}", explain(&e.to_string())))?;
        let defaults = toml::Value::try_from(Scenario::default())?;
        for set in sets {
            apply_set(&mut table, set, &defaults)?;
        }
        toml::to_string(&table)?
    };
    toml::from_str::<Scenario>(&text).map_err(|e| anyhow!("{}", explain(&e.to_string())))
}

/// Applies one `path=value` override to a TOML table; `defaults` is the default scenario.
fn apply_set(table: &mut toml::Table, set: &str, defaults: &toml::Value) -> Result<()> {
    let (path, raw) = set.split_once('=').ok_or_else(|| anyhow!("--set `{set}`: expected path=value, e.g. manoeuvre.speed_kmh=60"))?;
    let path = path.trim();
    if path.is_empty() || path.split('.').any(str::is_empty) {
        bail!("--set `{set}`: the path `{path}` is not a dotted key such as quarter_car.m_b");
    }
    let raw = raw.trim();
    // A TOML literal (number, boolean, quoted string, inline table) or else a bare string.
    let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    let keys: Vec<&str> = path.split('.').collect();
    // A table that --set creates gets the default's `kind` tag, so `--set manoeuvre.speed_kmh=60`
    // works on a file without a [manoeuvre] table.
    let mut default_node = Some(defaults);
    let mut node = table;
    for key in &keys[..keys.len() - 1] {
        default_node = default_node.and_then(|d| d.get(key));
        let entry = node.entry(key.to_string()).or_insert_with(|| {
            let mut t = toml::Table::new();
            if let Some(kind) = default_node.and_then(|d| d.get("kind")) {
                t.insert("kind".into(), kind.clone());
            }
            toml::Value::Table(t)
        });
        node = entry.as_table_mut().ok_or_else(|| anyhow!("--set `{set}`: `{key}` is a value, not a table"))?;
    }
    node.insert(keys[keys.len() - 1].to_string(), value);
    Ok(())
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
    let best = candidates.iter().map(|c| (levenshtein(word, c), *c)).min_by_key(|(d, _)| *d);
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
    }

    #[test]
    fn set_overrides_nested_values_and_creates_tables() {
        let s = parse("", &["manoeuvre.speed_kmh=60".into(), "road.surface=snow".into()]).unwrap();
        assert_eq!(s.manoeuvre.speed_kmh(), 60.0);
        assert_eq!(s.road.surface, "snow");
    }

    #[test]
    fn set_without_equals_is_an_error() {
        let e = parse("", &["manoeuvre.speed_kmh".into()]).unwrap_err().to_string();
        assert!(e.contains("expected path=value"), "{e}");
    }
}
