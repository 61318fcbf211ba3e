//! `mpirun -n R cassie-rl train ...` against the one-process run: the same statistics and the
//! same policy, bit for bit, for 1, 2 and 3 ranks (pendulum; cassie-stand with both action
//! spaces under `mujoco`); and failures across ranks (a mismatched configuration, a stopped
//! rank, a killed rank) end the run with an error instead of hanging.
//!
//! Needs `mpirun` (Debian: openmpi-bin). Without it the tests say they skipped and pass;
//! with `CASSIE_RL_MPI_REQUIRED` set (as `.ci/run` sets it) they fail instead.

#![cfg(all(feature = "mpi", feature = "cli"))]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BINARY: &str = env!("CARGO_BIN_EXE_cassie-rl");

/// Whether `mpirun` runs here; says so (or fails under `CASSIE_RL_MPI_REQUIRED`) if not.
fn have_mpirun() -> bool {
    let ok = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os("CASSIE_RL_MPI_REQUIRED").is_none(),
            "mpirun is required (CASSIE_RL_MPI_REQUIRED) but does not run: apt-get install openmpi-bin"
        );
        eprintln!("skipped: mpirun is not installed (Debian: apt-get install openmpi-bin)");
    }
    ok
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cassie-rl-mpi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `mpirun` with what this machine needs: root (CI), more ranks than cores, no binding (the
/// tests run side by side).
fn mpirun(ranks: usize) -> Command {
    let mut cmd = Command::new("mpirun");
    cmd.args([
        "--oversubscribe",
        "--allow-run-as-root",
        "--bind-to",
        "none",
    ])
    .args(["-n", &ranks.to_string()]);
    cmd
}

/// Waits for `child` at most `limit`; kills it past that (the test then fails: a hang).
fn wait(mut child: Child, limit: Duration, what: &str) -> Output {
    let start = Instant::now();
    while child
        .try_wait()
        .expect("the child can be waited for")
        .is_none()
    {
        if start.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().expect("the child is gone");
            panic!(
                "{what} still ran after {limit:?} (a hang): {}{}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().expect("the child exited")
}

fn run(cmd: &mut Command, what: &str) -> (bool, String) {
    let child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the command starts");
    let out = wait(child, Duration::from_secs(300), what);
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

/// progress.csv without its timing columns: what two runs of one seed must agree on.
fn statistics(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("progress.csv")).expect("progress.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let timing = |name: &str| name == "WallTime" || name.starts_with("Time") || name == "ItrTime";
    assert!(header.contains(&"WallTime") && header.contains(&"AverageReturn"));
    lines
        .map(|line| {
            header
                .iter()
                .zip(line.split(','))
                .filter(|(name, _)| !timing(name))
                .map(|(name, value)| format!("{name}={value}"))
                .collect()
        })
        .collect()
}

/// Rows of mpi.csv as name -> value maps.
fn comm_rows(dir: &Path) -> Vec<std::collections::HashMap<String, f64>> {
    let text = std::fs::read_to_string(dir.join("mpi.csv")).expect("mpi.csv on rank 0");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(|v| v.parse().expect("a number")))
                .collect()
        })
        .collect()
}

/// Trains `args` in one process, then under `mpirun` with 1, 2 and 3 ranks (rank 0 with one
/// or two sampler threads), and checks every statistic and the final policy against the
/// one-process run.
fn same_run_on_every_rank_count(name: &str, args: &[&str]) {
    if !have_mpirun() {
        return;
    }
    let dir = scratch(name);
    let reference = dir.join("one-process");
    let (ok, out) = run(
        Command::new(BINARY)
            .args(["train", "--quiet", "--threads", "1"])
            .args(args)
            .arg("--run-dir")
            .arg(&reference),
        "the one-process run",
    );
    assert!(ok, "{out}");
    assert!(
        !reference.join("mpi.csv").exists(),
        "mpi.csv without mpirun"
    );
    let expected = statistics(&reference);
    assert!(expected.len() >= 2, "at least two iterations: {expected:?}");
    let policy = std::fs::read(reference.join("policy.json")).unwrap();
    for (ranks, threads) in [(1, 2), (2, 1), (3, 1), (3, 2)] {
        let run_dir = dir.join(format!("ranks{ranks}-threads{threads}"));
        let (ok, out) = run(
            mpirun(ranks)
                .arg(BINARY)
                .args(["train", "--quiet", "--threads", &threads.to_string()])
                .args(args)
                .arg("--run-dir")
                .arg(&run_dir),
            &format!("{ranks} ranks"),
        );
        assert!(ok, "{ranks} ranks: {out}");
        assert_eq!(
            statistics(&run_dir),
            expected,
            "{name}: {ranks} ranks, {threads} threads differ from one process"
        );
        assert!(
            std::fs::read(run_dir.join("policy.json")).unwrap() == policy,
            "{name}: the final policy of {ranks} ranks differs"
        );
        let comm = comm_rows(&run_dir);
        assert_eq!(comm.len(), expected.len(), "one mpi.csv row per iteration");
        for (row, stats) in comm.iter().zip(&expected) {
            assert_eq!(row["Ranks"], ranks as f64);
            assert_eq!(row["LocalThreads"], threads as f64);
            let trajs = stats.iter().find(|s| s.starts_with("NumTrajs=")).unwrap();
            assert_eq!(format!("NumTrajs={}", row["Paths"]), *trajs);
            assert!(row["BytesSent"] > 0.0 || ranks == 1);
        }
        let remote: f64 = comm.iter().map(|r| r["PathsFromWorkers"]).sum();
        assert_eq!(
            remote > 0.0,
            ranks > 1,
            "{name}: workers rolled out {remote} paths with {ranks} ranks"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run checkpointed in one process resumes over 2 ranks, and one checkpointed over 2 ranks
/// resumes in one process: both end with the uninterrupted one-process run's statistics and
/// policy (the sampler's state has the same shape on threads and over MPI).
#[test]
fn a_run_resumes_across_processes_and_ranks() {
    if !have_mpirun() {
        return;
    }
    let dir = scratch("resume");
    let args = [
        "--env",
        "pendulum",
        "--seed",
        "4",
        "--checkpoint-every",
        "1",
    ];
    let whole = dir.join("whole");
    let train = |cmd: &mut Command, steps: &str, run_dir: &Path, what: &str| {
        let (ok, out) = run(
            cmd.args(["train", "--quiet", "--threads", "1", "--steps", steps])
                .args(args)
                .arg("--run-dir")
                .arg(run_dir),
            what,
        );
        assert!(ok, "{what}: {out}");
    };
    train(&mut Command::new(BINARY), "4000", &whole, "the whole run");
    let resume = |cmd: &mut Command, run_dir: &Path, what: &str| {
        let (ok, out) = run(
            cmd.args(["train", "--quiet", "--steps", "4000", "--resume"])
                .arg(run_dir),
            what,
        );
        assert!(ok, "{what}: {out}");
    };
    // One process for two iterations, then two ranks for the rest ...
    let first = dir.join("one-then-two");
    train(
        &mut Command::new(BINARY),
        "2000",
        &first,
        "the first half in one process",
    );
    resume(mpirun(2).arg(BINARY), &first, "the rest over 2 ranks");
    // ... and the other way round.
    let second = dir.join("two-then-one");
    train(
        mpirun(2).arg(BINARY),
        "2000",
        &second,
        "the first half over 2 ranks",
    );
    resume(
        &mut Command::new(BINARY),
        &second,
        "the rest in one process",
    );
    // The first half's last iteration was evaluated (a finished run is); the whole run's
    // was not: compare the training statistics.
    let training = |d: &Path| -> Vec<Vec<String>> {
        statistics(d)
            .into_iter()
            .map(|row| row.into_iter().filter(|c| !c.starts_with("Eval")).collect())
            .collect()
    };
    for resumed in [&first, &second] {
        assert_eq!(training(resumed), training(&whole), "{}", resumed.display());
        assert!(
            std::fs::read(resumed.join("policy.json")).unwrap()
                == std::fs::read(whole.join("policy.json")).unwrap(),
            "{}: the final policy differs",
            resumed.display()
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pendulum_over_mpi_is_the_one_process_run() {
    same_run_on_every_rank_count("pendulum", &["--env", "pendulum", "--steps", "3000"]);
}

#[cfg(feature = "mujoco")]
#[test]
fn cassie_stand_torque_over_mpi_is_the_one_process_run() {
    same_run_on_every_rank_count(
        "cassie-torque",
        &[
            "--env",
            "cassie-stand",
            "--action-space",
            "torque",
            "--steps",
            "2000",
            "--set",
            "trpo.batch_size=1000",
        ],
    );
}

#[cfg(feature = "mujoco")]
#[test]
fn cassie_stand_operational_space_over_mpi_is_the_one_process_run() {
    same_run_on_every_rank_count(
        "cassie-osc",
        &[
            "--env",
            "cassie-stand",
            "--action-space",
            "operational-space",
            "--steps",
            "2000",
            "--set",
            "trpo.batch_size=1000",
        ],
    );
}

/// A task that changes over training (pushes that grow, `env.pushes.ramp`): every rank's
/// envs follow the same curriculum.
#[cfg(feature = "mujoco")]
#[test]
fn cassie_stand_with_growing_pushes_over_mpi_is_the_one_process_run() {
    same_run_on_every_rank_count(
        "cassie-ramp",
        &[
            "--env",
            "cassie-stand",
            "--action-space",
            "torque",
            "--steps",
            "3000",
            "--set",
            "trpo.batch_size=1000",
            "--set",
            r#"env.pushes={"first_step": 5, "last_step": 40, "min_impulse": 20, "max_impulse": 30, "ramp": {"start_step": 1000, "end_step": 2500}}"#,
        ],
    );
}

/// Gymnasium's tasks too: Hopper with TRPO (episodes that end early, so the ranks' path
/// counts differ), Walker2d with PPO.
#[cfg(feature = "mujoco")]
#[test]
fn gymnasium_locomotion_over_mpi_is_the_one_process_run() {
    same_run_on_every_rank_count(
        "hopper-trpo",
        &[
            "--config",
            "configs/hopper.json",
            "--steps",
            "1200",
            "--set",
            "trpo.batch_size=600",
        ],
    );
    same_run_on_every_rank_count(
        "walker2d-ppo",
        &[
            "--config",
            "configs/walker2d.json",
            "--algo",
            "ppo",
            "--steps",
            "1200",
            "--set",
            "ppo.batch_size=600",
        ],
    );
}

#[test]
fn ranks_with_another_config_end_the_run_on_rank_0_before_anything_is_written() {
    if !have_mpirun() {
        return;
    }
    let dir = scratch("mismatch");
    // MPMD: rank 0 and rank 1 run different command lines.
    let common = ["train", "--quiet", "--env", "pendulum", "--steps", "2000"];
    let (ok, out) = run(
        mpirun(1)
            .arg(BINARY)
            .args(common)
            .arg("--run-dir")
            .arg(&dir)
            .args([":", "-n", "1", BINARY])
            .args(common)
            .args(["--set", "trpo.step_size=0.02", "--run-dir"])
            .arg(&dir),
        "mismatched ranks",
    );
    assert!(!ok, "{out}");
    assert!(
        out.contains("error: distributed sampling: rank 1")
            && out.contains("another configuration than rank 0"),
        "{out}"
    );
    assert!(!dir.join("progress.csv").exists(), "nothing is written");
    // Threads may differ per rank.
    let (ok, out) = run(
        mpirun(1)
            .arg(BINARY)
            .args(common)
            .args(["--threads", "2", "--run-dir"])
            .arg(&dir)
            .args([":", "-n", "1", BINARY])
            .args(common)
            .args(["--threads", "1", "--run-dir"])
            .arg(&dir),
        "ranks with other thread counts",
    );
    assert!(ok, "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The pid of rank `rank` among `mpirun`'s children.
fn rank_pid(mpirun: u32, rank: usize) -> Option<u32> {
    for entry in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let stat = std::fs::read_to_string(entry.path().join("stat")).unwrap_or_default();
        // pid (comm) state ppid ...: the comm may hold spaces, so split after the ')'.
        let ppid = stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.split_whitespace().nth(1))
            .and_then(|p| p.parse::<u32>().ok());
        let environ = std::fs::read(entry.path().join("environ")).unwrap_or_default();
        let wanted = format!("OMPI_COMM_WORLD_RANK={rank}");
        if ppid == Some(mpirun) && environ.split(|&b| b == 0).any(|v| v == wanted.as_bytes()) {
            return Some(pid);
        }
    }
    None
}

/// Starts a long pendulum run over 2 ranks, waits for its first iterations, sends `signal` to
/// rank 1, and returns what the job printed once it ended (bounded: a hang fails).
fn signal_rank_1_during_training(name: &str, signal: &str) -> Option<(bool, String)> {
    if !have_mpirun() {
        return None;
    }
    let dir = scratch(name);
    let child = mpirun(2)
        .env("CASSIE_RL_MPI_TIMEOUT_S", "3")
        .arg(BINARY)
        .args(["train", "--quiet", "--env", "pendulum", "--threads", "1"])
        .args([
            "--steps",
            "10000000",
            "--checkpoint-every",
            "1",
            "--run-dir",
        ])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun starts");
    let start = Instant::now();
    while std::fs::read_to_string(dir.join("progress.csv")).map_or(0, |t| t.lines().count()) < 3 {
        assert!(start.elapsed() < Duration::from_secs(60), "no iterations");
        std::thread::sleep(Duration::from_millis(50));
    }
    let pid = rank_pid(child.id(), 1).expect("rank 1 is a child of mpirun");
    let killed = Command::new("kill")
        .args([signal, &pid.to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = wait(child, Duration::from_secs(60), name);
    let _ = Command::new("kill")
        .args(["-KILL", &pid.to_string()])
        .stderr(Stdio::null())
        .status();
    // However the job ended, the last checkpoint is whole (it is written atomically).
    let checkpoint =
        cassie_rl::runner::checkpoint::RunCheckpoint::load(&dir.join("checkpoint.json"))
            .expect("the last checkpoint survives a failed rank");
    assert!(checkpoint.training.iteration >= 1);
    let _ = std::fs::remove_dir_all(&dir);
    Some((
        out.status.success(),
        format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    ))
}

#[test]
fn a_stopped_rank_ends_the_run_with_an_error_on_rank_0() {
    let Some((ok, out)) = signal_rank_1_during_training("stopped", "-STOP") else {
        return;
    };
    assert!(!ok, "{out}");
    // Stopped while rank 0 sent it the policy or waited for its path: either error names it.
    assert!(
        out.contains("error: distributed sampling: rank 1 ")
            && out.contains("(dead, stopped or stuck?"),
        "{out}"
    );
}

#[test]
fn a_killed_rank_ends_the_job_instead_of_hanging_it() {
    let Some((ok, out)) = signal_rank_1_during_training("killed", "-KILL") else {
        return;
    };
    // mpirun ends the whole job when a rank dies, and says which.
    assert!(!ok, "{out}");
    assert!(out.contains("rank 1"), "{out}");
}

#[test]
fn a_bad_timeout_setting_is_a_one_line_error() {
    assert_eq!(
        rl_mpi::Settings::default().timeout,
        Duration::from_secs(120)
    );
    if !have_mpirun() {
        return;
    }
    let dir = scratch("bad-timeout");
    let (ok, out) = run(
        mpirun(1)
            .env("CASSIE_RL_MPI_TIMEOUT_S", "soon")
            .arg(BINARY)
            .args([
                "train",
                "--quiet",
                "--env",
                "pendulum",
                "--steps",
                "1000",
                "--run-dir",
            ])
            .arg(&dir),
        "a bad timeout",
    );
    assert!(!ok, "{out}");
    assert!(
        out.contains("error: invalid configuration: CASSIE_RL_MPI_TIMEOUT_S=soon: expected a positive number of seconds"),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn only_train_runs_across_ranks() {
    if !have_mpirun() {
        return;
    }
    let dir = scratch("compare");
    let (ok, out) = run(
        mpirun(2)
            .arg(BINARY)
            .args(["compare", "--env", "point-mass", "--steps", "500", "--out"])
            .arg(dir.join("curves.csv")),
        "compare over two ranks",
    );
    assert!(!ok, "{out}");
    assert!(
        out.contains(
            "error: invalid configuration: only `train` runs across MPI ranks (2 were started)"
        ),
        "{out}"
    );
    assert!(!dir.exists(), "nothing is written");
}
