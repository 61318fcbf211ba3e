//! Which build this binary is: what `results` stamps on its tables and what every rank of
//! an MPI job must agree on (both recorded by `build.rs`).

/// The package version and, inside a git checkout, `git describe` of the tree the binary
/// was built from, e.g. `0.1.0 (fabdc75)` or `0.1.0 (fabdc75-dirty)`: what
/// `cassie-rl --version` prints and `results` stamps.
pub const BUILD: &str = env!("CASSIE_RL_VERSION");

/// The full hash of the commit the binary was built from, with `-dirty` for uncommitted
/// changes (empty outside a git checkout): what MPI ranks compare, since it names the same
/// commit the same way in every clone (a describe depends on the clone's tags and on how
/// many characters tell its objects apart).
#[cfg(feature = "mpi")]
pub const COMMIT: &str = env!("CASSIE_RL_COMMIT");
