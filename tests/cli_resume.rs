//! `train --resume` on the real binary: a run stopped by Ctrl-C, or killed outright between
//! two checkpoints, continues to the very rows an uninterrupted run writes; bad checkpoints
//! are one-line errors naming the file.

#![cfg(feature = "cli")]

mod support;

use std::path::Path;

use support::{binary, rows_with_columns, run, scratch};
#[cfg(unix)]
use support::{signal, wait_for_rows};

/// `train` with `args` into `dir`, run to the end.
fn train(dir: &Path, args: &[&str]) -> String {
    let (ok, out) = run(binary().arg("train").args(args).arg("--run-dir").arg(dir));
    assert!(ok, "{out}");
    out
}

/// `train --resume dir` with `args`, run to the end.
fn resume(dir: &Path, args: &[&str]) -> String {
    let (ok, out) = run(binary().args(["train", "--resume"]).arg(dir).args(args));
    assert!(ok, "{out}");
    out
}

/// Starts `train` with `args` into `dir`, waits for `rows` rows of progress.csv and sends
/// `sig`; returns the exit status.
#[cfg(unix)]
fn train_and_signal(dir: &Path, args: &[&str], rows: usize, sig: &str) -> std::process::ExitStatus {
    let child = binary()
        .arg("train")
        .args(args)
        .arg("--run-dir")
        .arg(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the binary starts");
    wait_for_rows(&dir.join("progress.csv"), rows);
    signal(child.id(), sig);
    let mut child = child;
    child.wait().expect("the binary exits")
}

/// The training columns of progress.csv (no timings, no evaluation).
fn training_rows(dir: &Path) -> Vec<String> {
    rows_with_columns(&dir.join("progress.csv"), |c| {
        !c.contains("Time") && !c.starts_with("Eval")
    })
}

/// The evaluation columns of progress.csv.
fn eval_rows(dir: &Path) -> Vec<String> {
    rows_with_columns(&dir.join("progress.csv"), |c| c.starts_with("Eval"))
}

/// Ctrl-C at an arbitrary iteration, then `--resume` (on another number of threads): every
/// row is the uninterrupted run's, bit for bit, but for the evaluation of the iteration
/// where the run was stopped (a stopped run is evaluated, as a finished one is).
#[cfg(unix)]
#[test]
fn a_run_stopped_by_ctrl_c_resumes_to_the_uninterrupted_rows() {
    ctrl_c_then_resume("resume", &[]);
}

/// The same for PPO: Adam's moments and the minibatch shuffler resume with the run.
#[cfg(unix)]
#[test]
fn a_ppo_run_stopped_by_ctrl_c_resumes_to_the_uninterrupted_rows() {
    let ppo = [
        "--algo",
        "ppo",
        "--set",
        "ppo.batch_size=1000",
        "--set",
        "ppo.epochs=4",
    ];
    ctrl_c_then_resume("resume-ppo", &ppo);
}

#[cfg(unix)]
fn ctrl_c_then_resume(name: &str, algo: &[&str]) {
    let args = [
        &[
            "--env",
            "pendulum",
            "--steps",
            "24000",
            "--seed",
            "2",
            "--checkpoint-every",
            "3",
        ][..],
        algo,
    ]
    .concat();
    let whole = scratch(&format!("{name}-whole"));
    train(&whole, &[&args[..], &["--threads", "1"]].concat());

    let stopped = scratch(&format!("{name}-stopped"));
    let status = train_and_signal(
        &stopped,
        &[&args[..], &["--threads", "2"]].concat(),
        4,
        "INT",
    );
    assert_eq!(status.code(), Some(130));
    let done_before = training_rows(&stopped).len();
    assert!(
        (4..24).contains(&done_before),
        "stopped after {done_before} iterations"
    );
    let out = resume(&stopped, &["--threads", "1"]);
    assert!(
        out.contains(&format!(
            "resuming {} from iteration {done_before}",
            stopped.display()
        )),
        "{out}"
    );

    assert_eq!(training_rows(&stopped), training_rows(&whole));
    let (mut a, mut b) = (eval_rows(&stopped), eval_rows(&whole));
    assert!(
        !a[done_before - 1].is_empty(),
        "the stopped iteration was evaluated"
    );
    a.remove(done_before - 1);
    b.remove(done_before - 1);
    assert_eq!(a, b);
    for file in ["policy.json", "curves.svg", "checkpoint.json"] {
        assert!(stopped.join(file).is_file(), "{file}");
    }
    assert_eq!(
        std::fs::read(stopped.join("policy.json")).unwrap(),
        std::fs::read(whole.join("policy.json")).unwrap(),
        "the same final policy"
    );
    let commands = std::fs::read_to_string(stopped.join("command.txt")).unwrap();
    assert_eq!(
        commands.lines().count(),
        2,
        "both commands recorded: {commands}"
    );
    std::fs::remove_dir_all(&whole).unwrap();
    std::fs::remove_dir_all(&stopped).unwrap();
}

/// `compare` killed outright in the middle of a run (as at a session's end): `--resume`
/// keeps the finished runs, goes on with the killed run from its last checkpoint (every 10
/// iterations), and writes the uninterrupted comparison's curves, bit for bit (timings
/// aside), and the same final policies.
#[cfg(unix)]
#[test]
fn a_killed_compare_resumes_its_running_run_from_its_checkpoint() {
    let args = |dir: &Path| {
        let mut a: Vec<String> = [
            "compare",
            "--env",
            "pendulum",
            "--algos",
            "trpo,ppo",
            "--seeds",
            "1",
            "--steps",
            "60000",
            "--eval-every",
            "5",
            "--threads",
            "1",
            "--run-dir",
        ]
        .map(String::from)
        .to_vec();
        a.push(dir.display().to_string());
        a
    };
    let whole = scratch("compare-whole");
    let (ok, out) = run(binary().args(args(&whole)));
    assert!(ok, "{out}");

    let killed = scratch("compare-killed");
    let child = binary()
        .args(args(&killed))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the binary starts");
    // TRPO's first checkpoint (after 10 of its 60 iterations), then the kill.
    let checkpoint = killed.join("checkpoints").join("trpo-seed1.json");
    let started = std::time::Instant::now();
    while !checkpoint.is_file() {
        assert!(
            started.elapsed().as_secs() < 120,
            "no checkpoint after 2 minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    signal(child.id(), "KILL");
    let mut child = child;
    child.wait().expect("the binary exits");

    let (ok, out) = run(binary().args(args(&killed)).arg("--resume"));
    assert!(ok, "{out}");
    assert!(
        out.contains("going on from its checkpoint after iteration"),
        "{out}"
    );
    let curves = |dir: &Path| rows_with_columns(&dir.join("curves.csv"), |c| !c.contains("Time"));
    assert_eq!(curves(&killed), curves(&whole));
    for policy in ["trpo-seed1.json", "ppo-seed1.json"] {
        assert_eq!(
            std::fs::read(killed.join("policies").join(policy)).unwrap(),
            std::fs::read(whole.join("policies").join(policy)).unwrap(),
            "{policy}"
        );
    }
    assert!(
        !checkpoint.exists(),
        "no checkpoint left once the run finished"
    );
    std::fs::remove_dir_all(&whole).unwrap();
    std::fs::remove_dir_all(&killed).unwrap();
}

/// SIGKILL (no chance to save anything) between two checkpoints of a cassie-stand REINFORCE
/// run: the resumed run drops the rows written after the last checkpoint, does those
/// iterations again, and ends with exactly the uninterrupted run's rows.
#[cfg(all(unix, feature = "mujoco"))]
#[test]
fn a_killed_cassie_run_resumes_from_its_last_checkpoint() {
    let args = [
        "--env",
        "cassie-stand",
        "--algo",
        "reinforce",
        "--steps",
        "9000",
        "--seed",
        "1",
        "--set",
        "reinforce.batch_size=600",
        "--set",
        "reinforce.max_path_length=150",
        "--checkpoint-every",
        "4",
        "--threads",
        "2",
    ];
    let whole = scratch("kill-whole");
    train(&whole, &args);
    let killed = scratch("kill-killed");
    let status = train_and_signal(&killed, &args, 6, "KILL");
    assert!(!status.success());
    let rows_at_kill = training_rows(&killed).len();
    let checkpoint: serde_json::Value =
        serde_json::from_slice(&std::fs::read(killed.join("checkpoint.json")).unwrap()).unwrap();
    let checkpointed = checkpoint["training"]["iteration"].as_u64().unwrap() as usize;
    assert!(
        checkpointed.is_multiple_of(4) && checkpointed <= rows_at_kill,
        "{checkpointed} of {rows_at_kill}"
    );
    resume(&killed, &[]);
    let (a, b) = (
        rows_with_columns(&killed.join("progress.csv"), |c| !c.contains("Time")),
        rows_with_columns(&whole.join("progress.csv"), |c| !c.contains("Time")),
    );
    assert_eq!(a, b);
    // The whole run directory of a Cassie run, drawings included.
    for file in [
        "config.json",
        "command.txt",
        "checkpoint.json",
        "policy.json",
        "curves.svg",
        "stance.svg",
        "stance.anim.svg",
    ] {
        assert!(killed.join(file).is_file(), "{file}");
    }
    assert!(support::is_png(&killed.join("curves.png"), 1000));
    assert!(support::is_png(&killed.join("stance.png"), 400));
    cassie_rl::runner::checkpoint::RunCheckpoint::load(&killed.join("checkpoint.json")).unwrap();
    std::fs::remove_dir_all(&whole).unwrap();
    std::fs::remove_dir_all(&killed).unwrap();
}

/// A finished run trains on with a larger budget; one that has used its budget says so.
#[test]
fn a_finished_run_continues_with_a_larger_budget() {
    let dir = scratch("resume-longer");
    train(
        &dir,
        &[
            "--env",
            "pendulum",
            "--algo",
            "reinforce",
            "--steps",
            "2000",
        ],
    );
    let (ok, out) = run(binary().args(["train", "--resume"]).arg(&dir));
    assert!(
        !ok && out.contains("budget of 2000") && out.contains("--steps"),
        "{out}"
    );
    resume(&dir, &["--steps", "4000"]);
    assert_eq!(training_rows(&dir).len(), 4);
    let config: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("config.json")).unwrap()).unwrap();
    assert_eq!(config["steps"], 4000, "config.json records the new budget");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Truncated, foreign, wrong-version or missing checkpoints, and flags that would change the
/// run: one-line errors naming the file or the flag.
#[test]
fn bad_checkpoints_are_one_line_errors_naming_the_file() {
    let dir = scratch("resume-bad");
    train(
        &dir,
        &[
            "--env",
            "pendulum",
            "--steps",
            "1000",
            "--checkpoint-every",
            "1",
        ],
    );
    let checkpoint = dir.join("checkpoint.json");
    let good = std::fs::read(&checkpoint).unwrap();
    let named = checkpoint.display().to_string();
    let try_resume = || {
        let (ok, out) = run(binary()
            .args(["train", "--resume"])
            .arg(&dir)
            .args(["--steps", "3000"]));
        assert_eq!(out.trim().lines().count(), 1, "one line: {out}");
        assert!(!out.contains("panicked"), "{out}");
        (ok, out)
    };

    std::fs::write(&checkpoint, &good[..good.len() / 2]).unwrap();
    let (ok, out) = try_resume();
    assert!(
        !ok && out.contains(&named) && out.contains("truncated"),
        "{out}"
    );

    std::fs::copy(dir.join("policy.json"), &checkpoint).unwrap();
    let (ok, out) = try_resume();
    assert!(
        !ok && out.contains(&named) && out.contains("not a run checkpoint"),
        "{out}"
    );

    for (version, expected) in [("99", "version 99"), ("1", "older cassie-rl")] {
        let text = String::from_utf8(good.clone())
            .unwrap()
            .replace("\"version\":2", &format!("\"version\":{version}"));
        std::fs::write(&checkpoint, text).unwrap();
        let (ok, out) = try_resume();
        assert!(
            !ok && out.contains(&named) && out.contains(expected),
            "{out}"
        );
    }

    std::fs::remove_file(&checkpoint).unwrap();
    let (ok, out) = try_resume();
    assert!(!ok && out.contains(&named), "{out}");

    std::fs::write(&checkpoint, &good).unwrap();
    let (ok, out) = run(binary()
        .args(["train", "--seed", "3", "--resume"])
        .arg(&dir));
    assert!(
        !ok && out.contains("--seed") && out.contains("--resume"),
        "{out}"
    );
    resume(&dir, &["--steps", "2000"]);
    std::fs::remove_dir_all(&dir).unwrap();
}
