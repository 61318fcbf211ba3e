//! The `cassie-rl` binary end to end on tiny budgets: the run directory of `train`, `plot`,
//! `compare`'s outputs, and bad input as one-line errors.

#![cfg(feature = "cli")]

use std::path::Path;

mod support;
use support::{binary, is_png, is_svg, rows_without_times, run, scratch};
#[cfg(unix)]
use support::{signal, wait_for_rows};

#[test]
fn train_leaves_a_complete_run_directory_and_refuses_to_overwrite_it() {
    let dir = scratch("train");
    let (ok, out) = run(binary()
        .args(["train", "--env", "pendulum", "--steps", "2000", "--run-dir"])
        .arg(&dir));
    assert!(ok, "{out}");
    assert!(
        !out.contains("ETA"),
        "no progress bar without a terminal: {out}"
    );
    for file in [
        "config.json",
        "command.txt",
        "progress.csv",
        "policy.json",
        "curves.svg",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing: {out}");
    }
    let progress = std::fs::read_to_string(dir.join("progress.csv")).unwrap();
    assert!(progress.starts_with("algorithm,env,seed,Iteration,TotalEnvSteps"));
    assert_eq!(
        progress.lines().count(),
        3,
        "a header and two iterations: {progress}"
    );
    assert!(progress.contains("NumTrajs") && progress.contains("LineSearchSteps"));
    assert!(is_svg(&dir.join("curves.svg")));
    assert!(
        is_png(&dir.join("curves.png"), 1000),
        "the figures as PNG too"
    );
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("config.json")).unwrap()).unwrap();
    assert_eq!(config["env"]["name"], "pendulum");
    assert_eq!(config["trpo"]["batch_size"], 1000);
    cassie_rl::core::checkpoint::PolicyCheckpoint::load(dir.join("policy.json")).unwrap();
    let (ok, out) = run(binary()
        .args([
            "evaluate",
            "--env",
            "pendulum",
            "--episodes",
            "3",
            "--checkpoint",
        ])
        .arg(dir.join("policy.json")));
    assert!(
        ok && out.contains("3 episodes: mean return") && out.contains("full length 100%"),
        "{out}"
    );
    // The episodes side by side on threads: the same report, line for line.
    let (ok, threaded) = run(binary()
        .args([
            "evaluate",
            "--env",
            "pendulum",
            "--episodes",
            "3",
            "--threads",
            "3",
            "--checkpoint",
        ])
        .arg(dir.join("policy.json")));
    assert!(ok && threaded == out, "{threaded}\n{out}");
    let (ok, out) = run(binary()
        .args([
            "evaluate",
            "--env",
            "pendulum",
            "--episodes",
            "0",
            "--checkpoint",
        ])
        .arg(dir.join("policy.json")));
    assert!(
        !ok && out.contains("--episodes") && out.contains("must be positive"),
        "{out}"
    );

    let (ok, out) = run(binary()
        .args(["train", "--env", "pendulum", "--steps", "1000", "--run-dir"])
        .arg(&dir));
    assert!(
        !ok && out.contains("not empty") && out.contains(&*dir.to_string_lossy()),
        "{out}"
    );
    let (ok, out) = run(binary()
        .args([
            "train",
            "--env",
            "pendulum",
            "--steps",
            "1000",
            "--force",
            "--run-dir",
        ])
        .arg(&dir));
    assert!(ok, "{out}");

    // The policy knows its env: render draws the pendulum without --env.
    let film = dir.join("film.svg");
    let (ok, out) = run(binary()
        .args(["render", "--every", "50", "--checkpoint"])
        .arg(dir.join("policy.json"))
        .arg("--out")
        .arg(&film));
    assert!(ok && out.contains("pendulum"), "{out}");
    assert!(
        is_svg(&film) && is_png(&film.with_extension("png"), 400),
        "{out}"
    );
    let animation = std::fs::read_to_string(film.with_extension("anim.svg")).unwrap();
    assert_eq!(
        animation.matches("<animate ").count(),
        201,
        "every step of the episode"
    );

    let plot = dir.join("again.svg");
    let (ok, out) = run(binary()
        .args(["plot", "--csv"])
        .arg(dir.join("progress.csv"))
        .arg("--out")
        .arg(&plot));
    assert!(ok, "{out}");
    assert!(
        is_svg(&plot)
            && is_svg(&plot.with_extension("study.svg"))
            && is_png(&plot.with_extension("png"), 1000)
            && is_png(&plot.with_extension("study.png"), 1000),
        "{out}"
    );
    assert!(plot.with_extension("summary.md").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A `compare` of both algorithms on the point mass, two seeds, small enough for a test.
const SMALL_COMPARE: [&str; 9] = [
    "compare",
    "--env",
    "point-mass",
    "--seeds",
    "0,1",
    "--steps",
    "1000",
    "--eval-episodes",
    "2",
];

#[test]
fn compare_writes_curves_summary_and_figures() {
    let dir = scratch("compare");
    let csv = dir.join("curves.csv");
    let (ok, out) = run(binary()
        .args(SMALL_COMPARE)
        .arg("--out")
        .arg(&csv)
        .arg("--save-dir")
        .arg(dir.join("policies")));
    assert!(ok, "{out}");
    assert!(
        csv.is_file()
            && is_svg(&csv.with_extension("svg"))
            && is_svg(&csv.with_extension("study.svg"))
            && is_png(&csv.with_extension("study.png"), 1000)
    );
    let summary = std::fs::read_to_string(csv.with_extension("summary.md")).unwrap();
    assert!(
        summary.contains("| trpo | 0,1 |") && summary.contains("| reinforce | 0,1 |"),
        "{summary}"
    );
    assert!(dir.join("policies/trpo-seed1.json").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `compare --run-dir`: the whole comparison in one folder, refused when it is not empty.
#[test]
fn compare_into_a_run_directory() {
    let dir = scratch("compare-run-dir");
    let compare = |extra: &[&str]| {
        run(binary()
            .args(SMALL_COMPARE)
            .arg("--run-dir")
            .arg(&dir)
            .args(extra))
    };
    let (ok, out) = compare(&[]);
    assert!(ok, "{out}");
    for file in [
        "config.json",
        "command.txt",
        "curves.csv",
        "curves.summary.md",
    ] {
        assert!(dir.join(file).is_file(), "{file}: {out}");
    }
    assert!(is_png(&dir.join("curves.png"), 1000) && is_png(&dir.join("curves.study.png"), 1000));
    assert!(
        dir.join("policies/trpo-seed1.json").is_file()
            && dir.join("policies/reinforce-seed0.json").is_file()
    );
    let (ok, out) = compare(&[]);
    assert!(!ok && out.contains("not empty"), "{out}");
    let (ok, out) = compare(&["--resume"]);
    assert!(ok && out.contains("skipped"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_a_one_line_error_naming_what_was_wrong() {
    let dir = scratch("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let typo = dir.join("typo.json");
    std::fs::write(&typo, r#"{"trpo": {"policy": {"init_sd": 1}}}"#).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "train".into(),
                "--env".into(),
                "pendulum".into(),
                "--steps".into(),
                "0".into(),
            ],
            "'--steps <STEPS>': must be positive, not 0",
        ),
        (
            vec![
                "train".into(),
                "--config".into(),
                typo.display().to_string(),
            ],
            "init_sd",
        ),
        (
            vec!["train".into(), "--config".into(), "/no/such.json".into()],
            "/no/such.json",
        ),
        (
            vec![
                "compare".into(),
                "--env".into(),
                "pendulum".into(),
                "--out".into(),
                dir.join("c.svg").display().to_string(),
            ],
            "give a .csv file",
        ),
        (
            vec![
                "evaluate".into(),
                "--env".into(),
                "pendulum".into(),
                "--checkpoint".into(),
                "/no/policy.json".into(),
            ],
            "/no/policy.json",
        ),
        (
            vec![
                "evaluate".into(),
                "--env".into(),
                "pendulum".into(),
                "--episodes".into(),
                "0".into(),
                "--checkpoint".into(),
                typo.display().to_string(),
            ],
            "--episodes",
        ),
    ];
    for (args, expected) in cases {
        let (ok, out) = run(binary().args(&args));
        assert!(!ok, "{args:?} succeeded: {out}");
        assert!(out.contains(expected), "{args:?}: {out}");
        assert!(!out.contains("panicked"), "{args:?}: {out}");
        assert_eq!(out.trim().lines().count(), 1, "{args:?}: {out}");
    }
    let (ok, out) = run(&mut binary());
    assert!(
        ok && out.contains("Usage"),
        "no subcommand prints help: {out}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Ctrl-C (SIGINT) on a long `train`: the run stops after the iteration in progress,
/// evaluates it, writes its whole run directory (a loadable policy, every finished
/// iteration's row in progress.csv, the curves) and exits with status 130.
#[cfg(unix)]
#[test]
fn sigint_stops_train_cleanly_with_everything_saved() {
    let dir = scratch("sigint");
    let child = binary()
        .args([
            "train",
            "--env",
            "pendulum",
            "--steps",
            "100000000",
            "--threads",
            "1",
            "--run-dir",
        ])
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let progress = dir.join("progress.csv");
    wait_for_rows(&progress, 2);
    signal(child.id(), "INT");
    let out = child.wait_with_output().expect("the binary exits");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let rows = std::fs::read_to_string(&progress).unwrap();
    let iterations = rows.lines().count() - 1;
    assert!(iterations >= 2, "{rows}");
    let last = rows.lines().last().unwrap();
    let eval_column = rows
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "EvalReturn");
    assert!(
        last.split(',')
            .nth(eval_column.unwrap())
            .is_some_and(|eval| !eval.is_empty()),
        "the last iteration is evaluated: {last}"
    );
    let checkpoint = rl_core_checkpoint(&dir.join("policy.json"));
    assert_eq!(checkpoint.iteration, iterations);
    assert!(is_svg(&dir.join("curves.svg")));
}

#[cfg(unix)]
fn rl_core_checkpoint(path: &Path) -> cassie_rl::core::checkpoint::PolicyCheckpoint {
    cassie_rl::core::checkpoint::PolicyCheckpoint::load(path).expect("a loadable checkpoint")
}

/// `--set` changes one field over the config (and names a bad key); `--quiet` prints
/// nothing; a closed stdout (`| head`) neither panics nor stops the run from saving.
#[test]
fn set_quiet_and_a_closed_stdout() {
    let (ok, out) = run(binary().args([
        "train",
        "--env",
        "pendulum",
        "--set",
        "trpo.step_size=0.02",
        "--set",
        "trpo.policy.hidden_sizes=[16, 16]",
        "--print-config",
    ]));
    assert!(ok, "{out}");
    let config: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(config["trpo"]["step_size"], 0.02);
    assert_eq!(config["trpo"]["policy"]["hidden_sizes"][0], 16);
    // An env option set beside `--env` is kept (`--env` picks the env first, then the
    // items apply), with the shorthands or without: README's
    // `--env cassie-stand --set env.action_space=operational-space` once ran torque.
    #[cfg(feature = "mujoco")]
    for (sets, key, value) in [
        (
            &["env.action_space=operational-space"][..],
            "action_space",
            "\"operational-space\"",
        ),
        (&["env.foot_weight=0.5"][..], "foot_weight", "0.5"),
        (
            &["env.foot_weight=0.5", "--action-space", "torque"][..],
            "foot_weight",
            "0.5",
        ),
    ] {
        let (ok, out) = run(binary()
            .args(["train", "--env", "cassie-stand", "--set"])
            .args(sets)
            .arg("--print-config"));
        assert!(ok, "{out}");
        let config: serde_json::Value = serde_json::from_str(&out).expect("JSON");
        assert_eq!(config["env"][key].to_string(), value, "{sets:?}: {out}");
    }
    for (bad, named) in [
        ("trpo.stepsize=0.02", "stepsize"),
        ("tpro.step_size=0.02", "tpro"),
        ("trpo.step_size", "KEY=VALUE"),
    ] {
        let (ok, out) = run(binary().args(["train", "--env", "pendulum", "--set", bad]));
        assert!(!ok && out.contains(named), "--set {bad}: {out}");
        assert_eq!(out.trim().lines().count(), 1, "one line: {out}");
    }

    let dir = scratch("quiet");
    let out = binary()
        .args([
            "train",
            "--env",
            "pendulum",
            "--steps",
            "1000",
            "--quiet",
            "--run-dir",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(dir.join("policy.json").is_file());

    let dir = scratch("closed-stdout");
    let mut child = binary()
        .args(["train", "--env", "pendulum", "--steps", "3000", "--run-dir"])
        .arg(&dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the first line
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(dir.join("policy.json").is_file() && dir.join("curves.svg").is_file());
}

/// `compare --resume` keeps the finished runs of its CSV, runs only the missing ones, and
/// ends with the CSV an uninterrupted compare writes.
#[test]
fn compare_resume_skips_finished_runs_and_matches_an_uninterrupted_compare() {
    let dir = scratch("resume");
    let csv = dir.join("curves.csv");
    let compare = |out: &Path, seeds: &str, resume: bool| {
        let mut cmd = binary();
        cmd.args([
            "compare",
            "--env",
            "pendulum",
            "--algos",
            "trpo",
            "--steps",
            "2000",
            "--seeds",
            seeds,
            "--eval-every",
            "1",
            "--eval-episodes",
            "1",
            "--out",
        ])
        .arg(out);
        if resume {
            cmd.arg("--resume");
        }
        run(&mut cmd)
    };
    let (ok, out) = compare(&csv, "0", false);
    assert!(ok, "{out}");
    let first = std::fs::read_to_string(&csv).unwrap();
    let (ok, out) = compare(&csv, "0,1", true);
    assert!(ok, "{out}");
    assert!(out.contains("trpo seed 0: finished"), "{out}");
    let resumed = std::fs::read_to_string(&csv).unwrap();
    assert!(
        resumed.starts_with(&first),
        "the finished run's rows are kept as they were"
    );
    let fresh = dir.join("fresh.csv");
    let (ok, out) = compare(&fresh, "0,1", false);
    assert!(ok, "{out}");
    assert_eq!(rows_without_times(&csv), rows_without_times(&fresh));
}

/// A run directory of `train` on the point mass for 1000 steps (seconds), in a fresh
/// scratch folder `name`.
fn trained_point_mass(name: &str) -> std::path::PathBuf {
    let dir = scratch(name);
    let (ok, out) = run(binary()
        .args([
            "train",
            "--env",
            "point-mass",
            "--steps",
            "1000",
            "--run-dir",
        ])
        .arg(&dir));
    assert!(ok, "{out}");
    dir
}

/// A checkpoint from `train` records its env: `evaluate` needs no `--env`, and the flags
/// still win.
#[test]
fn evaluate_finds_the_env_in_the_checkpoint() {
    let dir = trained_point_mass("trained-on");
    let policy = dir.join("policy.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&policy).unwrap()).unwrap();
    assert_eq!(json["env"]["name"], "point-mass");
    let (ok, out) = run(binary()
        .args(["evaluate", "--episodes", "2", "--checkpoint"])
        .arg(&policy));
    assert!(ok, "evaluated on the recorded point mass: {out}");
    let (ok, out) = run(binary()
        .args([
            "evaluate",
            "--env",
            "pendulum",
            "--episodes",
            "2",
            "--checkpoint",
        ])
        .arg(&policy));
    assert!(!ok && out.contains("observation"), "the flag wins: {out}");
}

/// `evaluate --sampled` plays the policy with its training noise: not the mean's episodes,
/// and the same ones each time.
#[test]
fn evaluate_sampled_plays_the_exploring_policy_the_same_each_time() {
    let dir = trained_point_mass("sampled");
    let evaluate = |extra: &[&str]| {
        let (ok, out) = run(binary()
            .args(["evaluate", "--episodes", "3", "--checkpoint"])
            .arg(dir.join("policy.json"))
            .args(extra));
        assert!(ok, "{extra:?}: {out}");
        out
    };
    let (mean, sampled) = (evaluate(&[]), evaluate(&["--sampled"]));
    assert!(sampled.contains("sampled actions"), "{sampled}");
    assert!(!mean.contains("sampled actions"), "{mean}");
    let returns = |out: &str| {
        out.lines()
            .filter(|l| l.contains("episodes: mean return"))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    assert_ne!(
        returns(&mean),
        returns(&sampled),
        "the noise changed nothing"
    );
    assert_eq!(returns(&sampled), returns(&evaluate(&["--sampled"])));
}

/// A run's checkpoint.json evaluates as its policy.json does (the final checkpoint holds
/// the final policy).
#[test]
fn a_run_checkpoint_evaluates_as_its_policy() {
    let dir = trained_point_mass("checkpoint-policy");
    let evaluate = |file: &str| {
        let (ok, out) = run(binary()
            .args(["evaluate", "--episodes", "3", "--checkpoint"])
            .arg(dir.join(file)));
        assert!(ok, "{file}: {out}");
        out.lines()
            .filter(|l| l.contains("mean"))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    let summary = evaluate("policy.json");
    assert!(!summary.is_empty());
    assert_eq!(summary, evaluate("checkpoint.json"));
}

/// `sweep` evaluates a policy at each value of an env option (cassie-walk's command) and
/// draws the metric against it, refusing a value the env does not take and a metric it
/// does not measure.
#[cfg(feature = "mujoco")]
#[test]
fn sweep_evaluates_at_each_value_of_an_option_and_draws_it() {
    let dir = scratch("sweep");
    let (ok, out) = run(binary()
        .args([
            "train",
            "--env",
            "cassie-walk",
            "--steps",
            "400",
            "--eval-every",
            "100",
        ])
        .args([
            "--set",
            "trpo.batch_size=400",
            "--set",
            "trpo.max_path_length=200",
        ])
        .arg("--run-dir")
        .arg(&dir));
    assert!(ok, "{out}");
    let figure = dir.join("speeds.svg");
    let sweep = |values: &str, metric: &str| {
        run(binary()
            .args([
                "sweep",
                "--option",
                "command",
                "--values",
                values,
                "--episodes",
                "2",
            ])
            .args(["--metric", metric, "--diagonal", "--out"])
            .arg(&figure)
            .arg("--checkpoint")
            .arg(dir.join("policy.json")))
    };
    let (ok, out) = sweep("0.5,1.0", "ForwardSpeed");
    assert!(ok, "{out}");
    let rows = out
        .lines()
        .filter(|l| l.trim_start().starts_with("0.5") || l.trim_start().starts_with('1'))
        .count();
    assert_eq!(rows, 2, "{out}");
    assert!(
        is_svg(&figure) && is_png(&figure.with_extension("png"), 600),
        "{out}"
    );
    let (ok, out) = sweep("5", "ForwardSpeed");
    assert!(!ok && out.contains("command = 5"), "{out}");
    let (ok, out) = sweep("0.5", "Speed");
    assert!(!ok && out.contains("no Speed"), "{out}");
}

/// `results --quick` reruns an experiment into its folder and writes its stamped table;
/// the same again is refused (nothing finished is overwritten) and `--resume` rewrites the
/// table from the finished runs without training again.
#[test]
fn results_quick_writes_a_stamped_table_and_resumes_without_rerunning() {
    let dir = scratch("results");
    let (runs, out) = (dir.join("runs"), dir.join("docs"));
    let results = |extra: &[&str]| {
        run(binary()
            .args(["results", "--quick", "--only", "pendulum", "--threads", "1"])
            .args(extra)
            .arg("--run-dir")
            .arg(&runs)
            .arg("--out")
            .arg(&out))
    };
    let (ok, log) = results(&[]);
    assert!(ok, "{log}");
    let table = std::fs::read_to_string(out.join("pendulum.md")).unwrap();
    for needed in [
        "# Pendulum-v1",
        "Generated by `cargo xtask results --only pendulum --quick`",
        "mean nothing",
        "| ppo | 0 |",
        "| trpo | 1 |",
        "img/pendulum.svg",
    ] {
        assert!(table.contains(needed), "{needed}: {table}");
    }
    assert!(is_svg(&out.join("img/pendulum.svg")));
    let (ok, log) = results(&[]);
    assert!(!ok && log.contains("--resume"), "{log}");
    let curves = runs.join("pendulum/curves.csv");
    let before = std::fs::read_to_string(&curves).unwrap();
    std::fs::remove_file(out.join("pendulum.md")).unwrap();
    let (ok, log) = results(&["--resume"]);
    assert!(ok, "{log}");
    assert_eq!(std::fs::read_to_string(&curves).unwrap(), before);
    assert_eq!(
        std::fs::read_to_string(out.join("pendulum.md")).unwrap(),
        table
    );
}

/// The row of experiment `id` in the index of the generated files (docs/results/README.md).
fn index_row(index: &str, id: &str) -> String {
    index
        .lines()
        .find(|l| l.starts_with(&format!("| `{id}` |")))
        .unwrap_or_else(|| panic!("{id}: {index}"))
        .to_string()
}

/// `results --index` also rewrites the suite's full table from the suite files in --out
/// (their summary rows, in the suite's order; the missing tasks named) into suite.md and,
/// where --out is docs/results, between the markers of docs/benchmarks.md (the rest of the
/// page kept).
#[test]
fn results_index_writes_the_suite_table_into_the_benchmarks_page() {
    let docs = scratch("results-suite-table").join("docs");
    let out = docs.join("results");
    std::fs::create_dir_all(&out).unwrap();
    let head = "| task | algorithm | seeds | final policy succeeds | ever succeeded | env steps to first success (median) | wall s to first success (median) | final eval return | final metrics (mean) |\n|---|---|---:|---:|---:|---:|---:|---:|---|\n";
    let row = "| suite-stand-torque | trpo | 3 | 2/3 | 3/3 | 1217k | 507 | 980.8 +- 14.4 | HeightError 0.0324 |";
    std::fs::write(
        out.join("suite-stand-torque.md"),
        format!(
            "# t\n\nGenerated by `x` on M, build 0.1.0 (b33fbfe), 2026-12-24.\n\n{head}{row}\n\n| other | table |\n"
        ),
    )
    .unwrap();
    let begin = "<!-- the suite table, written by `cargo xtask results`: do not edit -->";
    let end = "<!-- end of the suite table -->";
    std::fs::write(
        docs.join("benchmarks.md"),
        format!("# B\n\nbefore\n\n{begin}\nold rows\n{end}\n\nafter\n"),
    )
    .unwrap();
    let (ok, log) = run(binary().args(["results", "--index", "--out"]).arg(&out));
    assert!(ok, "{log}");
    let suite = std::fs::read_to_string(out.join("suite.md")).unwrap();
    for needed in [
        format!("{head}{row}\n\n"),
        "[suite-stand-torque.md](suite-stand-torque.md) (build 0.1.0 (b33fbfe), 2026-12-24)"
            .to_string(),
        "Not generated yet: `suite-stand-operational-space`, `suite-stand-pushed`, \
         `suite-stand-torque-pushed`, `suite-walk`"
            .to_string(),
    ] {
        assert!(suite.contains(&needed), "{needed}: {suite}");
    }
    assert!(!suite.contains("| other | table |"), "{suite}");
    let page = std::fs::read_to_string(docs.join("benchmarks.md")).unwrap();
    assert!(
        page.starts_with(&format!("# B\n\nbefore\n\n{begin}\n{head}{row}\n"))
            && page.ends_with(&format!("{end}\n\nafter\n"))
            && page.contains("[suite-stand-torque.md](results/suite-stand-torque.md)")
            && !page.contains("old rows"),
        "{page}"
    );
}

/// `results --index` rewrites the index of the generated files from what is in --out: a
/// stamped file with its build and date, a file without a stamp said so, the rest not yet.
#[test]
fn results_index_lists_each_generated_file_with_its_build() {
    let dir = scratch("results-index");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("walk.md"),
        "# walk\n\nGenerated by `cargo xtask results --only walk` on AMD EPYC, 2 cores, build 0.1.0 (d0b5636), 2026-12-23.\n",
    )
    .unwrap();
    std::fs::write(dir.join("hopper.md"), "# typed by hand\n").unwrap();
    let (ok, log) = run(binary().args(["results", "--index", "--out"]).arg(&dir));
    assert!(ok, "{log}");
    let index = std::fs::read_to_string(dir.join("README.md")).unwrap();
    let row = |id: &str| index_row(&index, id);
    assert!(
        row("walk").contains("| [walk.md](walk.md): build 0.1.0 (d0b5636), 2026-12-23 | [findings/walk.md](../findings/walk.md) |"),
        "{}",
        row("walk")
    );
    assert!(
        row("hopper").contains("[hopper.md](hopper.md): no stamp"),
        "{}",
        row("hopper")
    );
    assert!(
        row("pendulum").contains("| not yet |"),
        "{}",
        row("pendulum")
    );
    // Only the index: --index with an experiment is refused.
    let (ok, log) = run(binary()
        .args(["results", "--index", "--only", "walk", "--out"])
        .arg(&dir));
    assert!(!ok && log.contains("--index"), "{log}");
}

/// An experiment with variants runs each variant into its own folder and writes a row per
/// variant (the experiment's own runs first) with the `--set`s that make each one.
#[test]
fn results_quick_writes_a_row_per_variant() {
    let dir = scratch("results-variants");
    let (ok, log) = run(binary()
        .args([
            "results",
            "--quick",
            "--only",
            "pendulum-ppo-variants",
            "--threads",
            "1",
        ])
        .arg("--run-dir")
        .arg(dir.join("runs"))
        .arg("--out")
        .arg(dir.join("docs")));
    assert!(ok, "{log}");
    let table = std::fs::read_to_string(dir.join("docs/pendulum-ppo-variants.md")).unwrap();
    for needed in [
        "| variant | algorithm | final evaluation per seed | mean |",
        "| the experiment's runs | ppo | ",
        "| before-2026-12-23 | ppo | ",
        "| entropy-0.02 | ppo | ",
        "- before-2026-12-23: `--set ppo.advantage.discount=0.97 --set ppo.advantage.gae_lambda=0.95 --set ppo.baseline.normalize_inputs=false --set ppo.baseline.normalize_outputs=false --set ppo.learning_rate_schedule=null`",
        r#"--set 'ppo.policy.exploration={"kind":"state_dependent","resample_every":8}'"#,
    ] {
        assert!(table.contains(needed), "{needed}: {table}");
    }
    let variant = dir.join("runs/pendulum-ppo-variants/before-2026-12-23");
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(variant.join("config.json")).unwrap())
            .unwrap();
    let advantage = &config["ppo"]["advantage"];
    assert_eq!(
        (
            advantage["discount"].as_f64(),
            advantage["gae_lambda"].as_f64()
        ),
        (Some(0.97), Some(0.95))
    );
    let critic = &config["algorithm_baselines"]["ppo"];
    assert_eq!(
        (
            critic["normalize_inputs"].as_bool(),
            critic["normalize_outputs"].as_bool()
        ),
        (Some(false), Some(false))
    );
    assert!(variant.join("curves.csv").is_file());
    // --quick's small batches win over a variant's own batch size.
    let larger = dir.join("runs/pendulum-ppo-variants/batch-1024");
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(larger.join("config.json")).unwrap())
            .unwrap();
    assert_eq!(config["ppo"]["batch_size"].as_u64(), Some(400));
}

/// The Cassie experiments' own tables: the robustness sweep of every final policy (a row
/// per seed, both push directions) and its pushes at other times, the training course of the study's settings, and the
/// walk's option sweeps (a row per policy and command, the first seed's speed figure) and
/// its filmstrip.
#[cfg(feature = "mujoco")]
#[test]
fn results_quick_writes_robustness_and_training_course_tables() {
    let dir = scratch("results-cassie");
    let (ok, log) = run(binary()
        .args([
            "results",
            "--quick",
            "--only",
            "pushed,study-torque,walk",
            "--threads",
            "1",
        ])
        .arg("--run-dir")
        .arg(dir.join("runs"))
        .arg("--out")
        .arg(dir.join("docs")));
    assert!(ok, "{log}");
    let pushed = std::fs::read_to_string(dir.join("docs/pushed.md")).unwrap();
    for needed in [
        "Robustness of the final policies",
        "| policy | as trained (noise 1x): full length, HeightError | noise 10x | noise 100x |",
        "| trpo seed 0 |",
        "| trpo seed 1 |",
        "for I = +8 / +4 / -2 / -4 N s",
        "| policy | step 100 | step 400 | step 700 |",
    ] {
        assert!(pushed.contains(needed), "{needed}: {pushed}");
    }
    let study = std::fs::read_to_string(dir.join("docs/study-torque.md")).unwrap();
    assert!(
        study
            .contains("| algorithm | seed | exploring return, iteration 0 / 20 / 40 / 60 / last |")
            && study.contains("| trpo | 0 | "),
        "{study}"
    );
    let walk = std::fs::read_to_string(dir.join("docs/walk.md")).unwrap();
    for needed in [
        "| policy | command | full length | return | ForwardSpeed |",
        "| trpo seed 0 | 0.5 |",
        "| trpo seed 1 | 1 |",
        "| trpo seed 1 | 1.2 |",
        "](img/walk-command.svg)",
        "](img/walk-episode.svg)",
    ] {
        assert!(walk.contains(needed), "{needed}: {walk}");
    }
    for figure in [
        "walk-command.svg",
        "walk-episode.svg",
        "walk-episode.anim.svg",
    ] {
        assert!(dir.join("docs/img").join(figure).is_file(), "{figure}");
    }
    // The index: what was written with its stamp, the rest not yet.
    let index = std::fs::read_to_string(dir.join("docs/README.md")).unwrap();
    let row = |id: &str| index_row(&index, id);
    for id in ["pushed", "study-torque", "walk"] {
        assert!(
            row(id).contains(&format!("[{id}.md]({id}.md): build ")),
            "{}",
            row(id)
        );
    }
    assert!(row("hopper").contains("| not yet |"), "{}", row("hopper"));
}

#[cfg(feature = "mujoco")]
#[test]
fn suite_quick_writes_its_table_and_resumes_without_rerunning() {
    let dir = scratch("suite");
    let suite = |extra: &[&str]| {
        run(binary()
            .args([
                "suite",
                "--quick",
                "--tasks",
                "stand-operational-space,stand-torque",
                "--algos",
                "trpo,ppo",
                "--seeds",
                "0",
                "--threads",
                "1",
                "--run-dir",
            ])
            .arg(&dir)
            .args(extra))
    };
    let (ok, out) = suite(&[]);
    assert!(ok, "{out}");
    let table = std::fs::read_to_string(dir.join("suite.md")).unwrap();
    for row in [
        "| stand-operational-space | trpo | 1 |",
        "| stand-operational-space | ppo | 1 |",
        "| stand-torque | trpo | 1 |",
        "| stand-torque | ppo | 1 |",
    ] {
        assert!(table.contains(row), "{row}: {table}");
    }
    for file in [
        "command.txt",
        "stand-torque/curves.csv",
        "stand-torque/curves.svg",
        "stand-operational-space/policies/ppo-seed0.json",
    ] {
        assert!(dir.join(file).is_file(), "{file}: {out}");
    }
    let (ok, out) = suite(&[]);
    assert!(!ok && out.contains("--resume"), "{out}");
    let (ok, out) = suite(&["--resume"]);
    assert!(ok && out.matches("skipped").count() == 4, "{out}");
    assert_eq!(
        std::fs::read_to_string(dir.join("suite.md")).unwrap(),
        table,
        "a resumed suite writes the same table"
    );
    let (ok, out) = run(binary().args(["suite", "--tasks", "jump", "--quick"]));
    assert!(!ok && out.contains("no suite task \"jump\""), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--version` names the build as `results` stamps it: the package version, then `git
/// describe` of the tree it was built from, whose hash is the checkout's HEAD (where git
/// reads the checkout; a packaged crate, or a git that refuses the directory, gives the
/// version alone).
#[test]
fn version_names_the_build_it_was_made_from() {
    let (ok, out) = run(binary().arg("--version"));
    assert!(ok, "{out}");
    let line = out.trim();
    let version = concat!("cassie-rl ", env!("CARGO_PKG_VERSION"));
    assert!(line.starts_with(version), "{line}");
    let head = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let Some(head) = head else {
        assert_eq!(line, version, "no git here, so no describe: {line}");
        return;
    };
    let describe = line
        .strip_prefix(version)
        .and_then(|rest| rest.strip_prefix(" ("))
        .and_then(|rest| rest.strip_suffix(')'))
        .unwrap_or_else(|| panic!("no (git describe) after the version: {line}"));
    // `fabdc75`, or `v0.2-3-gfabdc75` once tagged (`--long`), `-dirty` with changes.
    let describe = describe.trim_end_matches("-dirty");
    let hash = describe.rsplit("-g").next().unwrap_or_default();
    assert!(
        hash.len() >= 7 && head.starts_with(hash),
        "{line} is not of HEAD {head}"
    );
}
