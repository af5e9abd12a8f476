//! The lock on a study's folder (one writer at a time).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, IoContext, Result};

/// A lock on a sweep folder: one writer at a time. The lock file holds the writer's process
/// id; a lock whose process no longer runs is taken over.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
}

impl FolderLock {
    /// Takes the lock of `dir` (creating `dir/.iwmsim.lock`), or says who holds it.
    pub fn acquire(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir).io("create", dir)?;
        let path = dir.join(".iwmsim.lock");
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    f.write_all(std::process::id().to_string().as_bytes()).io("write", &path)?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let pid = holder.trim().parse::<u32>().ok();
                    let proc = Path::new("/proc");
                    let stale =
                        proc.join("self").exists() && pid.is_some_and(|p| p != std::process::id() && !proc.join(p.to_string()).exists());
                    if !stale {
                        return Err(Error::Input(format!(
                            "{} is in use by another iwmsim (process {}): wait for it to finish, or give another --out (if no such process runs, delete {})",
                            dir.display(),
                            pid.map_or("?".to_string(), |p| p.to_string()),
                            path.display()
                        )));
                    }
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(Error::io("create", &path, e)),
            }
        }
        Err(Error::Input(format!("cannot take the lock {}", path.display())))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}
