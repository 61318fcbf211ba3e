//! Where the tests find MuJoCo Menagerie's Cassie and its planar derivative, reference data
//! kept outside the repository: the folder `CASSIE_REFERENCE_DIR` names (absolute, or
//! relative to the repository root), by default `../shared/reference/agility_cassie` beside
//! the repository. Absent, the tests that need it say that they skipped and pass; with
//! `CASSIE_REFERENCE_REQUIRED` set (as `.ci/run` sets it) they fail instead. Shared by the
//! envs' tests and (through `#[path]`) the facade's `tests/runner.rs`.
#![allow(dead_code)] // each test file uses part of it

use std::path::PathBuf;

/// The reference file `name`, or `None` (after saying so) when the folder is absent.
///
/// # Panics
/// If the folder is absent and `CASSIE_REFERENCE_REQUIRED` is set.
pub fn reference_file(name: &str) -> Option<PathBuf> {
    // The repository root: the folder of the workspace's Cargo.lock, above whichever
    // package's tests include this file.
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let root = manifest
        .ancestors()
        .find(|d| d.join("Cargo.lock").is_file())
        .unwrap_or(&manifest)
        .to_path_buf();
    let dir = std::env::var_os("CASSIE_REFERENCE_DIR").map_or_else(
        || root.join("../shared/reference/agility_cassie"),
        |d| root.join(d),
    );
    let path = dir.join(name);
    if path.is_file() {
        return Some(path);
    }
    assert!(
        std::env::var_os("CASSIE_REFERENCE_REQUIRED").is_none(),
        "the reference model {} is required (CASSIE_REFERENCE_REQUIRED) but absent",
        path.display()
    );
    eprintln!(
        "skipped: the reference model {} is absent (set CASSIE_REFERENCE_DIR)",
        path.display()
    );
    None
}
