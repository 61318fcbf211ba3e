//! Robustness beyond the study: how a policy copes with harder starts and pushes, on an env
//! that has them ([`crate::catalog::CatalogEnv::perturbed`]; cassie-stand does).

use std::fmt;

use rl_core::{GaussianMlpPolicy, Result, RlError};
use serde::Serialize;

use serde_json::{Map, Value};

use crate::catalog::EnvEntry;
use crate::evaluation::{EvalSummary, Perturbation};

/// A setting is survived when at least this fraction of its episodes run the full length.
pub const SURVIVAL_FRACTION: f64 = 0.9;

/// The reset-noise multiples the sweeps try (`robustness`, the results tables): the task's
/// own, ten and a hundred times it.
pub const NOISE_SCALES: [f64; 3] = [1.0, 10.0, 100.0];

/// What to try.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// Episodes per setting.
    pub episodes: usize,
    /// Seed of the first episode's reset.
    pub seed: u64,
    /// Reset-noise multiples to evaluate.
    pub noise_scales: Vec<f64>,
    /// The control step of the push.
    pub push_step: usize,
    /// The largest impulse tried (N s).
    pub max_impulse: f64,
    /// The impulse increment (N s).
    pub impulse_step: f64,
    /// Episodes run side by side, one env per thread ([`crate::evaluation::Evaluator::with_threads`]);
    /// any number gives the same report.
    pub threads: usize,
}

/// One evaluated setting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SettingResult {
    /// The perturbation.
    pub perturbation: Perturbation,
    /// Fraction of full-length episodes.
    pub full_length_fraction: f64,
    /// The env's metrics, averaged, by name.
    pub metrics: Vec<(String, f64)>,
    /// Mean return.
    pub mean_return: f64,
}

impl SettingResult {
    fn new(perturbation: Perturbation, summary: &EvalSummary) -> Self {
        Self {
            perturbation,
            full_length_fraction: summary.full_length_fraction(),
            metrics: summary.mean_metrics(),
            mean_return: summary.mean_return(),
        }
    }

    fn survived(&self) -> bool {
        self.full_length_fraction >= SURVIVAL_FRACTION
    }
}

/// The measured robustness of one policy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessReport {
    /// One entry per reset-noise multiple.
    pub reset_noise: Vec<SettingResult>,
    /// Every push tried, forward then backward, smallest first.
    pub pushes: Vec<SettingResult>,
    /// The largest forward impulse (N s) such that it and every smaller one tried were
    /// survived (full length) in at least 9 of 10 episodes; 0 if the smallest was not.
    pub largest_forward_impulse: f64,
    /// The same backwards (reported as a positive number).
    pub largest_backward_impulse: f64,
}

