//! Records the git commit the study library is built from (when built from a checkout), for
//! every run summary: `IWMSIM_GIT_COMMIT`.

use std::process::Command;

fn main() {
    let commit = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|c| !c.is_empty());
    if let Some(c) = commit {
        println!("cargo:rustc-env=IWMSIM_GIT_COMMIT={c}");
    }
    // A new commit or checkout moves HEAD or a ref: build again then. Only paths that exist: a
    // missing one (`packed-refs` before git first packs its refs) counts as changed on every
    // build, which recompiled this crate, and all that depends on it, each time.
    for path in ["../../.git/HEAD", "../../.git/refs/heads", "../../.git/packed-refs"] {
        if std::path::Path::new(path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}
