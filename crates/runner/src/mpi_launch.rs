//! Joining an MPI job at the start of a run (feature `mpi`): every rank checks in with the
//! same settings and env, then rank 0 trains and the others serve paths
//! ([`crate::mpi_run`]).

use std::path::Path;

use rl_core::Result;
use rl_mpi::{Cluster, Settings};

use crate::catalog::EnvCatalog;
use crate::mpi_run::Joining;
use crate::spec::RunSettings;

/// Joins the MPI job if this process was launched by `mpirun` (else returns `Ok(false)` at
/// once). `settings` are the run's (their `threads` may differ between ranks); `run_dir` the
/// directory rank 0 will write; `build` names the program's build (the CLI gives its commit
/// hash), which every rank must share.
///
/// On rank 0, returns `Ok(false)` once every rank has checked in with the same fingerprint:
/// the caller runs as usual. On any other rank, serves paths until rank 0's run ends, then
/// returns `Ok(true)`: the caller exits.
///
/// # Errors
/// On rank 0, a rank whose build, configuration or env differs, or that does not check in within
/// the timeout (`CASSIE_RL_MPI_TIMEOUT_S`, default 120 s).
pub fn join(
    catalog: &EnvCatalog,
    settings: &RunSettings,
    run_dir: &Path,
    build: &str,
) -> Result<bool> {
    let Some(cluster) = Cluster::init(Settings::from_env()?)? else {
        return Ok(false);
    };
    // Every rank must run the same settings, except for its own sampler threads.
    let config = RunSettings {
        threads: 0,
        ..settings.clone()
    }
    .to_json();
    let log = run_dir.join("mpi.csv");
    catalog.get(&settings.env.name)?.join_mpi(
        Joining {
            cluster,
            config,
            build: build.to_string(),
            // A worker rolls out on as many threads as its own `threads` says.
            threads: settings.threads,
            log,
        },
        &settings.env.options,
    )
}
