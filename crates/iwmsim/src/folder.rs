//! One overwrite policy for every folder iwmsim writes.
//!
//! Each command marks its folder with one file that says what wrote it and from which inputs:
//! a run's `summary.json` (its resolved scenario), a sweep's `sweep.json`, an optimisation's
//! `optimization.json` (its problem's key) and, for `paper`, `srm-map`, `stability`, `modes`
//! and `frf`, `manifest.json` (the command and its inputs: the resolved scenario and the
//! command's own settings). Before a command writes, [`claim`] applies one rule:
//!
//! - a folder of another kind of command is refused (their files would mix), `--force` or not;
//! - a folder of the same command from other inputs is refused unless `force`: its results
//!   would be replaced by results of something else. The refusal names what differs;
//! - the same command from the same inputs replaces its own results (a re-run);
//! - a missing or empty folder, or one without a mark, is written.

use std::path::{Path, PathBuf};

use iwmsim_core::ResolvedScenario;
use serde_json::{Value, json};

use crate::error::{Error, IoContext, Result};
use crate::write::write_atomic;

/// The file that marks the folder of `paper`, `srm-map`, `stability`, `modes` and `frf`.
pub const MANIFEST: &str = "manifest.json";

/// A kind of study folder: the file that marks it and how it is named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Kind {
    file: &'static str,
    what: &'static str,
}

/// A run's folder (its inputs: the resolved scenario in `summary.json`, at `/scenario`).
pub const RUN: Kind = Kind { file: "summary.json", what: "a run" };
/// A sweep's folder.
pub const SWEEP: Kind = Kind { file: "sweep.json", what: "a sweep" };
/// An optimisation's folder.
pub const OPTIMIZATION: Kind = Kind { file: "optimization.json", what: "an optimisation" };

const MARKED: [Kind; 3] = [RUN, SWEEP, OPTIMIZATION];

/// The command that wrote a folder with a [`MANIFEST`], if any.
fn manifest_command(dir: &Path) -> Option<(String, Value)> {
    let text = std::fs::read_to_string(dir.join(MANIFEST)).ok()?;
    let v: Value = serde_json::from_str(&text).ok()?;
    Some((v.get("command")?.as_str()?.to_string(), v))
}

/// What is about to write a folder: a study marked by its own file, or a command with a
/// [`MANIFEST`].
#[derive(Clone, Copy)]
enum Writer<'a> {
    Study(Kind),
    Command(&'a str),
}

/// Refuses `dir` for `writer` if another kind of command wrote it.
fn refuse_another(dir: &Path, writer: Writer<'_>) -> Result<()> {
    let (kind, command, this) = match writer {
        Writer::Study(k) => (Some(k), None, k.what.to_string()),
        Writer::Command(c) => (None, Some(c), format!("`iwmsim {c}`")),
    };
    for other in MARKED {
        if Some(other) != kind && dir.join(other.file).is_file() {
            return Err(Error::Input(format!(
                "{} holds {} ({}), not {this}: give {this} a folder of its own (another --out)",
                dir.display(),
                other.what,
                other.file
            )));
        }
    }
    if let Some((other, _)) = manifest_command(dir)
        && Some(other.as_str()) != command
    {
        return Err(Error::Input(format!(
            "{} holds the output of `iwmsim {other}` ({MANIFEST}), not {this}: give {this} a folder of its own (another --out)",
            dir.display()
        )));
    }
    Ok(())
}

/// Refuses `dir` for a study of `kind` if another kind of command wrote it (the first rule of
/// the module docs; a sweep and an optimisation resume, so they keep their own test of inputs).
pub(crate) fn refuse_another_kind(dir: &Path, kind: Kind) -> Result<()> {
    refuse_another(dir, Writer::Study(kind))
}

/// Up to three leaves where `old` and `new` differ, as `path: old → new`.
fn differences(old: &Value, new: &Value) -> Vec<String> {
    fn walk(path: &str, old: Option<&Value>, new: Option<&Value>, out: &mut Vec<String>) {
        if out.len() >= 3 || old == new {
            return;
        }
        match (old, new) {
            (Some(Value::Object(a)), Some(Value::Object(b))) => {
                let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                    walk(&p, a.get(k), b.get(k), out);
                }
            }
            _ => {
                let show = |v: Option<&Value>| v.map_or("(none)".to_string(), |v| v.to_string());
                out.push(format!("{}: {} there, {} here", if path.is_empty() { "inputs" } else { path }, show(old), show(new)));
            }
        }
    }
    let mut out = Vec::new();
    walk("", Some(old), Some(new), &mut out);
    out
}

/// The refusal of a folder that holds `what` from other inputs.
fn other_inputs(dir: &Path, what: &str, old: Option<&Value>, new: &Value) -> Error {
    let diff = old.map(|o| differences(o, new)).unwrap_or_default();
    let detail = if diff.is_empty() { String::new() } else { format!(" ({})", diff.join("; ")) };
    Error::Input(format!("{} holds {what} from other inputs{detail}: give another --out, or --force to replace them", dir.display()))
}

