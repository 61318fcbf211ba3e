//! The tables `results` makes by evaluating an experiment's final policies (in its run
//! directory's `policies/`, and its variants'): `robustness`' sweep, an option sweep, a filmstrip.

use std::path::Path;

use rl_runner::EnvCatalog;
use rl_runner::robustness::{RobustnessReport, Sweep};

use super::ResultsArgs;
use crate::cli::args::{EnvArgs, load_policy, threads_or_cores};
use crate::cli::experiments::{Experiment, SweepTable};
use crate::cli::output::say;

/// A final policy of the experiment (in its run directory's `policies/`) with the env it was
/// trained on.
struct FinalPolicy {
    /// `trpo seed 0`.
    label: String,
    policy: rl_core::GaussianMlpPolicy,
    env: rl_runner::spec::EnvChoice,
}

/// The experiment's final policies, algorithm by algorithm, seed by seed, then its
/// variants' the same way (labelled `trpo seed 0, <variant>`).
fn final_policies(
    experiment: &Experiment,
    seeds: &[u64],
    dir: &Path,
    catalog: &EnvCatalog,
) -> Result<Vec<FinalPolicy>, Box<dyn std::error::Error>> {
    let own = std::iter::once((String::new(), dir.to_path_buf()));
    let variants = experiment
        .variants
        .iter()
        .map(|v| (format!(", {}", v.id), dir.join(v.id)));
    let mut policies = Vec::new();
    for (suffix, folder) in own.chain(variants) {
        for algo in experiment.algos {
            for seed in seeds {
                let path = folder
                    .join("policies")
                    .join(format!("{}-seed{seed}.json", algo.name()));
                let (policy, trained_on) = load_policy(catalog, &path)?;
                let env = EnvArgs::default().over(catalog, trained_on.as_ref())?;
                policies.push(FinalPolicy {
                    label: format!("{} seed {seed}{suffix}", algo.name()),
                    policy,
                    env,
                });
            }
        }
    }
    Ok(policies)
}

/// `robustness`' sweep of every final policy of the experiment, on the env each was trained
/// on, one row per policy.
pub fn robustness_table(
    experiment: &Experiment,
    seeds: &[u64],
    dir: &Path,
    catalog: &EnvCatalog,
    max_impulse: f64,
    args: &ResultsArgs,
) -> Result<String, Box<dyn std::error::Error>> {
    let quick = args.quick;
    let sweep = Sweep {
        episodes: if quick { 1 } else { 10 },
        seed: 0,
        noise_scales: rl_runner::robustness::NOISE_SCALES.to_vec(),
        push_step: 200,
        max_impulse,
        impulse_step: 2.0,
        threads: threads_or_cores(args.threads),
    };
    let mut text = format!(
        "Robustness of the final policies (`cargo xtask robustness --checkpoint P --max-impulse \
         {max_impulse}{}`: {} episodes per setting, survived when {:.0} % run full length):\n\n",
        if quick { " --episodes 1" } else { "" },
        sweep.episodes,
        100.0 * rl_runner::robustness::SURVIVAL_FRACTION
    );
    for (i, f) in final_policies(experiment, seeds, dir, catalog)?
        .iter()
        .enumerate()
    {
        let entry = catalog.get(&f.env.name)?;
        say!("robustness of {} ...", f.label);
        let report = rl_runner::robustness::measure(entry, &f.env.options, &f.policy, &sweep)?;
        if i == 0 {
            let metric = entry.metrics().first().map(|m| m.name);
            text.push_str(&RobustnessReport::markdown_head(&sweep, metric));
        }
        text.push_str(&report.markdown_row(&f.label, &sweep));
    }
    Ok(text)
}

/// `sweep`'s evaluation of every final policy at each value of one env option: a row per
/// policy and value (full length, return, every metric's mean, the env's success criterion),
/// and the first policy's figure when the table asks for one.
pub fn sweep_table(
    experiment: &Experiment,
    seeds: &[u64],
    dir: &Path,
    catalog: &EnvCatalog,
    table: &SweepTable,
    args: &ResultsArgs,
) -> Result<String, Box<dyn std::error::Error>> {
    let episodes = if args.quick { 1 } else { table.episodes };
    let sweep = rl_runner::option_sweep::OptionSweep {
        key: table.key.to_string(),
        values: table.values.to_vec(),
        episodes,
        seed: 0,
        threads: threads_or_cores(args.threads),
    };
    let values: Vec<String> = table.values.iter().map(f64::to_string).collect();
    let mut text = format!(
        "The final policies at {} = {} (`cargo xtask sweep --checkpoint P --option {} \
         --values {} --episodes {episodes}`):\n\n",
        table.key,
        values.join(", "),
        table.key,
        values.join(","),
    );
    let (mut criterion, mut figure) = (None, String::new());
    for (i, f) in final_policies(experiment, seeds, dir, catalog)?
        .iter()
        .enumerate()
    {
        let entry = catalog.get(&f.env.name)?;
        let metrics = entry.metrics();
        let success = entry.success();
        criterion = criterion.or(success);
        if i == 0 {
            let names: String = metrics.iter().map(|m| format!(" {} |", m.name)).collect();
            let rule: String = metrics.iter().map(|_| "---:|").collect();
            let verdict = success.map_or(String::new(), |s| format!(" {} |", s.label));
            text.push_str(&format!(
                "| policy | {} | full length | return |{names}{verdict}\n|---|---:|---:|---:|{rule}{}\n",
                table.key,
                if success.is_some() { "---|" } else { "" },
            ));
        }
        say!("{} sweep of {} ...", table.key, f.label);
        let points = rl_runner::option_sweep::measure(entry, &f.env.options, &f.policy, &sweep)?;
        for p in &points {
            let cells: String = metrics
                .iter()
                .map(|m| {
                    p.summary
                        .mean_metric(m.name)
                        .map_or(" - |".into(), |v| format!(" {v:.3} |"))
                })
                .collect();
            let verdict = success.map_or(String::new(), |s| {
                format!(" {} |", if (s.test)(&p.summary) { "yes" } else { "no" })
            });
            text.push_str(&format!(
                "| {} | {} | {:.0} % | {:.1} |{cells}{verdict}\n",
                f.label,
                p.value,
                100.0 * p.summary.full_length_fraction(),
                p.summary.mean_return(),
            ));
        }
        if let (0, Some(metric)) = (i, table.figure) {
            let label = metrics
                .iter()
                .find(|m| m.name == metric)
                .ok_or_else(|| format!("{} measures no {metric}", f.env.name))?
                .label;
            let drawn: Vec<crate::cli::plot::sweep::SweepPoint> = points
                .iter()
                .filter_map(|p| p.metric_mean_std(metric).map(|(m, s)| (p.value, m, s)))
                .collect();
            let name = format!("{}-{}.svg", experiment.id, table.key);
            crate::cli::plot::sweep::plot_sweep(
                &drawn,
                (table.key, label),
                true,
                &format!("{}, {}: {label} against {}", f.env.name, f.label, table.key),
                &args.out.join("img").join(&name),
            )?;
            figure = format!(
                "\n![{}: {label} ({episodes} episodes, +-1 std) against {}](img/{name})\n",
                f.label, table.key
            );
        }
    }
    if let Some(s) = criterion {
        text.push_str(&format!("\n{}: {}\n", s.label, s.criterion));
    }
    text.push_str(&figure);
    Ok(text)
}

