//! The batches of `MpiSampler` against `SerialSampler`'s, compared whole (every path, bit for
//! bit, and the path counter), over 1, 2 and 3 ranks and with 1 or 2 threads on every rank, for
//! several policies (with and without an observation filter) and batch sizes.
//!
//! The test re-runs its own executable under `mpirun`; each rank then takes its part (rank 0
//! compares, the others serve). Needs `mpirun`; without it the test says it skipped and
//! passes, with `CASSIE_RL_MPI_REQUIRED` set (as `.ci/run` sets it) it fails instead.

#![cfg(feature = "mpi")]

use std::process::Command;

use rl_core::tensor::cpu_device;
use rl_core::{GaussianMlpActor, GaussianMlpConfig, GaussianMlpPolicy, Policy, Sampler};
use rl_core::{SerialSampler, sampler::Batch};
use rl_mpi::{Cluster, Fingerprint, Settings};

/// Set in the ranks this test launches: the threads each rank uses.
const CHILD: &str = "RL_MPI_TEST_THREADS";

#[test]
fn mpi_batches_are_the_serial_batches() {
    if let Ok(threads) = std::env::var(CHILD) {
        return as_a_rank(threads.parse().expect("a thread count"));
    }
    let have = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        assert!(
            std::env::var_os("CASSIE_RL_MPI_REQUIRED").is_none(),
            "mpirun is required (CASSIE_RL_MPI_REQUIRED) but does not run"
        );
        eprintln!("skipped: mpirun is not installed");
        return;
    }
    let exe = std::env::current_exe().expect("the test's executable");
    for (ranks, threads) in [(1, 1), (2, 1), (3, 1), (3, 2), (2, 3)] {
        let out = Command::new("mpirun")
            .args([
                "--oversubscribe",
                "--allow-run-as-root",
                "--bind-to",
                "none",
            ])
            .args(["-n", &ranks.to_string()])
            .arg(&exe)
            .args([
                "mpi_batches_are_the_serial_batches",
                "--exact",
                "--nocapture",
            ])
            .env(CHILD, threads.to_string())
            .output()
            .expect("mpirun runs");
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.status.success(),
            "{ranks} ranks, {threads} threads: {text}"
        );
        assert!(
            text.contains(&format!("rank 0 of {ranks}: 12 batches equal")),
            "{ranks} ranks: {text}"
        );
    }
}

/// One rank's part: rank 0 samples with `MpiSampler` and with a `SerialSampler` of the same
/// seed and compares; the others serve.
fn as_a_rank(threads: usize) {
    let factory = rl_envs::Pendulum::new;
    let mut cluster = Cluster::init(Settings::default())
        .expect("MPI starts")
        .expect("launched by mpirun");
    cluster
        .handshake(&Fingerprint::new("the batch test", &mut factory()))
        .expect("the ranks agree");
    if !cluster.is_root() {
        return cluster
            .serve::<_, GaussianMlpActor>(&factory, threads)
            .expect("the worker serves");
    }
    let ranks = cluster.size();
    let (seed, max_path_length) = (11, 150);
    let mut mpi = cluster
        .sampler(&factory, threads, max_path_length, seed)
        .expect("rank 0's sampler");
    let mut serial = SerialSampler::new(&factory, max_path_length, seed).unwrap();
    let mut batches = 0;
    for normalize_observations in [false, true] {
        let config = GaussianMlpConfig {
            normalize_observations,
            ..GaussianMlpConfig::default()
        };
        for (i, batch_size) in [1, 400, 1000, 149, 2500, 600].into_iter().enumerate() {
            let mut policy =
                GaussianMlpPolicy::new(3, 1, &config, i as u64, &cpu_device()).unwrap();
            // A filter that has seen data, so that the actor ships a non-trivial one.
            let warm: Batch = serial.obtain_samples(&policy, 300).unwrap();
            policy.observe_batch(&warm);
            let state = rl_core::sampler::SamplerState {
                seed,
                max_path_length,
                paths_started: serial.paths_started(),
            };
            rl_core::resume::Resumable::restore(&mut mpi, &state.encode().unwrap()).unwrap();
            let expected = serial.obtain_samples(&policy, batch_size).unwrap();
            let got = mpi.obtain_samples(&policy, batch_size).unwrap();
            assert_eq!(got, expected, "batch {batches} (size {batch_size}) differs");
            // Bit for bit: Debug tells -0.0 from 0.0, which `==` does not.
            assert_eq!(format!("{got:?}"), format!("{expected:?}"));
            assert_eq!(mpi.paths_started(), serial.paths_started());
            let report = mpi.last_report().unwrap();
            assert_eq!(report.paths, expected.paths.len());
            if ranks > 1 && batch_size >= 1000 {
                assert!(
                    report.paths_from_workers > 0,
                    "the workers rolled out nothing"
                );
            }
            batches += 1;
        }
    }
    println!("rank 0 of {ranks}: {batches} batches equal");
}
