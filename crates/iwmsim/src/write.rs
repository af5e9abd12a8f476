//! Writers. Every file is written to a temporary name in the output folder and renamed
//! into place only when complete, so an interrupted or failed run never leaves a truncated file
//! that looks complete, and a previous result is replaced only by a complete new one. The files
//! of one result are committed together ([`commit_all`]): all are replaced or none is.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use iwmsim_core::{Column, Recorder, Sample};

use crate::error::{Error, IoContext, Result};

/// A file being written under a temporary name; dropped without `commit`, it is removed.
#[derive(Debug)]
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// The temporary (`tmp`) or backup (`bak`) name of `dest` for this process.
fn side_name(dest: &Path, what: &str) -> PathBuf {
    let name = dest.file_name().and_then(|n| n.to_str()).unwrap_or("output");
    dest.with_file_name(format!(".{name}.{}.{what}", std::process::id()))
}

impl AtomicFile {
    /// Starts writing `dest` (through `.<name>.<pid>.tmp` beside it).
    pub fn create(dest: &Path) -> Result<Self> {
        let tmp = side_name(dest, "tmp");
        let file = File::create(&tmp).io("create", &tmp)?;
        Ok(Self { tmp, dest: dest.to_path_buf(), writer: Some(BufWriter::new(file)) })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("open until committed")
    }

    /// Flushes, syncs and renames into place; on any failure the temporary file is removed and
    /// `dest` is left as it was.
    pub fn commit(self) -> Result<()> {
        commit_all(vec![self], &[])
    }

    /// Flushes and syncs the temporary file (the writer closes).
    fn finish(&mut self) -> Result<()> {
        let Some(w) = self.writer.take() else { return Ok(()) };
        let file = w.into_inner().map_err(|e| e.into_error()).io("write", &self.tmp)?;
        file.sync_all().io("write", &self.tmp)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Not committed (or its commit failed): the temporary file goes.
        self.writer.take();
        let _ = fs::remove_file(&self.tmp);
    }
}

/// Commits several files together and removes `remove`: either every destination is replaced
/// (and every path of `remove` gone) or, on any failure, every destination keeps what it had
/// and no temporary or backup file stays behind.
pub fn commit_all(mut files: Vec<AtomicFile>, remove: &[PathBuf]) -> Result<()> {
    for dest in files.iter().map(|f| &f.dest).chain(remove) {
        if dest.is_dir() {
            return Err(Error::io(
                "write",
                dest,
                std::io::Error::new(std::io::ErrorKind::IsADirectory, "a folder stands where the file goes"),
            ));
        }
    }
    for f in &mut files {
        f.finish()?;
    }
    // Move what is there aside, then move the new files in; undo everything on a failure.
    let mut backups: Vec<(PathBuf, PathBuf)> = Vec::new();
    let mut placed: Vec<PathBuf> = Vec::new();
    let undo = |backups: &[(PathBuf, PathBuf)], placed: &[PathBuf]| {
        for p in placed {
            let _ = fs::remove_file(p);
        }
        for (dest, bak) in backups {
            let _ = fs::rename(bak, dest);
        }
    };
    for dest in files.iter().map(|f| &f.dest).chain(remove) {
        if dest.exists() {
            let bak = side_name(dest, "bak");
            if let Err(e) = fs::rename(dest, &bak) {
                undo(&backups, &placed);
                return Err(Error::io("move aside", dest, e));
            }
            backups.push((dest.clone(), bak));
        }
    }
    for f in &files {
        if let Err(e) = fs::rename(&f.tmp, &f.dest) {
            undo(&backups, &placed);
            return Err(Error::io("move into place", &f.dest, e));
        }
        placed.push(f.dest.clone());
    }
    for (_, bak) in &backups {
        let _ = fs::remove_file(bak);
    }
    Ok(())
}

/// Removes what a killed process left in `dir`: its temporary files, and its backups (put back
/// where their file is missing). Only files of processes that no longer run are touched, and
/// only where `/proc` tells which run (Linux).
pub fn remove_stale_files(dir: &Path) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix('.') else { continue };
        let mut parts = rest.rsplitn(3, '.');
        let (Some(what), Some(pid), Some(base)) = (parts.next(), parts.next(), parts.next()) else { continue };
        let Ok(pid) = pid.parse::<u32>() else { continue };
        if pid == std::process::id() || proc.join(pid.to_string()).exists() {
            continue;
        }
        match what {
            "tmp" => {
                let _ = fs::remove_file(entry.path());
            }
            "bak" => {
                let dest = dir.join(base);
                if dest.exists() {
                    let _ = fs::remove_file(entry.path());
                } else {
                    let _ = fs::rename(entry.path(), dest);
                }
            }
            _ => {}
        }
    }
}

/// `name` made a file stem: every character but ASCII letters, digits and `_` becomes `_`.
pub fn file_stem(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
}

/// Writes a whole file atomically.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(dest)?;
    f.writer().write_all(bytes).io("write", dest)?;
    f.commit()
}

/// Streams samples as CSV rows into an [`AtomicFile`].
#[derive(Debug)]
pub struct CsvRecorder {
    dest: PathBuf,
    file: AtomicFile,
    columns: Vec<Column>,
    line: String,
    error: Option<std::io::Error>,
    /// Rows written so far.
    pub rows: u64,
}

impl CsvRecorder {
    /// Writes the header.
    pub fn new(dest: &Path, columns: Vec<Column>) -> Result<Self> {
        let mut file = AtomicFile::create(dest)?;
        let header: Vec<String> = columns.iter().map(Column::header).collect();
        writeln!(file.writer(), "{}", header.join(",")).io("write", dest)?;
        Ok(Self { dest: dest.to_path_buf(), file, columns, line: String::new(), error: None, rows: 0 })
    }

    /// Commits the file, reporting any write error met while recording.
    pub fn finish(self) -> Result<AtomicFile> {
        if let Some(e) = self.error {
            return Err(e).io("write the time series", &self.dest);
        }
        Ok(self.file)
    }
}

impl Recorder for CsvRecorder {
    fn record(&mut self, sample: Sample) {
        use std::fmt::Write as _;
        if self.error.is_some() {
            return;
        }
        self.line.clear();
        for (i, c) in self.columns.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            // `{:?}` writes every float with a point or an exponent (0.0, 1e-7), so a reader
            // infers a float column from any prefix (the lead-in's zeros included).
            let _ = write!(self.line, "{:?}", c.value(&sample));
        }
        self.line.push('\n');
        if let Err(e) = self.file.writer().write_all(self.line.as_bytes()) {
            self.error = Some(e);
        }
        self.rows += 1;
    }
}
