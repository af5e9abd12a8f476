//! Every error of a scenario at once, for `iwmsim check`: where loading stops at the first
//! error, this goes on past each one to find the next.
//!
//! A syntax error of the TOML, a file that cannot be read and a value tree that does not
//! deserialise end the search (nothing after them can be read reliably). An override that
//! cannot be applied is left out; a key that is unknown, of another kind or out of range is
//! removed; a value that fails validation is removed, so that its default applies. Each later
//! error is therefore found with the earlier fields at their defaults, and a field is reported
//! once.

use iwmsim_core::{ResolvedScenario, Scenario};

use crate::error::Error;
use crate::overrides::{Override, apply, check_tree};
use crate::scenario_file::Source;

/// At most this many validation rounds (each removes one field).
const MAX_ROUNDS: usize = 64;

/// The resolved scenario of `source` with `overrides`, or every error, in the order found (at
/// least one).
pub fn check_all(source: &Source, overrides: &[Override]) -> Result<ResolvedScenario, Vec<Error>> {
    // The first error as loading reports it (with the line of a syntax error and the
    // suggestions of an unknown name).
    let first = match crate::scenario_file::resolve(source, overrides) {
        Ok(resolved) => return Ok(resolved),
        Err(e) => e,
    };
    let origin = source.origin();
    let Ok(text) = source.text() else { return Err(vec![first]) };
    let Ok(mut table) = toml::from_str::<toml::Table>(&text) else { return Err(vec![first]) };
    let Ok(defaults) = toml::Value::try_from(Scenario::default()) else { return Err(vec![first]) };
    let mut errors = Vec::new();
    for ov in overrides {
        if let Err(e) = apply(&mut table, ov, &defaults) {
            errors.push(e);
        }
    }
    if let Err(e) = crate::torque_map::inline(&mut table, &source.base_dir(), &defaults) {
        errors.push(e);
        return Err(errors);
    }
    // Loading failed, so the search finds at least one error; should it not, the first stands.
    let errors = find(&mut table, &defaults, &origin, errors);
    Err(if errors.is_empty() { vec![first] } else { errors })
}

/// The key and validation errors of `table` after the overrides' `errors`.
fn find(table: &mut toml::Table, defaults: &toml::Value, origin: &str, mut errors: Vec<Error>) -> Vec<Error> {
    let parse_error = |message: String| Error::Parse { what: "scenario", origin: origin.to_string(), message };
    // The keys: each error's key removed, until the tree passes (every round removes one).
    while let Err((field, message, allowed)) = check_tree(table, defaults) {
        let removed = remove(table, &field);
        errors.push(Error::Key { origin: origin.to_string(), field, message, allowed });
        if !removed {
            return errors;
        }
    }
    // The validation: each invalid field removed so that its default applies.
    let mut seen: Vec<String> = Vec::new();
    for _ in 0..MAX_ROUNDS {
        let scenario: Scenario = match toml::Value::Table(table.clone()).try_into() {
            Ok(s) => s,
            Err(_) if errors.is_empty() => return errors,
            Err(e) => {
                errors.push(parse_error(e.to_string().trim_end().to_string()));
                return errors;
            }
        };
        let Err(error) = scenario.resolve() else { return errors };
        let field = match &error {
            iwmsim_core::Error::InvalidParameter { name, .. } => Some(name.clone()),
            _ => None,
        };
        errors.push(Error::Scenario { origin: origin.to_string(), error });
        match field {
            Some(f) if !seen.contains(&f) && remove(table, &f) => seen.push(f),
            _ => return errors,
        }
    }
    errors
}

/// Removes the leaf at the dotted `path` from `table`; whether there was one.
fn remove(table: &mut toml::Table, path: &str) -> bool {
    let keys: Vec<&str> = path.split('.').collect();
    let Some((last, parents)) = keys.split_last() else { return false };
    let mut node = table;
    for k in parents {
        match node.get_mut(*k).and_then(|v| v.as_table_mut()) {
            Some(t) => node = t,
            None => return false,
        }
    }
    node.remove(*last).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn errors(text: &str, sets: &[&str]) -> Vec<String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.toml");
        std::fs::write(&path, text).unwrap();
        let ovs: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        check_all(&Source::File(path), &ovs).err().unwrap_or_default().iter().map(|e| e.field().unwrap_or("").to_string()).collect()
    }

    /// Three errors of three kinds (an unknown key, a key out of range, a value that fails
    /// validation against another) and a bad override are all reported, each once; loading
    /// reports only the first.
    #[test]
    fn every_error_is_reported_once() {
        let text =
            "[quarter_car]\nm_bb = 3.0\nm_b = -5.0\n[manoeuvre]\nkind = \"acceleration\"\nspeed_kmh = 50.0\ntarget_speed_kmh = 30.0\n";
        let found = errors(text, &["road.surface=mud"]);
        let mut keys = found[..3].to_vec();
        keys.sort();
        assert_eq!(keys, ["quarter_car.m_b", "quarter_car.m_bb", "road.surface"], "{found:?}");
        assert_eq!(found[3..], ["manoeuvre.target_speed_kmh"], "{found:?}");
        assert!(errors("[quarter_car]\nm_b = 300.0\n", &[]).is_empty());
    }

    /// A syntax error ends the search with that error alone.
    #[test]
    fn a_syntax_error_is_the_only_error() {
        assert_eq!(errors("[quarter_car\nm_b = -5.0\n", &[]).len(), 1);
    }
}
