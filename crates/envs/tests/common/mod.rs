//! Where the tests find MuJoCo Menagerie's Cassie and its planar derivative, reference data
//! kept outside the repository: the folder `CASSIE_REFERENCE_DIR` names (absolute, or
//! relative to the repository root), by default `../shared/reference/agility_cassie` beside
//! the repository. Absent, the tests that need it say that they skipped and pass; with
//! `CASSIE_REFERENCE_REQUIRED` set (as `.ci/run` sets it) they fail instead. Gymnasium's
//! models and traces are found the same way ([`reference_file_in`] with
//! `GYMNASIUM_REFERENCE_DIR`). Shared by the envs' tests and (through `#[path]`) the runner's
//! `crates/runner/tests/runner.rs`.
#![allow(dead_code)] // each test file uses part of it

use std::path::PathBuf;

/// The reference file `name` of MuJoCo Menagerie's Cassie, or `None` (after saying so) when
/// the folder is absent.
///
/// # Panics
/// If the folder is absent and `CASSIE_REFERENCE_REQUIRED` is set.
pub fn reference_file(name: &str) -> Option<PathBuf> {
    reference_file_in(
        "CASSIE_REFERENCE_DIR",
        "../shared/reference/agility_cassie",
        "CASSIE_REFERENCE_REQUIRED",
        name,
    )
}

/// The file `name` in the reference folder that the variable `dir_var` names (absolute, or
/// relative to the repository root; by default `default_dir`), or `None` (after saying so)
/// when it is absent.
///
/// # Panics
/// If it is absent and the variable `required_var` is set.
pub fn reference_file_in(
    dir_var: &str,
    default_dir: &str,
    required_var: &str,
    name: &str,
) -> Option<PathBuf> {
    // The repository root: the folder of the workspace's Cargo.lock, above whichever
    // package's tests include this file.
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let root = manifest
        .ancestors()
        .find(|d| d.join("Cargo.lock").is_file())
        .unwrap_or(&manifest)
        .to_path_buf();
    let dir = std::env::var_os(dir_var).map_or_else(|| root.join(default_dir), |d| root.join(d));
    let path = dir.join(name);
    if path.is_file() {
        return Some(path);
    }
    assert!(
        std::env::var_os(required_var).is_none(),
        "the reference file {} is required ({required_var}) but absent",
        path.display()
    );
    eprintln!(
        "skipped: the reference file {} is absent (set {dir_var})",
        path.display()
    );
    None
}
