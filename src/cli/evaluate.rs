//! `evaluate` and `robustness`: a saved policy's mean action, on the env it was trained on
//! (unless the flags say otherwise).

use std::path::Path;

use rl_runner::EnvCatalog;
use rl_runner::evaluation::EvalSummary;
use rl_runner::robustness::Sweep;

use super::args::{EnvArgs, PerturbationArgs, load_policy};
use super::output::say;

/// `evaluate`: `episodes` episodes from resets seeded `seed, seed + 1, ...`, one line each
/// and a summary.
///
/// # Errors
/// An unreadable policy, an env it does not fit, a bad perturbation.
pub fn evaluate(
    catalog: &EnvCatalog,
    checkpoint: &Path,
    env: &EnvArgs,
    episodes: usize,
    seed: u64,
    perturbation: &PerturbationArgs,
) -> rl_core::Result<()> {
    let (policy, trained_on) = load_policy(checkpoint)?;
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
    let mut evaluator = entry.evaluator(&env.options, &perturbation.get())?;
    let summary = evaluator.evaluate(&policy, episodes, seed)?;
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
    let (policy, trained_on) = load_policy(checkpoint)?;
    let env = env.over(catalog, trained_on.as_ref())?;
    let report =
        rl_runner::robustness::measure(catalog.get(&env.name)?, &env.options, &policy, sweep)?;
    say!("{report}");
    Ok(())
}
