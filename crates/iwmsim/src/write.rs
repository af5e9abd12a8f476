//! Writers. Every file is written to a temporary name in the output folder and renamed
//! into place only when complete, so an interrupted or failed run never leaves a truncated file
//! that looks complete, and a previous result is replaced only by a complete new one.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use iwmsim_core::control::Inputs;
use iwmsim_core::vehicle::{Outputs, State};
use iwmsim_core::{Column, Recorder, Sample};

use crate::error::{IoContext, Result};

/// A file being written under a temporary name; dropped without `commit`, it is removed.
#[derive(Debug)]
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `dest` (through `.<name>.tmp` beside it).
    pub fn create(dest: &Path) -> Result<Self> {
        let name = dest.file_name().and_then(|n| n.to_str()).unwrap_or("output");
        let tmp = dest.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let file = File::create(&tmp).io("create", &tmp)?;
        Ok(Self { tmp, dest: dest.to_path_buf(), writer: Some(BufWriter::new(file)) })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("open until committed")
    }

    /// Flushes, syncs and renames into place.
    pub fn commit(mut self) -> Result<()> {
        let w = self.writer.take().expect("open until committed");
        let file = w.into_inner().map_err(|e| e.into_error()).io("write", &self.tmp)?;
        file.sync_all().io("write", &self.tmp)?;
        fs::rename(&self.tmp, &self.dest).io("move into place", &self.dest)?;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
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
    fn record(&mut self, t: f64, s: &State, o: &Outputs, u: &Inputs) {
        use std::fmt::Write as _;
        if self.error.is_some() {
            return;
        }
        let sample = Sample { t, state: *s, outputs: *o, inputs: *u };
        self.line.clear();
        for (i, c) in self.columns.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            let _ = write!(self.line, "{}", c.value(&sample));
        }
        self.line.push('\n');
        if let Err(e) = self.file.writer().write_all(self.line.as_bytes()) {
            self.error = Some(e);
        }
        self.rows += 1;
    }
}
