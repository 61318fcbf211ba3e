//! Which build this binary is: what `results` stamps on its tables and what every rank of
//! an MPI job must agree on.

/// The package version and, inside a git checkout, `git describe` of the tree the binary
/// was built from (recorded by `build.rs`), e.g. `0.1.0 (fabdc75)` or `0.1.0 (fabdc75-dirty)`.
pub fn build() -> String {
    match env!("CASSIE_RL_BUILD") {
        "" => env!("CARGO_PKG_VERSION").to_string(),
        describe => format!("{} ({describe})", env!("CARGO_PKG_VERSION")),
    }
}
