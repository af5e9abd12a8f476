//! The shape of the code, checked: the core's modules form layers (each uses only the layers
//! below it, so there is no import cycle), and no source file of the workspace grows past 800
//! lines. docs/ARCHITECTURE.md draws the layers and says where new pieces go.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The core's top-level modules, lowest first: a module may use only modules before it. A new
/// module goes into this list where its imports put it.
const LAYERS: [&str; 18] = [
    "units",
    "math",
    "error",
    "tire",
    "params",
    "linalg",
    "simd",
    "integrate",
    "road",
    "control",
    "motor",
    "suspension",
    "plant",
    "metrics",
    "series",
    "scenario",
    "sim",
    "analysis",
];

fn core_src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without its comments and without its trailing `#[cfg(test)]` module (a
/// test may use what the library may not).
fn code(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("#[cfg(test)]") {
            break;
        }
        let line = line.find("//").map_or(line, |k| &line[..k]);
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// The core modules that `code` names: `crate::m::…`, `crate::{m::…, n, …}`, and the items
/// re-exported at the crate root (`crate::Simulation`) by the module they come from.
fn used(code: &str, root_items: &BTreeMap<String, String>) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut add = |first: &str| {
        if LAYERS.contains(&first) {
            found.insert(first.to_string());
        } else if let Some(m) = root_items.get(first) {
            found.insert(m.clone());
        }
    };
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        rest = &rest[k + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            // The first segment of every path in the group (nested groups included).
            for path in group[..end].split(',') {
                let first: String = path.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                add(&first);
            }
        } else {
            let first: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            add(&first);
        }
    }
    found
}

/// What the crate root re-exports, item by item: `pub use m::{A, B}` maps A and B to m.
fn root_items() -> BTreeMap<String, String> {
    let lib = std::fs::read_to_string(core_src().join("lib.rs")).unwrap();
    let lib = code(&lib);
    let mut items = BTreeMap::new();
    for stmt in lib.split(';') {
        let Some(path) = stmt.trim().strip_prefix("pub use ") else { continue };
        let (module, names) = path.split_once("::").unwrap();
        let names = names.trim().trim_start_matches('{').trim_end_matches('}');
        for name in names.split(',') {
            let name = name.trim().rsplit("::").next().unwrap().trim();
            if !name.is_empty() {
                items.insert(name.to_string(), module.trim().to_string());
            }
        }
    }
    items
}

/// Each top-level module of the core with the modules it uses.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let roots = root_items();
    let mut graph = BTreeMap::new();
    for entry in std::fs::read_dir(core_src()).unwrap().flatten() {
        let path = entry.path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if name == "lib" {
            continue;
        }
        let mut files = Vec::new();
        if path.is_dir() {
            rust_files(&path, &mut files);
        } else {
            files.push(path);
        }
        let mut uses = BTreeSet::new();
        for f in files {
            uses.extend(used(&code(&std::fs::read_to_string(&f).unwrap()), &roots));
        }
        uses.remove(&name);
        graph.insert(name, uses);
    }
    graph
}

#[test]
fn every_core_module_uses_only_the_layers_below_it() {
    let graph = imports();
    let mut wrong = Vec::new();
    for (module, uses) in &graph {
        let Some(level) = LAYERS.iter().position(|l| l == module) else {
            wrong.push(format!("`{module}` is in no layer: add it to LAYERS (and docs/ARCHITECTURE.md) where its imports put it"));
            continue;
        };
        for u in uses {
            let above = LAYERS.iter().position(|l| l == u).unwrap();
            if above >= level {
                wrong.push(format!("`{module}` uses `{u}`, which is not below it"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}\n(the graph: {graph:?})", wrong.join("\n"));
    // Every layer is a module (a renamed or removed module is taken out of the list).
    for l in LAYERS {
        assert!(graph.contains_key(l), "LAYERS names `{l}`, which is no module of the core");
    }
}

/// The reader finds what it checks: the known imports of three modules, and a cycle when one
/// is planted.
#[test]
fn the_import_reader_sees_paths_groups_and_root_items() {
    let graph = imports();
    assert!(graph["sim"].contains("plant") && graph["sim"].contains("scenario"), "{:?}", graph["sim"]);
    assert!(graph["plant"].contains("motor") && !graph["plant"].contains("sim"), "{:?}", graph["plant"]);
    let roots = root_items();
    let planted = used(&code("use crate::{motor::Machine, road};\nlet s: crate::Simulation; // crate::analysis\n"), &roots);
    assert_eq!(planted, ["motor", "road", "sim"].into_iter().map(String::from).collect());
}

#[test]
fn no_source_file_is_over_800_lines() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    rust_files(&crates, &mut files);
    assert!(files.len() > 50, "found only {} files under {}", files.len(), crates.display());
    let long: Vec<String> = files
        .iter()
        .filter(|f| !f.components().any(|c| c.as_os_str() == "target"))
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).unwrap().lines().count();
            (n > 800).then(|| format!("{} ({n} lines)", f.display()))
        })
        .collect();
    assert!(long.is_empty(), "split by idea: {}", long.join(", "));
}
