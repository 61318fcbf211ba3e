//! Which build this binary is: what `results` stamps on its tables and what every rank of
//! an MPI job must agree on.

/// The package version and, inside a git checkout, `git describe` of the tree the binary
/// was built from (recorded by `build.rs`), e.g. `0.1.0 (fabdc75)` or `0.1.0 (fabdc75-dirty)`:
/// what `cassie-rl --version` prints.
pub const BUILD: &str = env!("CASSIE_RL_VERSION");
