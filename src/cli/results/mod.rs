//! `results`: reruns the experiments behind docs/results.md from the built-in presets and
//! writes each one's tables and figure, stamped with the machine, the build and the date, into
//! docs/results/ (one Markdown file per experiment, and their index, README.md). Each
//! experiment is a `compare` into its own folder of one results directory (and each of its
//! variants a `compare` into a folder of that one), so `--resume` keeps every finished run and
//! goes on with a run stopped midway from its last checkpoint (runs are deterministic, so the
//! tables are the uninterrupted ones).

use std::path::{Path, PathBuf};

use clap::Args;
use rl_runner::EnvCatalog;
use rl_runner::config::RunConfig;
use rl_runner::run_dir::RunDirectory;
use rl_runner::seed_tables::{
    collapse_criterion, final_evaluations, training_course, variants_table,
};

use super::args::positive;
use super::args::{EnvArgs, command_line};
use super::compare::{CompareArgs, compare_config};
use super::experiments::{EXPERIMENTS, Experiment, Table};
use super::output::say;
use super::presets::{PRESETS, QUICK_SETS, QUICK_STEPS};

mod index;
mod policy_tables;
mod stamp;
mod suite_table;

use stamp::Stamp;

type CliResult = Result<(), Box<dyn std::error::Error>>;

/// `results`' flags.
#[derive(Args)]
pub struct ResultsArgs {
    /// The experiments, comma-separated [default: all; `--list` names them].
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    pub only: Vec<String>,
    /// Where the runs go: one folder per experiment (a `compare` run directory).
    #[arg(long, default_value = "runs/results")]
    pub run_dir: PathBuf,
    /// Where the tables go: `<id>.md` per experiment, figures in `img/`.
    #[arg(long, default_value = "docs/results")]
    pub out: PathBuf,
    /// Continue stopped experiments in --run-dir: finished runs are kept.
    #[arg(long)]
    pub resume: bool,
    /// A smoke test in seconds: tiny batches and budgets, two seeds (the numbers mean
    /// nothing; the files say so).
    #[arg(long)]
    pub quick: bool,
    /// Sampler threads per run, and the threads of the tables' evaluations [default: one per
    /// core]; any number gives the same runs and tables.
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub threads: Option<u64>,
    /// List the experiments and exit.
    #[arg(long)]
    pub list: bool,
    /// Rewrite only the index (`<out>/README.md`) and the suite's full table (`<out>/suite.md`
    /// and its block in `<out>/../benchmarks.md`) from the files in --out, and exit (every
    /// other `results` rewrites them after each experiment).
    #[arg(long, conflicts_with_all = ["only", "resume", "quick", "list"])]
    pub index: bool,
}

/// `results`.
pub fn results(args: ResultsArgs, catalog: &EnvCatalog) -> CliResult {
    if args.list {
        for e in &EXPERIMENTS {
            say!("{:<24} {}", e.id, e.title);
        }
        return Ok(());
    }
    if args.index {
        write_index_and_suite_table(&args.out)?;
        return Ok(());
    }
    let chosen = chosen(&args.only)?;
    // The root holds one folder per experiment; an experiment's folder that exists is
    // continued with --resume and refused without it (nothing finished is overwritten).
    let root = if args.run_dir.is_dir() {
        RunDirectory::existing(&args.run_dir)
    } else {
        RunDirectory::create(&args.run_dir, false)?
    };
    root.record_command(&command_line(), true)?;
    std::fs::create_dir_all(args.out.join("img")).map_err(|source| rl_core::RlError::Io {
        path: args.out.display().to_string(),
        source,
    })?;
    // Refused before anything runs: a whole `results` takes hours.
    if !args.resume
        && let Some(dir) = chosen
            .iter()
            .map(|e| args.run_dir.join(e.id))
            .find(|d| d.exists())
    {
        return Err(rl_core::RlError::InvalidConfig(format!(
            "results: {} exists; continue it with --resume, or give another --run-dir",
            dir.display()
        ))
        .into());
    }
    let stamp = Stamp::now();
    for experiment in chosen {
        say!("\n== {}: {} ==", experiment.id, experiment.title);
        let dir = args.run_dir.join(experiment.id);
        let plan = Plan::of(experiment, args.quick);
        run_compare(experiment, &plan, &plan.sets, &dir, &args, catalog)?;
        for variant in experiment.variants {
            if super::interrupt::requested() {
                break;
            }
            let sets = plan.sets_with(variant.sets);
            run_compare(
                experiment,
                &plan,
                &sets,
                &dir.join(variant.id),
                &args,
                catalog,
            )?;
        }
        if super::interrupt::requested() {
            say!(
                "\ninterrupted: finished runs are kept; continue with `cassie-rl results --resume` and the same flags"
            );
            return Ok(());
        }
        let path = write_experiment(experiment, &plan, &dir, &args, &stamp, catalog)?;
        say!("written: {}", path.display());
        write_index_and_suite_table(&args.out)?;
    }
    Ok(())
}

