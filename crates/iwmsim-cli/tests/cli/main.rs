//! CLI tests: run the real `iwmsim` binary in temporary folders.

mod analysis;
mod run;
mod study;
mod sweep;
mod view;

use std::path::Path;
use std::process::{Command, Output};

fn iwmsim(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_iwmsim")).args(args).current_dir(dir).output().expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).map(|r| r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect()).unwrap_or_default();
    v.sort();
    v
}

/// The scenario files of a folder (its `.toml` files; `scenarios/tires/` holds the tyres).
fn scenario_files(dir: &Path) -> Vec<String> {
    files_in(dir).into_iter().filter(|f| f.ends_with(".toml")).collect()
}

fn bad(scenario: &str, expect: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("bad.toml"), scenario).unwrap();
    for cmd in [&["check", "bad.toml"][..], &["run", "bad.toml", "--out", "res"][..]] {
        let o = iwmsim(cmd, tmp.path());
        assert_eq!(o.status.code(), Some(2), "{cmd:?} on {scenario}");
        let e = stderr(&o);
        for x in expect {
            assert!(e.contains(x), "{cmd:?}: `{x}` missing from: {e}");
        }
    }
    assert!(!tmp.path().join("res").exists(), "nothing written for a bad scenario");
}

/// Reads a CSV written by iwmsim whose cells are all numbers: header with units, then rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let (header, rows) = read_table(path);
    let rows = rows
        .iter()
        .map(|r| r.iter().map(|v| v.parse::<f64>().unwrap_or_else(|_| panic!("{}: `{v}` is not a number", path.display()))).collect())
        .collect();
    (header, rows)
}

/// A figure file is a real, non-empty image: an SVG document at its physical size, a PNG at
/// 300 dpi of a one-column (3.5 in) or full-width (7.16 in) figure that decodes, or a PDF.
fn assert_figure(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"), "{}", path.display());
            assert!(text.contains("<polyline") || text.contains("<rect"), "{}: something drawn", path.display());
            assert!(text.contains(r#"width="3.5in""#) || text.contains(r#"width="7.16in""#), "{}: a journal size", path.display());
        }
        Some("pdf") => assert!(bytes.starts_with(b"%PDF-") && bytes.len() > 1000, "{}", path.display()),
        Some("png") => {
            let img = image::load_from_memory(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!([1050, 2148].contains(&img.width()) && img.height() >= 600, "{}: {}×{}", path.display(), img.width(), img.height());
            let rgb = img.to_rgb8();
            let dark = rgb.pixels().filter(|p| p.0.iter().all(|&c| c < 100)).count();
            assert!(dark > 2000, "{}: text and axes drawn ({dark} dark pixels)", path.display());
        }
        other => panic!("unexpected figure type {other:?}"),
    }
}

/// Splits one CSV line, honouring double-quoted cells (RFC 4180).
fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cells.last_mut().unwrap().push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            c => cells.last_mut().unwrap().push(c),
        }
    }
    cells
}

/// Reads a CSV with text columns: header and rows of cells.
fn read_table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = split_csv(lines.next().unwrap());
    let rows: Vec<Vec<String>> = lines.map(split_csv).collect();
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{}: ragged row {r:?}", path.display());
    }
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("column `{name}` in {header:?}"))
}
