//! `evaluate`, `robustness` and `sweep`: a saved policy's mean action (`evaluate --sampled`:
//! its sampled one), on the env it was trained on (unless the flags say otherwise).

use std::path::Path;

use rl_runner::EnvCatalog;
use rl_runner::evaluation::{EvalActions, EvalSummary};
use rl_runner::robustness::Sweep;

use super::args::{EnvArgs, PerturbationArgs, load_policy};
use super::output::say;

/// `evaluate`: `episodes` episodes from resets seeded `seed, seed + 1, ...` on `threads`
/// envs side by side, one line each and a summary, taking `actions` (the mean unless asked
/// otherwise).
///
/// # Errors
/// An unreadable policy, an env it does not fit, a bad perturbation.
pub fn evaluate(
    catalog: &EnvCatalog,
    checkpoint: &Path,
    env: &EnvArgs,
    (episodes, seed, threads): (usize, u64, usize),
    actions: EvalActions,
    perturbation: &PerturbationArgs,
) -> rl_core::Result<()> {
    let (policy, trained_on) = load_policy(catalog, checkpoint)?;
    let env = env.over(catalog, trained_on.as_ref())?;
    if let Some(t) = &trained_on
        && t.env == env
        && t.files_changed(catalog)
    {
        eprintln!(
            "warning: a file of the env's options changed since {} was trained on it",
            checkpoint.display()
        );
    }
    let entry = catalog.get(&env.name)?;
    let mut evaluator = entry
        .evaluator(&env.options, &perturbation.get())?
        .with_threads(threads)?;
    let summary = evaluator.evaluate_with(&policy, episodes, seed, actions)?;
    if actions == EvalActions::Sampled {
        say!("sampled actions (the exploring policy), not the mean");
    }
    print_episodes(&summary, seed);
    print_summary(&summary);
    Ok(())
}

fn print_episodes(summary: &EvalSummary, seed: u64) {
    let metric_head: String = summary
        .metrics
        .iter()
        .map(|m| format!("  {}", m.label))
        .collect();
    say!("episode  seed      return  length{metric_head}");
    for (i, e) in summary.episodes.iter().enumerate() {
        let cells: String = summary
            .metrics
            .iter()
            .zip(&e.metrics)
            .map(|(m, v)| format!("  {v:>w$.4}", w = m.label.len()))
            .collect();
        say!(
            "{i:>7}  {:>4}  {:>10.2}  {:>6}{cells}",
            seed + i as u64,
            e.episode_return,
            e.length
        );
    }
}

fn print_summary(summary: &EvalSummary) {
    let returns: Vec<f64> = summary.episodes.iter().map(|e| e.episode_return).collect();
    let mean = summary.mean_return();
    let std =
        (returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / returns.len() as f64).sqrt();
    say!(
        "{} episodes: mean return {mean:.2}, std {std:.2}, min {:.2}, max {:.2}; full length {:.0}%",
        returns.len(),
        returns.iter().copied().fold(f64::INFINITY, f64::min),
        returns.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        100.0 * summary.full_length_fraction(),
    );
    for (metric, (_, value)) in summary.metrics.iter().zip(summary.mean_metrics()) {
        say!("mean {} {value:.4}", metric.label);
    }
    if let (Some(success), Some(ok)) = (summary.success, summary.succeeded()) {
        say!(
            "{} ({}): {}",
            success.label,
            success.criterion,
            if ok { "yes" } else { "no" }
        );
    }
}

/// `robustness`: the sweep over reset noise and pushes.
///
/// # Errors
/// An unreadable policy; an env without perturbations; bad sweep numbers.
pub fn robustness(
    catalog: &EnvCatalog,
    checkpoint: &Path,
    env: &EnvArgs,
    sweep: &Sweep,
) -> rl_core::Result<()> {
    let (policy, trained_on) = load_policy(catalog, checkpoint)?;
    let env = env.over(catalog, trained_on.as_ref())?;
    let report =
        rl_runner::robustness::measure(catalog.get(&env.name)?, &env.options, &policy, sweep)?;
    say!("{report}");
    Ok(())
}

/// `sweep`: a saved policy evaluated at each value of one env option; a table of every
/// metric, and with `out` a figure of `metric` against the option.
///
/// # Errors
/// An unreadable policy; an option the env does not take; an unknown metric; a figure that
/// cannot be written.
pub fn sweep(
    catalog: &EnvCatalog,
    checkpoint: &Path,
    env: &EnvArgs,
    sweep: &rl_runner::option_sweep::OptionSweep,
    figure: Option<(&str, bool, &Path)>,
) -> Result<(), Box<dyn std::error::Error>> {
    let (policy, trained_on) = load_policy(catalog, checkpoint)?;
    let env = env.over(catalog, trained_on.as_ref())?;
    let entry = catalog.get(&env.name)?;
    let metrics = entry.metrics();
    // The figure's metric, checked before the evaluations (minutes on Cassie).
    let drawn = figure
        .map(|(metric, diagonal, out)| {
            metrics
                .iter()
                .find(|m| m.name == metric)
                .map(|m| (m.name, m.label, diagonal, out))
                .ok_or_else(|| {
                    let names: Vec<&str> = metrics.iter().map(|m| m.name).collect();
                    format!(
                        "{} measures no {metric} (it has: {})",
                        env.name,
                        names.join(", ")
                    )
                })
        })
        .transpose()?;
    let points = rl_runner::option_sweep::measure(entry, &env.options, &policy, sweep)?;
    let head: String = metrics.iter().map(|m| format!("  {}", m.label)).collect();
    let success = entry.success();
    let success_head = success.map_or(String::new(), |s| format!("  {}", s.label));
    say!(
        "{:>10}  full length      return{head}{success_head}",
        sweep.key
    );
    for p in &points {
        let cells: String = metrics
            .iter()
            .map(|m| {
                let (mean, _) = p.metric_mean_std(m.name).unwrap_or((f64::NAN, f64::NAN));
                format!("  {mean:>w$.3}", w = m.label.len())
            })
            .collect();
        let verdict = success.map_or(String::new(), |s| {
            let yes = if (s.test)(&p.summary) { "yes" } else { "no" };
            format!("  {yes:>w$}", w = s.label.len())
        });
        say!(
            "{:>10}  {:>10.0}%  {:>10.2}{cells}{verdict}",
            p.value,
            100.0 * p.summary.full_length_fraction(),
            p.summary.mean_return()
        );
    }
    if let Some(s) = success {
        say!("{}: {}", s.label, s.criterion);
    }
    if let Some((metric, label, diagonal, out)) = drawn {
        let values: Vec<super::plot::sweep::SweepPoint> = points
            .iter()
            .filter_map(|p| p.metric_mean_std(metric).map(|(m, s)| (p.value, m, s)))
            .collect();
        let title = format!("{}: {label} against {}", env.name, sweep.key);
        super::plot::sweep::plot_sweep(&values, (&sweep.key, label), diagonal, &title, out)?;
        say!("figure: {}", out.display());
    }
    Ok(())
}