/// The index of `out` and the suite's full table, from the files in `out` (docs/results/README.md
/// and suite.md, and the suite table's block of docs/benchmarks.md).
fn write_index_and_suite_table(out: &Path) -> rl_core::Result<()> {
    let index = index::write_index(out)?;
    say!("written: {}", index.display());
    for path in suite_table::write_suite_table(out)? {
        say!("written: {}", path.display());
    }
    Ok(())
}

/// `compare` of the experiment's algorithms and seeds on its preset with `sets`, into `dir`
/// (continued from its checkpoints with --resume).
fn run_compare(
    experiment: &Experiment,
    plan: &Plan,
    sets: &[String],
    dir: &Path,
    args: &ResultsArgs,
    catalog: &EnvCatalog,
) -> CliResult {
    let compare = CompareArgs {
        env: EnvArgs::default(),
        algos: experiment.algos.to_vec(),
        seeds: plan.seeds.clone(),
        steps: plan.steps,
        eval_every: plan.eval_every,
        eval_episodes: args.quick.then_some(1),
        out: None,
        save_dir: None,
        run_dir: Some(dir.to_path_buf()),
        force: false,
        config: None,
        threads: args.threads,
        set: sets.to_vec(),
        resume: args.resume && dir.is_dir(),
    };
    let config = RunConfig::from_embedded(&PRESETS, experiment.preset)?;
    compare_config(compare, config, catalog)
}

/// What an experiment runs: its own settings, or `--quick`'s over them.
struct Plan {
    seeds: Vec<u64>,
    steps: Option<u64>,
    eval_every: Option<u64>,
    sets: Vec<String>,
    /// `--quick`'s own `--set`s (at the end of `sets`).
    quick_sets: usize,
}

impl Plan {
    /// `sets` with a variant's `more` before --quick's (whose small batches must win).
    fn sets_with(&self, more: &[&str]) -> Vec<String> {
        let (own, quick) = self.sets.split_at(self.sets.len() - self.quick_sets);
        let more = more.iter().map(|s| (*s).to_string());
        own.iter()
            .cloned()
            .chain(more)
            .chain(quick.iter().cloned())
            .collect()
    }

    fn of(experiment: &Experiment, quick: bool) -> Self {
        let mut sets: Vec<String> = experiment.sets.iter().map(|s| (*s).to_string()).collect();
        if !quick {
            return Self {
                seeds: experiment.seeds.to_vec(),
                steps: experiment.steps,
                eval_every: experiment.eval_every,
                sets,
                quick_sets: 0,
            };
        }
        sets.extend(QUICK_SETS.iter().map(|s| (*s).to_string()));
        Self {
            seeds: experiment.seeds.iter().copied().take(2).collect(),
            steps: Some(QUICK_STEPS),
            eval_every: Some(1),
            sets,
            quick_sets: QUICK_SETS.len(),
        }
    }
}

