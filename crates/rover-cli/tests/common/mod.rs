//! Helpers shared by the end-to-end tests: run the binary, read what it printed, and make
//! scratch paths.

// Each test file uses a subset.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// `rover-mdo ARGS`, run from the crate directory.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rover-mdo"))
        .args(args)
        .output()
        .expect("run rover-mdo")
}

/// `rover-mdo ARGS`, run from the repository root, where `data/` is.
pub fn run_at_root(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rover-mdo"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("run rover-mdo")
}

/// `rover-mdo ARGS`: whether it succeeded, and its stdout and stderr.
pub fn run_text(args: &[&str]) -> (bool, String, String) {
    let o = run(args);
    (o.status.success(), stdout(&o), stderr(&o))
}

/// What the run printed on stdout.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// What the run printed on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// This test process's scratch directory under the system's temporary directory.
fn scratch_root() -> PathBuf {
    std::env::temp_dir().join(format!("rover-mdo-tests-{}", std::process::id()))
}

/// An empty scratch directory of one test, `name` unique within the test file.
pub fn scratch_dir(name: &str) -> PathBuf {
    let d = scratch_root().join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A scratch file's path (the file is not created), `name` unique within the test file.
pub fn scratch_file(name: &str) -> PathBuf {
    let d = scratch_root();
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}