/// Runs the sweep on `env` with `options`.
///
/// # Errors
/// If the env has no perturbations, the sweep's numbers are invalid, or evaluation fails.
pub fn measure(
    env: &dyn EnvEntry,
    options: &Map<String, Value>,
    policy: &GaussianMlpPolicy,
    sweep: &Sweep,
) -> Result<RobustnessReport> {
    let valid = sweep.impulse_step > 0.0
        && sweep.impulse_step.is_finite()
        && sweep.max_impulse.is_finite()
        && sweep.max_impulse >= 0.0;
    if !valid {
        return Err(RlError::InvalidConfig(
            "the impulse step must be positive and the largest impulse non-negative".into(),
        ));
    }
    let evaluate = |perturbation: Perturbation| -> Result<SettingResult> {
        let mut evaluator = env
            .evaluator(options, &perturbation)?
            .with_threads(sweep.threads)?;
        let summary = evaluator.evaluate(policy, sweep.episodes, sweep.seed)?;
        Ok(SettingResult::new(perturbation, &summary))
    };
    let reset_noise = sweep
        .noise_scales
        .iter()
        .map(|&reset_noise_scale| {
            evaluate(Perturbation {
                reset_noise_scale,
                push: None,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut pushes = Vec::new();
    let mut largest = [0.0; 2];
    for (d, sign) in [1.0, -1.0].into_iter().enumerate() {
        let mut k = 1;
        while k as f64 * sweep.impulse_step <= sweep.max_impulse + 1e-9 {
            let impulse = k as f64 * sweep.impulse_step;
            let result = evaluate(Perturbation {
                reset_noise_scale: 1.0,
                push: Some((sweep.push_step, sign * impulse)),
            })?;
            let survived = result.survived();
            pushes.push(result);
            if !survived {
                break;
            }
            largest[d] = impulse;
            k += 1;
        }
    }
    Ok(RobustnessReport {
        reset_noise,
        pushes,
        largest_forward_impulse: largest[0],
        largest_backward_impulse: largest[1],
    })
}

impl fmt::Display for RobustnessReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self
            .reset_noise
            .first()
            .map(|r| r.metrics.iter().map(|(n, _)| n.as_str()).collect())
            .unwrap_or_default();
        let metric_head: String = names.iter().map(|n| format!("   {n:>16}")).collect();
        let metric_cells = |r: &SettingResult| -> String {
            r.metrics
                .iter()
                .map(|(_, v)| format!("   {v:>16.4}"))
                .collect()
        };
        writeln!(f, "reset noise x   full length   mean return{metric_head}")?;
        for r in &self.reset_noise {
            writeln!(
                f,
                "{:>13}   {:>10.0}%   {:>11.2}{}",
                r.perturbation.reset_noise_scale,
                100.0 * r.full_length_fraction,
                r.mean_return,
                metric_cells(r)
            )?;
        }
        writeln!(f, "push (N s, at step)   full length{metric_head}")?;
        for r in &self.pushes {
            let (step, impulse) = r.perturbation.push.unwrap_or((0, 0.0));
            writeln!(
                f,
                "{impulse:>+10.1} @ {step:<7}   {:>10.0}%{}",
                100.0 * r.full_length_fraction,
                metric_cells(r)
            )?;
        }
        write!(
            f,
            "largest push survived in >= 90% of episodes: {:.1} N s forward, {:.1} N s backward",
            self.largest_forward_impulse, self.largest_backward_impulse
        )
    }
}

impl RobustnessReport {
    /// The head of a Markdown table of [`RobustnessReport::markdown_row`]s from `sweep`,
    /// whose first column names the policy: per reset-noise multiple the fraction of
    /// full-length episodes and the env's first metric (`metric`, if it has one), then the
    /// largest push survived each way. The 1x column is the task as trained, its own random
    /// pushes included where it has them.
    ///
    /// ```
    /// use rl_runner::robustness::{RobustnessReport, Sweep};
    /// let sweep = Sweep {
    ///     episodes: 10,
    ///     seed: 0,
    ///     noise_scales: vec![1.0, 10.0],
    ///     push_step: 200,
    ///     max_impulse: 14.0,
    ///     impulse_step: 2.0,
    ///     threads: 1,
    /// };
    /// let head = RobustnessReport::markdown_head(&sweep, Some("HeightError"));
    /// assert!(head.starts_with("| policy | as trained (noise 1x): full length, HeightError | noise 10x |"));
    /// ```
    pub fn markdown_head(sweep: &Sweep, metric: Option<&str>) -> String {
        let what = metric.map_or("full length".to_string(), |m| format!("full length, {m}"));
        let columns: Vec<String> = sweep
            .noise_scales
            .iter()
            .enumerate()
            .map(|(i, &scale)| {
                let unperturbed = Perturbation {
                    reset_noise_scale: scale,
                    push: None,
                };
                let name = if unperturbed.is_none() {
                    "as trained (noise 1x)".to_string()
                } else {
                    format!("noise {scale}x")
                };
                if i == 0 {
                    format!("{name}: {what}")
                } else {
                    name
                }
            })
            .collect();
        format!(
            "| policy | {} | largest push survived at step {}, forward | backward |\n|---|{}---:|---:|\n",
            columns.join(" | "),
            sweep.push_step,
            "---|".repeat(columns.len()),
        )
    }

    /// One row under [`RobustnessReport::markdown_head`] for the policy `label`: e.g.
    /// `| seed 0 | 100 %, 0.003 | ... | 12 N s | < 2 N s |` (a push survived by none of the
    /// sizes tried reads `< ` the smallest).
    pub fn markdown_row(&self, label: &str, sweep: &Sweep) -> String {
        let cells: Vec<String> = self
            .reset_noise
            .iter()
            .map(|r| {
                let full = format!("{:.0} %", 100.0 * r.full_length_fraction);
                match r.metrics.first() {
                    Some((_, value)) => format!("{full}, {value:.3}"),
                    None => full,
                }
            })
            .collect();
        let impulse = |largest: f64| {
            if largest > 0.0 {
                format!("{largest} N s")
            } else {
                format!("< {} N s", sweep.impulse_step)
            }
        };
        format!(
            "| {label} | {} | {} | {} |\n",
            cells.join(" | "),
            impulse(self.largest_forward_impulse),
            impulse(self.largest_backward_impulse)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setting(scale: f64, push: Option<(usize, f64)>, full: f64) -> SettingResult {
        SettingResult {
            perturbation: Perturbation {
                reset_noise_scale: scale,
                push,
            },
            full_length_fraction: full,
            metrics: vec![("HeightError".into(), 0.0234)],
            mean_return: 900.0,
        }
    }

    #[test]
    fn a_markdown_row_has_a_cell_per_noise_scale_and_both_pushes() {
        let sweep = Sweep {
            episodes: 10,
            seed: 0,
            noise_scales: vec![1.0, 10.0, 100.0],
            push_step: 200,
            max_impulse: 14.0,
            impulse_step: 2.0,
            threads: 1,
        };
        let report = RobustnessReport {
            reset_noise: vec![
                setting(1.0, None, 1.0),
                setting(10.0, None, 0.9),
                setting(100.0, None, 0.3),
            ],
            pushes: vec![setting(1.0, Some((200, 2.0)), 1.0)],
            largest_forward_impulse: 12.0,
            largest_backward_impulse: 0.0,
        };
        let head = RobustnessReport::markdown_head(&sweep, Some("HeightError"));
        let row = report.markdown_row("seed 0", &sweep);
        assert_eq!(
            row,
            "| seed 0 | 100 %, 0.023 | 90 %, 0.023 | 30 %, 0.023 | 12 N s | < 2 N s |\n"
        );
        let columns = |line: &str| line.matches('|').count();
        for line in head.lines() {
            assert_eq!(columns(line), columns(&row), "{line}");
        }
    }
}