/// The experiments named (all for none), or an error naming the unknown one.
fn chosen(names: &[String]) -> rl_core::Result<Vec<&'static Experiment>> {
    if names.is_empty() {
        return Ok(EXPERIMENTS.iter().collect());
    }
    names
        .iter()
        .map(|name| {
            EXPERIMENTS.iter().find(|e| e.id == name).ok_or_else(|| {
                rl_core::RlError::InvalidConfig(format!(
                    "--only: no experiment {name:?} (the experiments: {})",
                    EXPERIMENTS
                        .iter()
                        .map(|e| e.id)
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
        })
        .collect()
}

/// Writes `<out>/<id>.md` (and the figure into `<out>/img/`) from the experiment's curves.
fn write_experiment(
    experiment: &Experiment,
    plan: &Plan,
    dir: &Path,
    args: &ResultsArgs,
    stamp: &Stamp,
    catalog: &EnvCatalog,
) -> Result<PathBuf, Box<dyn std::error::Error>> {
    let mut points = rl_runner::progress::read_csv(&dir.join("curves.csv"), "")?;
    // Rows in the experiment's order, however its runs were made (a resumed or copied run
    // lands in curves.csv out of turn).
    rl_runner::curve::sort_runs(&mut points, experiment.algos, experiment.seeds);
    let mut text = format!(
        "# {}\n\n{}{}\n\n",
        experiment.title,
        stamp.generated_line(&format!(
            "cargo xtask results --only {}{}",
            experiment.id,
            if args.quick { " --quick" } else { "" }
        )),
        if args.quick {
            " **--quick: a smoke test with tiny batches; these numbers mean nothing.**"
        } else {
            ""
        },
    );
    let algos: Vec<&str> = experiment.algos.iter().map(|a| a.name()).collect();
    let seed_list: Vec<String> = plan.seeds.iter().map(u64::to_string).collect();
    text.push_str(&format!(
        "The same runs by hand: `cargo xtask compare --config configs/{} --algos {} --seeds {}{}{}{}` \
         (runs in `{}`).\n\n",
        experiment.preset,
        algos.join(","),
        seed_list.join(","),
        plan.steps.map_or(String::new(), |s| format!(" --steps {s}")),
        plan.eval_every.map_or(String::new(), |e| format!(" --eval-every {e}")),
        plan.sets
            .iter()
            .map(|s| format!(" --set {}", shell_word(s)))
            .collect::<String>(),
        dir.display(),
    ));
    for table in experiment.tables {
        text.push_str(&match *table {
            Table::FinalEvaluations(reached, by) => final_evaluations(&points, reached, by),
            Table::Summary => {
                rl_runner::suite::markdown(&rl_runner::suite::rows(experiment.id, &points))
            }
            Table::Collapse => collapse_criterion(&points),
            Table::TrainingCourse(iterations) => training_course(&points, iterations),
            Table::Robustness(max_impulse) => policy_tables::robustness_table(
                experiment,
                &plan.seeds,
                dir,
                catalog,
                max_impulse,
                args,
            )?,
            Table::OptionSweep(sweep) => {
                policy_tables::sweep_table(experiment, &plan.seeds, dir, catalog, &sweep, args)?
            }
            Table::Filmstrip { command, every } => policy_tables::filmstrip(
                experiment,
                &plan.seeds,
                dir,
                catalog,
                command,
                every,
                args,
            )?,
            Table::PushTimes { steps, impulses } => policy_tables::push_times(
                experiment,
                &plan.seeds,
                dir,
                catalog,
                (steps, impulses),
                args,
            )?,
            Table::Variants(reached, by) => {
                let mut rows = vec![("the experiment's runs".to_string(), points.clone())];
                let mut legend = String::from(
                    "\nEach variant is the same command with more `--set`s (under --quick, \
                     before its small batches), its runs in the folder of its name:\n\n",
                );
                for v in experiment.variants {
                    let curves = dir.join(v.id).join("curves.csv");
                    rows.push((
                        v.id.to_string(),
                        rl_runner::progress::read_csv(&curves, "")?,
                    ));
                    let sets: String = v
                        .sets
                        .iter()
                        .map(|s| format!(" --set {}", shell_word(s)))
                        .collect();
                    legend.push_str(&format!("- {}: `{}`\n", v.id, sets.trim_start()));
                }
                variants_table(&rows, reached, by) + &legend
            }
        });
        text.push('\n');
    }
    let figure = dir.join("curves.svg");
    if figure.is_file() {
        let copy = |from: &Path, to: PathBuf| -> rl_core::Result<()> {
            let bytes = std::fs::read(from).map_err(|source| rl_core::RlError::Io {
                path: from.display().to_string(),
                source,
            })?;
            rl_runner::run_dir::write_file(&to, &bytes)
        };
        copy(
            &figure,
            args.out.join("img").join(format!("{}.svg", experiment.id)),
        )?;
        let png = figure.with_extension("png");
        if png.is_file() {
            copy(
                &png,
                args.out.join("img").join(format!("{}.png", experiment.id)),
            )?;
        }
        text.push_str(&format!(
            "![Mean-action evaluations, mean and min-max band over seeds{}](img/{}.svg)\n",
            if experiment.variants.is_empty() {
                ""
            } else {
                " (the experiment's own runs, not its variants)"
            },
            experiment.id
        ));
    }
    let path = args.out.join(format!("{}.md", experiment.id));
    rl_runner::run_dir::write_file(&path, text.as_bytes())?;
    Ok(path)
}

/// `word` as a shell reads it back: in single quotes when it holds anything but plain
/// characters (a JSON value, say).
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "._-=/,:+".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rl_runner::{Overrides, RunSettings};

    /// An experiment's preset with its `--set`s and then `more` applied, resolved as
    /// `compare` resolves it.
    fn settings_with(
        id: &str,
        more: &[&str],
        catalog: &EnvCatalog,
    ) -> rl_core::Result<RunSettings> {
        let experiment = EXPERIMENTS.iter().find(|e| e.id == id).unwrap();
        let mut config = RunConfig::from_embedded(&PRESETS, experiment.preset)?;
        let sets: Vec<String> = experiment
            .sets
            .iter()
            .chain(more)
            .map(|s| (*s).to_string())
            .collect();
        super::super::args::apply_sets(&mut config, &sets)?;
        RunSettings::resolve(catalog, &config, &Overrides::default())
    }

    fn settings_of(id: &str, catalog: &EnvCatalog) -> rl_core::Result<RunSettings> {
        settings_with(id, &[], catalog)
    }

    #[test]
    fn every_experiment_and_variant_resolves_with_its_sets() {
        let catalog = EnvCatalog::builtin();
        for experiment in &EXPERIMENTS {
            let config = RunConfig::from_embedded(&PRESETS, experiment.preset).unwrap();
            let name = config.env().name.clone().unwrap_or_default();
            if catalog.get(&name).is_err() {
                continue; // a MuJoCo task in a build without the `mujoco` feature
            }
            let base = match settings_of(experiment.id, &catalog) {
                Ok(settings) => settings,
                Err(e) => panic!("{}: {e}", experiment.id),
            };
            let mut ids = std::collections::HashSet::new();
            let has_table = experiment
                .tables
                .iter()
                .any(|t| matches!(t, Table::Variants(..)));
            assert_eq!(
                has_table,
                !experiment.variants.is_empty(),
                "{}",
                experiment.id
            );
            for v in experiment.variants {
                assert!(ids.insert(v.id), "{}: two variants {}", experiment.id, v.id);
                let plain =
                    v.id.chars()
                        .all(|c| c.is_ascii_alphanumeric() || ".-_".contains(c));
                assert!(
                    plain && !v.id.starts_with('.') && !["policies", "checkpoints"].contains(&v.id),
                    "{}: variant id {:?}",
                    experiment.id,
                    v.id
                );
                match settings_with(experiment.id, v.sets, &catalog) {
                    Ok(settings) => assert_ne!(settings, base, "{}/{}", experiment.id, v.id),
                    Err(e) => panic!("{}/{}: {e}", experiment.id, v.id),
                }
            }
        }
    }

    /// The committed index, suite table and benchmarks.md's block are what the committed
    /// files give: regenerated, not edited by hand (after regenerating an experiment with an
    /// older binary, `cargo xtask results --index` brings them up to date).
    #[test]
    fn the_committed_index_and_suite_table_are_the_ones_the_files_give() {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
        let out = docs.join("results");
        let read = |path: &Path| std::fs::read_to_string(path).unwrap();
        let stale = "stale: run `cargo xtask results --index`";
        assert_eq!(
            read(&out.join(index::INDEX)),
            index::index_text(&out),
            "{stale}"
        );
        assert_eq!(
            read(&out.join(suite_table::SUITE_TABLE)),
            suite_table::suite_table_text(&out),
            "{stale}"
        );
        let page = read(&docs.join("benchmarks.md"));
        assert_eq!(
            suite_table::benchmarks_with_table(&page, &out).as_deref(),
            Some(page.as_str()),
            "{stale}"
        );
    }

    #[test]
    fn every_experiment_names_a_docs_page_that_exists_and_names_its_file() {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
        let mut unread = Vec::new();
        for experiment in &EXPERIMENTS {
            let page = docs.join(experiment.page);
            let text = std::fs::read_to_string(&page)
                .unwrap_or_else(|e| panic!("{}: {}: {e}", experiment.id, page.display()));
            // The page reads the experiment's generated file, so it links or names it.
            if !text.contains(&format!("results/{}.md", experiment.id)) {
                unread.push(format!(
                    "{} names no results/{}.md",
                    experiment.page, experiment.id
                ));
            }
        }
        assert!(unread.is_empty(), "{}", unread.join("\n"));
    }

    /// The walk experiment's TRPO runs are the suite's walk task's: the same preset, seeds,
    /// budget and evaluation schedule (so one's finished runs are the other's;
    /// runs/results/suite-walk took over runs/results/walk's).
    #[test]
    fn the_walk_experiment_runs_the_suite_walk_tasks_trpo_runs() {
        let find = |id: &str| EXPERIMENTS.iter().find(|e| e.id == id).unwrap();
        let (walk, suite) = (find("walk"), find("suite-walk"));
        assert_eq!(walk.preset, suite.preset);
        assert!(walk.algos.contains(&rl_runner::Algorithm::Trpo));
        assert!(suite.algos.contains(&rl_runner::Algorithm::Trpo));
        assert_eq!(walk.seeds, suite.seeds);
        assert!(walk.sets.is_empty() && suite.sets.is_empty());
        let preset = RunConfig::from_embedded(&PRESETS, suite.preset).unwrap();
        let as_usize = |v: Option<u64>| v.map(|v| usize::try_from(v).unwrap());
        assert_eq!(as_usize(walk.steps), preset.steps().unwrap());
        assert_eq!(as_usize(walk.eval_every), preset.eval_every().unwrap());
    }

    #[test]
    fn every_suite_task_has_its_experiment_as_the_suite_runs_it() {
        use rl_runner::Algorithm;
        for task in &crate::cli::suite::TASKS {
            let id = format!("suite-{}", task.name);
            let experiment = EXPERIMENTS
                .iter()
                .find(|e| e.id == id)
                .unwrap_or_else(|| panic!("no experiment {id}"));
            assert_eq!(experiment.preset, task.preset, "{id}");
            assert_eq!(
                experiment.algos,
                [Algorithm::Reinforce, Algorithm::Trpo, Algorithm::Ppo],
                "{id}"
            );
            assert_eq!(experiment.seeds, [0, 1, 2], "{id}");
            assert!(
                experiment.steps.is_none() && experiment.eval_every.is_none(),
                "{id}: the suite runs the preset's budget and evaluations"
            );
            assert!(
                experiment.sets.is_empty() && experiment.variants.is_empty(),
                "{id}"
            );
            assert!(matches!(experiment.tables[0], Table::Summary), "{id}");
        }
    }

    #[test]
    fn the_pendulum_comparison_differs_from_the_preset_in_its_three_sets() {
        let catalog = EnvCatalog::builtin();
        let now = settings_of("pendulum-trpo-seeds", &catalog).unwrap().trpo;
        let before = settings_of("pendulum-trpo-before", &catalog).unwrap().trpo;
        assert_eq!(now.common.advantage.discount, 0.98);
        assert_eq!(before.common.advantage.discount, 0.95);
        assert_eq!(before.common.advantage.gae_lambda, 0.95);
        assert_eq!(
            before.common.policy.exploration,
            rl_core::policy::Exploration::StateDependent { resample_every: 4 }
        );
        let mut undone = before.clone();
        undone.common.advantage = now.common.advantage;
        undone.common.policy.exploration = now.common.policy.exploration;
        assert_eq!(undone, now);
    }

    /// PPO's "before" runs are the preset of 2026-12-22 (gamma 0.97, GAE 0.95, the critic on
    /// raw inputs and targets, a fixed learning rate), and differ from the preset in those
    /// alone; the fixed-rate runs differ in the rate alone.
    #[test]
    fn the_pendulum_ppo_comparisons_differ_from_the_preset_in_their_sets() {
        use rl_runner::Algorithm;
        let catalog = EnvCatalog::builtin();
        let now = settings_of("pendulum-ppo-seeds", &catalog).unwrap();
        let before = settings_of("pendulum-ppo-before", &catalog).unwrap();
        let critic = |s: &rl_runner::RunSettings| match s.baseline_of(Algorithm::Ppo) {
            rl_runner::config::BaselineConfig::Mlp(c) => c.clone(),
            other => panic!("{other:?}"),
        };
        assert!(critic(&now).normalize_inputs && critic(&now).normalize_outputs);
        assert!(!critic(&before).normalize_inputs && !critic(&before).normalize_outputs);
        let mut undone = critic(&before);
        undone.normalize_inputs = true;
        undone.normalize_outputs = true;
        assert_eq!(undone, critic(&now));
        assert_eq!(
            (
                before.ppo.common.advantage.discount,
                before.ppo.common.advantage.gae_lambda
            ),
            (0.97, 0.95)
        );
        assert!(now.ppo.learning_rate_schedule.is_some());
        assert_eq!(before.ppo.learning_rate_schedule, None);
        let mut undone = before.ppo.clone();
        undone.common.advantage = now.ppo.common.advantage;
        undone.learning_rate_schedule = now.ppo.learning_rate_schedule;
        assert_eq!(undone, now.ppo);
        let fixed = settings_of("pendulum-ppo-fixed-rate", &catalog).unwrap();
        assert_eq!(critic(&fixed), critic(&now));
        let mut undone = fixed.ppo.clone();
        assert_eq!(undone.learning_rate_schedule, None);
        undone.learning_rate_schedule = now.ppo.learning_rate_schedule;
        assert_eq!(undone, now.ppo);
    }

    #[test]
    fn settings_are_quoted_for_the_shell_only_when_they_need_it() {
        assert_eq!(shell_word("ppo.epochs=10"), "ppo.epochs=10");
        assert_eq!(
            shell_word(r#"ppo.policy.exploration={"kind":"independent"}"#),
            r#"'ppo.policy.exploration={"kind":"independent"}'"#
        );
        assert_eq!(shell_word(""), "''");
        assert_eq!(shell_word("a='b'"), r#"'a='\''b'\'''"#);
    }
}