/// The policy (module docs) for a run of `inputs` (its resolved scenario) into `dir`.
pub(crate) fn check_run(dir: &Path, inputs: &Value, force: bool) -> Result<()> {
    refuse_another_kind(dir, RUN)?;
    let Ok(text) = std::fs::read_to_string(dir.join(RUN.file)) else { return Ok(()) };
    let Ok(old) = serde_json::from_str::<Value>(&text) else { return Ok(()) };
    let old = old.get("scenario");
    if force || old == Some(inputs) {
        return Ok(());
    }
    Err(other_inputs(dir, "the results of a run", old, inputs))
}

/// The default folder of `iwmsim <command>` given `inputs`: `out/<command>` for the command's
/// defaults (`default_inputs`: the embedded default scenario and the command's default
/// settings), `out/<command>-<hash>` for any other inputs. As for `run`, a varied analysis never
/// lands by default on the folder of another, and a re-run lands on its own.
pub fn default_dir(command: &str, inputs: &Value, default_inputs: &Value) -> PathBuf {
    if inputs == default_inputs {
        Path::new("out").join(command)
    } else {
        Path::new("out").join(format!("{command}-{}", &crate::sweep::fnv1a(&inputs.to_string())[..8]))
    }
}

/// The embedded default scenario, resolved (the scenario of every command's default folder).
pub(crate) fn default_scenario() -> Result<ResolvedScenario> {
    crate::scenario_file::resolve(&crate::scenario_file::Source::Default, &[])
}

/// The policy (module docs) for `iwmsim <command>` with `inputs` into `dir`, without writing:
/// a command that computes before it writes refuses a folder before its work.
pub fn check(dir: &Path, command: &str, inputs: &Value, force: bool) -> Result<()> {
    refuse_another(dir, Writer::Command(command))?;
    if let Some((_, old)) = manifest_command(dir) {
        let old = old.get("inputs");
        if !force && old != Some(inputs) {
            return Err(other_inputs(dir, &format!("the output of `iwmsim {command}`"), old, inputs));
        }
    }
    Ok(())
}

/// [`check`], then the folder is created and its [`MANIFEST`] names this command and these
/// inputs, so a command that stops half-way leaves a folder that says what it holds.
pub fn claim(dir: &Path, command: &str, inputs: &Value, force: bool) -> Result<()> {
    check(dir, command, inputs, force)?;
    std::fs::create_dir_all(dir).io("create the output folder", dir)?;
    crate::write::remove_stale_files(dir);
    let manifest = json!({ "command": command, "iwmsim_version": env!("CARGO_PKG_VERSION"), "inputs": inputs });
    write_atomic(&dir.join(MANIFEST), (serde_json::to_string_pretty(&manifest).unwrap_or_default() + "\n").as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(r: Result<()>) -> String {
        r.expect_err("refused").to_string()
    }

    /// The rule of the module docs, case by case.
    #[test]
    fn one_command_replaces_only_its_own_results_from_the_same_inputs() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("modes");
        let a = json!({"speed_kmh": 60.0, "scenario": {"name": "x"}});
        let b = json!({"speed_kmh": 50.0, "scenario": {"name": "x"}});
        claim(&out, "modes", &a, false).unwrap();
        claim(&out, "modes", &a, false).unwrap(); // a re-run
        let refused = message(claim(&out, "modes", &b, false));
        assert!(refused.contains("from other inputs (speed_kmh: 60.0 there, 50.0 here)"), "{refused}");
        assert!(refused.contains("--force"), "{refused}");
        claim(&out, "modes", &b, true).unwrap();
        let manifest: Value = serde_json::from_str(&std::fs::read_to_string(out.join(MANIFEST)).unwrap()).unwrap();
        assert_eq!(manifest["inputs"], b, "the folder now says what it holds");
        // Another command is refused, --force or not.
        let refused = message(claim(&out, "frf", &b, true));
        assert!(refused.contains("holds the output of `iwmsim modes`"), "{refused}");
        // A run's folder refuses an analysis and the other way round.
        let run = dir.path().join("run");
        std::fs::create_dir_all(&run).unwrap();
        std::fs::write(run.join("summary.json"), r#"{"scenario": {"name": "y"}}"#).unwrap();
        assert!(message(claim(&run, "stability", &a, true)).contains("holds a run (summary.json)"));
        assert!(message(check_run(&out, &a, true)).contains("holds the output of `iwmsim modes`"));
        check_run(&run, &json!({"name": "y"}), false).unwrap();
        let refused = message(check_run(&run, &json!({"name": "z"}), false));
        assert!(refused.contains("(name: \"y\" there, \"z\" here)"), "{refused}");
        check_run(&run, &json!({"name": "z"}), true).unwrap();
    }

    /// The differences name at most three leaves, in key order.
    #[test]
    fn differences_name_the_leaves() {
        let old = json!({"a": {"b": 1, "c": 2}, "d": [1, 2], "e": 5, "f": 6});
        let new = json!({"a": {"b": 1, "c": 3}, "d": [1, 3], "g": 7, "f": 0});
        assert_eq!(differences(&old, &new), ["a.c: 2 there, 3 here", "d: [1,2] there, [1,3] here", "e: 5 there, (none) here"]);
    }
}
