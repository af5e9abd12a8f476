//! Records where cargo puts the FMU's shared library in this build, so that an installed
//! `iwmsim` (copied out of the build tree by `cargo install --path`) still finds it there.

use std::path::PathBuf;

fn main() {
    // OUT_DIR is <target>/<profile>/build/iwmsim-cli-<hash>/out; cargo writes the cdylib of the
    // `iwmsim-fmu` dependency to <target>/<profile>/deps/.
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let deps = out.ancestors().nth(3).map(|profile| profile.join("deps")).unwrap_or_default();
    println!("cargo:rustc-env=IWMSIM_BUILD_DEPS_DIR={}", deps.display());
    println!("cargo:rerun-if-changed=build.rs");
}
