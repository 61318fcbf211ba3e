//! The faults a new user ran into (issue #19), each through the binary: runs are told apart
//! in plots, sizes are checked before the first step, a second signal stops at once,
//! `compare --resume` refuses other settings, output paths never panic, `--force` clears the
//! old run's files, and the small things (flags, hints, quoting).

#![cfg(feature = "cli")]

mod support;
use support::{binary, run, scratch};

const TINY: [&str; 6] = [
    "--env",
    "pendulum",
    "--steps",
    "400",
    "--set",
    "trpo.batch_size=200",
];

fn train_into(dir: &std::path::Path, extra: &[&str]) -> String {
    let (ok, out) = run(binary()
        .arg("train")
        .args(TINY)
        .args(["--threads", "1", "--run-dir"])
        .arg(dir)
        .args(extra));
    assert!(ok, "{out}");
    out
}

#[test]
fn plot_tells_apart_runs_of_the_same_algorithm_and_seed_by_their_directory() {
    let root = scratch("plot-apart");
    let (a, b) = (root.join("first"), root.join("second"));
    train_into(&a, &[]);
    train_into(&b, &["--set", "trpo.step_size=0.02"]);
    let out_svg = root.join("both.svg");
    let (ok, out) = run(binary()
        .args(["plot", "--csv"])
        .arg(a.join("progress.csv"))
        .arg(b.join("progress.csv"))
        .arg("--out")
        .arg(&out_svg));
    assert!(ok, "{out}");
    let summary = std::fs::read_to_string(out_svg.with_extension("summary.md")).unwrap();
    assert!(
        summary.contains("| trpo (first) | 0 |") && summary.contains("| trpo (second) | 0 |"),
        "{summary}"
    );
    let svg = std::fs::read_to_string(&out_svg).unwrap();
    assert!(
        svg.contains("trpo (first): mean of 1 seed"),
        "the legend names each run"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_batch_beyond_the_budget_or_memory_is_refused_before_the_first_step() {
    let dir = scratch("huge-batch");
    for (steps, expected) in [("2000", "budget of 2000"), ("2000000000000", "GiB")] {
        let (ok, out) = run(binary()
            .args([
                "train",
                "--env",
                "pendulum",
                "--set",
                "trpo.batch_size=1000000000000",
            ])
            .args(["--steps", steps, "--run-dir"])
            .arg(&dir));
        assert!(
            !ok && out.contains("trpo.batch_size") && out.contains(expected),
            "{out}"
        );
        assert_eq!(out.trim().lines().count(), 1, "{out}");
        assert!(!dir.exists(), "nothing is written: {out}");
    }
}

/// A first iteration that takes long: the first SIGTERM asks to stop after it, the second
/// exits at once, and no half-written checkpoint is left.
#[cfg(unix)]
#[test]
fn a_second_signal_stops_at_once() {
    let dir = scratch("second-signal");
    let child = binary()
        .args([
            "train",
            "--env",
            "pendulum",
            "--steps",
            "4000000",
            "--threads",
            "1",
        ])
        .args(["--set", "trpo.batch_size=2000000", "--run-dir"])
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary starts");
    // Sampling the first batch of two million steps takes seconds.
    while !dir.join("config.json").is_file() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let start = std::time::Instant::now();
    support::signal(child.id(), "TERM");
    std::thread::sleep(std::time::Duration::from_millis(200));
    support::signal(child.id(), "TERM");
    let out = child.wait_with_output().expect("the binary exits");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("exiting now"), "{stderr}");
    assert!(start.elapsed().as_secs_f64() < 5.0, "it stopped at once");
    assert!(
        !dir.join("checkpoint.json").exists(),
        "no checkpoint was due yet"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compare_resume_with_other_settings_is_refused_and_keeps_the_results() {
    let dir = scratch("compare-other");
    let compare = |env: &str, steps: &str, extra: &[&str]| {
        run(binary()
            .args([
                "compare",
                "--algos",
                "trpo",
                "--seeds",
                "0",
                "--threads",
                "1",
            ])
            .args([
                "--env",
                env,
                "--steps",
                steps,
                "--set",
                "trpo.batch_size=200",
            ])
            .arg("--run-dir")
            .arg(&dir)
            .args(extra))
    };
    let (ok, out) = compare("pendulum", "400", &[]);
    assert!(ok, "{out}");
    let before = std::fs::read(dir.join("curves.csv")).unwrap();
    for (env, steps) in [("pendulum", "600"), ("point-mass", "400")] {
        let (ok, out) = compare(env, steps, &["--resume"]);
        assert!(
            !ok && out.contains("compare --resume") && out.contains("other settings"),
            "{out}"
        );
        assert_eq!(out.trim().lines().count(), 1, "{out}");
        assert_eq!(std::fs::read(dir.join("curves.csv")).unwrap(), before);
    }
    let (ok, out) = compare("pendulum", "400", &["--resume"]);
    assert!(ok && out.contains("skipped"), "{out}");
    // The same with --out instead of a run directory: the settings are kept beside the CSV.
    let csv = dir.join("alone.csv");
    let alone = |steps: &str| {
        run(binary()
            .args([
                "compare",
                "--algos",
                "trpo",
                "--seeds",
                "0",
                "--threads",
                "1",
                "--resume",
            ])
            .args([
                "--env",
                "pendulum",
                "--steps",
                steps,
                "--set",
                "trpo.batch_size=200",
            ])
            .arg("--out")
            .arg(&csv))
    };
    assert!(alone("400").0);
    assert!(dir.join("alone.config.json").is_file());
    let before = std::fs::read(&csv).unwrap();
    let (ok, out) = alone("600");
    assert!(!ok && out.contains("other settings"), "{out}");
    assert_eq!(std::fs::read(&csv).unwrap(), before);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn output_to_a_closed_or_full_stdout_never_panics() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = binary()
        .args(["train", "--env", "pendulum", "--print-config"])
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !stderr.contains("panicked"),
        "{stderr}"
    );
    let mut child = binary()
        .args(["train", "--env", "pendulum", "--print-config"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // `| head -c0`
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn force_clears_the_old_runs_files_and_nothing_else() {
    let dir = scratch("force");
    train_into(&dir, &[]);
    std::fs::write(dir.join("stance.svg"), "an old Cassie run's picture").unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    train_into(&dir, &["--force"]);
    assert!(
        !dir.join("stance.svg").exists(),
        "the old run's figure is gone"
    );
    assert!(dir.join("swing-up.svg").is_file() && dir.join("policy.json").is_file());
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn small_things_a_new_user_tripped_over() {
    let dir = scratch("small");
    train_into(&dir, &["--set", "trpo.policy.hidden_sizes=[8, 8]"]);
    // command.txt reads back in a shell.
    let command = std::fs::read_to_string(dir.join("command.txt")).unwrap();
    assert!(
        command.contains("'trpo.policy.hidden_sizes=[8, 8]'"),
        "{command}"
    );
    // The seeds parse as the help shows them, and space-separated.
    let (_, help) = run(binary().args(["compare", "--help"]));
    assert!(help.contains("[default: 0,1,2]"), "{help}");
    let (ok, out) = run(binary()
        .args([
            "compare",
            "--algos",
            "trpo",
            "--seeds",
            "0",
            "1",
            "--threads",
            "1",
        ])
        .args(TINY)
        .arg("--out")
        .arg(dir.join("c.csv")));
    assert!(ok && out.contains("over seeds [0, 1]"), "{out}");
    // A negative count names the flag.
    let (ok, out) = run(binary().args(["train", "--env", "pendulum", "--steps", "-5"]));
    assert!(
        !ok && out.contains("--steps") && out.contains("must be positive, not -5"),
        "{out}"
    );
    assert_eq!(out.trim().lines().count(), 1, "{out}");
    // A run checkpoint given to evaluate is evaluated as the run's latest policy.
    let (ok, out) = run(binary()
        .args(["evaluate", "--checkpoint"])
        .arg(dir.join("checkpoint.json")));
    assert!(ok && out.contains("mean return"), "{out}");
    // A filmstrip of thousands of frames is refused with what would work.
    let (ok, out) = run(binary()
        .args(["render", "--every", "1", "--checkpoint"])
        .arg(dir.join("policy.json"))
        .arg("--out")
        .arg(dir.join("film.svg")));
    assert!(!ok && out.contains("--every 6 or more"), "{out}");
    let (ok, out) = run(binary()
        .args(["render", "--every", "0", "--checkpoint"])
        .arg(dir.join("policy.json")));
    assert!(!ok && out.contains("must be positive"), "{out}");
    // The catalog lists its envs.
    let (ok, out) = run(binary().arg("envs"));
    assert!(
        ok && out.contains("pendulum") && out.contains("cassie-stand"),
        "{out}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