/// `render` of the first seed's final policy (reset seed 0, `command` for cassie-walk)
/// into `img/<id>-episode.svg` (and its animation beside it), and the Markdown that shows it.
pub fn filmstrip(
    experiment: &Experiment,
    seeds: &[u64],
    dir: &Path,
    catalog: &EnvCatalog,
    command: Option<f64>,
    every: u64,
    args: &ResultsArgs,
) -> Result<String, Box<dyn std::error::Error>> {
    let (Some(algo), Some(seed)) = (experiment.algos.first(), seeds.first()) else {
        return Ok(String::new());
    };
    let policy = dir
        .join("policies")
        .join(format!("{}-seed{seed}.json", algo.name()));
    let name = format!("{}-episode.svg", experiment.id);
    let env = EnvArgs {
        command,
        ..EnvArgs::default()
    };
    crate::cli::render::render(
        catalog,
        &crate::cli::render::RenderRequest {
            checkpoint: Some(&policy),
            env: &env,
            seed: 0,
            every: usize::try_from(every)?,
            out: &args.out.join("img").join(&name),
            perturbation: &crate::cli::args::PerturbationArgs::none(),
        },
    )?;
    let at = command.map_or(String::new(), |c| format!(" --command {c}"));
    Ok(format!(
        "{} seed {seed}'s final policy, one episode (`cargo xtask render --checkpoint P{at} \
         --every {every}`; animation: [img/{anim}](img/{anim})):\n\n![{} seed {seed}, a frame every {every} steps](img/{name})\n",
        algo.name(),
        algo.name(),
        anim = name.replace(".svg", ".anim.svg"),
    ))
}

/// Per final policy, the fraction of the episodes that run full length under one push of
/// each impulse at each control step: a row per policy, a column per step.
pub fn push_times(
    experiment: &Experiment,
    seeds: &[u64],
    dir: &Path,
    catalog: &EnvCatalog,
    (steps, impulses): (&[usize], &[f64]),
    args: &ResultsArgs,
) -> Result<String, Box<dyn std::error::Error>> {
    let episodes = if args.quick { 1 } else { 10 };
    let threads = threads_or_cores(args.threads);
    let list = |xs: Vec<String>| xs.join(" / ");
    let impulse_list = list(impulses.iter().map(|i| format!("{i:+}")).collect());
    let mut text = format!(
        "Pushes at other times (`cargo xtask evaluate --checkpoint P --push-impulse=I \
         --push-step T --episodes {episodes}`): the fraction of the episodes that run full \
         length, for I = {impulse_list} N s:\n\n| policy |{}\n|---|{}\n",
        steps
            .iter()
            .map(|t| format!(" step {t} |"))
            .collect::<String>(),
        steps.iter().map(|_| "---|").collect::<String>(),
    );
    for f in final_policies(experiment, seeds, dir, catalog)? {
        let entry = catalog.get(&f.env.name)?;
        say!("pushes at other times of {} ...", f.label);
        let mut cells = String::new();
        for &step in steps {
            let mut fractions = Vec::new();
            for &impulse in impulses {
                let perturbation = rl_runner::evaluation::Perturbation {
                    reset_noise_scale: 1.0,
                    push: Some((step, impulse)),
                };
                let mut evaluator = entry
                    .evaluator(&f.env.options, &perturbation)?
                    .with_threads(threads)?;
                let summary = evaluator.evaluate(&f.policy, episodes, 0)?;
                fractions.push(format!("{:.0}", 100.0 * summary.full_length_fraction()));
            }
            cells.push_str(&format!(" {} % |", list(fractions)));
        }
        text.push_str(&format!("| {} |{cells}\n", f.label));
    }
    Ok(text)
}
