//! Per-seed result tables computed from runs' curves, for `cassie-rl results`: each seed's
//! final evaluation and when it first reached a level, and the "no collapse after success"
//! criterion of issue #23.

use crate::CurvePoint;
use crate::summary::mean_std;

/// Each (algorithm, seed)'s points in order, in the order the pairs first appear.
fn by_run(points: &[CurvePoint]) -> Vec<Vec<&CurvePoint>> {
    let mut runs: Vec<Vec<&CurvePoint>> = Vec::new();
    for p in points {
        match runs.iter_mut().find(|r| r[0].run_key() == p.run_key()) {
            Some(run) => run.push(p),
            None => runs.push(vec![p]),
        }
    }
    for run in &mut runs {
        run.sort_by_key(|p| p.stats.iteration);
    }
    runs
}

/// What a run's evaluation reached: `Level(x)` an evaluation return of at least `x`, or
/// `Success` the env's success criterion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reached {
    /// An evaluation return of at least this.
    Level(f64),
    /// The env's success criterion ([`CurvePoint::succeeded`]).
    Success,
}

impl Reached {
    fn test(self, p: &CurvePoint) -> bool {
        match self {
            Reached::Level(x) => p.eval.as_ref().is_some_and(|e| e.mean_return >= x),
            Reached::Success => p.succeeded(),
        }
    }

    fn name(self) -> String {
        match self {
            Reached::Level(x) => format!("first evaluation >= {x}"),
            Reached::Success => "first success".into(),
        }
    }
}

/// A Markdown table with a row per (algorithm, seed): the final evaluation return, the env
/// steps of the first evaluation that `reached` and the run's wall time (training and its
/// evaluations, as the run's progress.csv records it), and per algorithm the mean final return,
/// how many seeds reached it at all and by each of `deadlines` (env steps), and the mean wall
/// time.
///
/// ```
/// use rl_runner::seed_tables::{Reached, final_evaluations};
/// let table = final_evaluations(&[], Reached::Level(-200.0), &[40_000]);
/// assert!(table.starts_with("| algorithm | seed |"));
/// ```
pub fn final_evaluations(points: &[CurvePoint], reached: Reached, deadlines: &[usize]) -> String {
    let mut out = format!(
        "| algorithm | seed | final evaluation | {} (env steps) | wall time |\n|---|---:|---:|---:|---:|\n",
        reached.name()
    );
    for (algorithm, seeds) in outcomes(points, reached) {
        for o in &seeds {
            out.push_str(&format!(
                "| {algorithm} | {} | {} | {} | {:.1} s |\n",
                o.seed,
                o.last.map_or("-".into(), |r| format!("{r:.1}")),
                o.first.map_or("never".into(), thousands),
                o.wall,
            ));
        }
        let walls: Vec<f64> = seeds.iter().map(|o| o.wall).collect();
        let (mean_wall, _) = mean_std(&walls);
        out.push_str(&format!(
            "| **{algorithm}** | mean | **{:.1}** | {} | {mean_wall:.1} s |\n",
            mean_final(&seeds),
            reached_counts(&seeds, deadlines)
        ));
    }
    out
}

/// A Markdown table comparing runs of the same seeds under several settings: a row per
/// (variant, algorithm) with each seed's final evaluation return, their mean, and how many
/// seeds `reached` at all and by each of `deadlines` (env steps). `variants` are
/// (label, curves) pairs, in the order of the rows.
///
/// ```
/// use rl_runner::seed_tables::{Reached, variants_table};
/// let table = variants_table(&[("the preset".into(), Vec::new())], Reached::Level(-200.0), &[40_000]);
/// assert!(table.starts_with("| variant | algorithm |"));
/// ```
pub fn variants_table(
    variants: &[(String, Vec<CurvePoint>)],
    reached: Reached,
    deadlines: &[usize],
) -> String {
    let mut out = format!(
        "| variant | algorithm | final evaluation per seed | mean | {}: seeds |\n|---|---|---|---:|---|\n",
        reached.name()
    );
    for (label, points) in variants {
        for (algorithm, seeds) in outcomes(points, reached) {
            let finals: Vec<String> = seeds
                .iter()
                .map(|o| o.last.map_or("-".into(), |r| format!("{r:.1}")))
                .collect();
            out.push_str(&format!(
                "| {label} | {algorithm} | {} | {:.1} | {} |\n",
                finals.join(" / "),
                mean_final(&seeds),
                reached_counts(&seeds, deadlines),
            ));
        }
    }
    out
}

/// What one seed's run came to.
struct SeedOutcome {
    seed: u64,
    /// The last evaluation's return.
    last: Option<f64>,
    /// The env steps of the first evaluation that reached.
    first: Option<usize>,
    /// The run's wall time.
    wall: f64,
}

/// Per algorithm (in the order they first appear), each seed's outcome.
fn outcomes(points: &[CurvePoint], reached: Reached) -> Vec<(String, Vec<SeedOutcome>)> {
    let mut by_algorithm: Vec<(String, Vec<SeedOutcome>)> = Vec::new();
    for run in by_run(points) {
        let name = run[0].algorithm.to_string();
        let outcome = SeedOutcome {
            seed: run[0].seed,
            last: run
                .iter()
                .rev()
                .find_map(|p| p.eval.as_ref())
                .map(|e| e.mean_return),
            first: run
                .iter()
                .find(|p| reached.test(p))
                .map(|p| p.stats.total_env_steps),
            wall: run.last().map_or(0.0, |p| p.stats.wall_time),
        };
        match by_algorithm.iter_mut().find(|(a, _)| *a == name) {
            Some((_, seeds)) => seeds.push(outcome),
            None => by_algorithm.push((name, vec![outcome])),
        }
    }
    by_algorithm
}

/// The mean of the seeds' final evaluations (those that have one).
fn mean_final(seeds: &[SeedOutcome]) -> f64 {
    let finals: Vec<f64> = seeds.iter().filter_map(|o| o.last).collect();
    mean_std(&finals).0
}

/// `3 of 5; 2 of 5 by 40.0k`: the seeds that reached at all and by each deadline.
fn reached_counts(seeds: &[SeedOutcome], deadlines: &[usize]) -> String {
    let n = seeds.len();
    let firsts: Vec<usize> = seeds.iter().filter_map(|o| o.first).collect();
    let mut counts = vec![format!("{} of {n}", firsts.len())];
    counts.extend(deadlines.iter().map(|&d| {
        let k = firsts.iter().filter(|&&s| s <= d).count();
        format!("{k} of {n} by {}", thousands(d))
    }));
    counts.join("; ")
}

/// A Markdown table with a row per (algorithm, seed): the exploring (batch) return at each
/// of `iterations` and at the last, the policy std at the last, and the final evaluation:
/// its return, full-length fraction, metrics and verdict. How a run climbs, where the
/// evaluation alone says only where it ends (the study's own settings, say).
///
/// ```
/// use rl_runner::seed_tables::training_course;
/// let table = training_course(&[], &[0, 20]);
/// assert!(table.starts_with("| algorithm | seed | exploring return, iteration 0 / 20 / last |"));
/// ```
pub fn training_course(points: &[CurvePoint], iterations: &[usize]) -> String {
    let at: Vec<String> = iterations.iter().map(usize::to_string).collect();
    let mut out = format!(
        "| algorithm | seed | exploring return, iteration {} / last | policy std, last | final evaluation | full length | final metrics | succeeds |\n\
         |---|---:|---|---:|---:|---:|---|---|\n",
        at.join(" / ")
    );
    for run in by_run(points) {
        let Some(last) = run.last() else { continue };
        let mut returns: Vec<String> = iterations
            .iter()
            .map(|&i| {
                run.iter()
                    .find(|p| p.stats.iteration == i)
                    .map_or("-".into(), |p| format!("{:.1}", p.stats.average_return))
            })
            .collect();
        returns.push(format!(
            "{:.1} (iteration {})",
            last.stats.average_return, last.stats.iteration
        ));
        // The final evaluation: return, full length, metrics, verdict.
        let evaluation = run.iter().rev().find_map(|p| p.eval.as_ref()).map_or_else(
            || "- | - | - | -".to_string(),
            |e| {
                let metrics: Vec<String> = e
                    .metrics
                    .iter()
                    .map(|(n, v)| format!("{n} {v:.4}"))
                    .collect();
                let verdict = e.success.map_or("-", |ok| if ok { "yes" } else { "no" });
                format!(
                    "{:.1} | {:.0} % | {} | {verdict}",
                    e.mean_return,
                    100.0 * e.full_length_fraction,
                    metrics.join(", ")
                )
            },
        );
        out.push_str(&format!(
            "| {} | {} | {} | {:.2} | {evaluation} |\n",
            last.algorithm,
            last.seed,
            returns.join(" / "),
            last.stats.average_policy_std,
        ));
    }
    out
}

/// Env steps in thousands, `37.4k`, or from a million on in millions, `2.1632M` (exact to
/// the step for the batch sizes in use; `1M`, not `1000.0k`).
fn thousands(steps: usize) -> String {
    if steps >= 1_000_000 {
        let millions = format!("{:.6}", steps as f64 / 1e6);
        format!("{}M", millions.trim_end_matches('0').trim_end_matches('.'))
    } else {
        format!("{:.1}k", steps as f64 / 1000.0)
    }
}

/// Issue #23's criterion on one run: (a) once the exploring return first reaches 95 % of its
/// best it never falls below 85 % of that best; (b) every evaluation after the first
/// successful one succeeds.
#[derive(Clone, Debug, PartialEq)]
pub struct CollapseCheck {
    /// The seed.
    pub seed: u64,
    /// The best exploring (batch) return.
    pub best: f64,
    /// The lowest exploring return from the first that reached 95 % of the best on.
    pub lowest_after: f64,
    /// The env steps of the first successful evaluation.
    pub first_success: Option<usize>,
    /// The evaluations after it that did not succeed: (env steps, return).
    pub failures_after: Vec<(usize, f64)>,
    /// The last evaluation: (return, succeeded).
    pub last: Option<(f64, bool)>,
}

impl CollapseCheck {
    /// The run's check from its points (in iteration order), `None` for no points or
    /// non-finite returns.
    pub fn of(run: &[&CurvePoint]) -> Option<Self> {
        let returns: Vec<f64> = run.iter().map(|p| p.stats.average_return).collect();
        if returns.is_empty() || returns.iter().any(|r| !r.is_finite()) {
            return None;
        }
        let best = returns.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // 95 % of the best, measured from zero for positive returns (and below the best for
        // negative ones, so that the best itself always qualifies).
        let first95 = returns
            .iter()
            .position(|&r| r >= best - 0.05 * best.abs())?;
        let lowest_after = returns[first95..]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let evaluated: Vec<&&CurvePoint> = run.iter().filter(|p| p.eval.is_some()).collect();
        let first = evaluated.iter().position(|p| p.succeeded());
        let failures_after = first.map_or(Vec::new(), |i| {
            evaluated[i..]
                .iter()
                .filter(|p| !p.succeeded())
                .map(|p| (p.stats.total_env_steps, p.eval_return()))
                .collect()
        });
        Some(Self {
            seed: run[0].seed,
            best,
            lowest_after,
            first_success: first.map(|i| evaluated[i].stats.total_env_steps),
            failures_after,
            last: evaluated.last().map(|p| (p.eval_return(), p.succeeded())),
        })
    }

    /// (a): never below 85 % of the best after first reaching 95 % of it.
    pub fn keeps_its_level(&self) -> bool {
        self.lowest_after >= self.best - 0.15 * self.best.abs()
    }

    /// (b): succeeded once, and every evaluation since.
    pub fn keeps_succeeding(&self) -> bool {
        self.first_success.is_some() && self.failures_after.is_empty()
    }
}

/// The criterion's table, a row per (algorithm, seed) and a count per algorithm.
///
/// ```
/// let table = rl_runner::seed_tables::collapse_criterion(&[]);
/// assert!(table.contains("(a)"));
/// ```
pub fn collapse_criterion(points: &[CurvePoint]) -> String {
    let mut out = String::from(
        "| algorithm | seed | best exploring return | lowest after 95 % | (a) | first success | evaluations after it that fail | (b) | final evaluation |\n\
         |---|---:|---:|---:|---|---:|---|---|---:|\n",
    );
    let mut counts: Vec<(String, usize, usize)> = Vec::new();
    for run in by_run(points) {
        let algorithm = run[0].algorithm.to_string();
        let Some(c) = CollapseCheck::of(&run) else {
            out.push_str(&format!(
                "| {algorithm} | {} | non-finite returns | | | | | | |\n",
                run[0].seed
            ));
            continue;
        };
        let both = c.keeps_its_level() && c.keeps_succeeding();
        match counts.iter_mut().find(|(a, _, _)| *a == algorithm) {
            Some(entry) => {
                entry.1 += usize::from(both);
                entry.2 += 1;
            }
            None => counts.push((algorithm.clone(), usize::from(both), 1)),
        }
        let yes = |b: bool| if b { "yes" } else { "no" };
        let failures: Vec<String> = c
            .failures_after
            .iter()
            .map(|&(s, r)| format!("{} ({r:.0})", thousands(s)))
            .collect();
        out.push_str(&format!(
            "| {algorithm} | {} | {:.0} | {:.0} ({:.0} %) | {} | {} | {} | {} | {} |\n",
            c.seed,
            c.best,
            c.lowest_after,
            100.0 * c.lowest_after / c.best,
            yes(c.keeps_its_level()),
            c.first_success.map_or("never".into(), thousands),
            if failures.is_empty() {
                "none".into()
            } else {
                failures.join(", ")
            },
            yes(c.keeps_succeeding()),
            c.last.map_or("-".into(), |(r, ok)| format!(
                "{r:.0}{}",
                if ok { "" } else { " (fails)" }
            )),
        ));
    }
    for (algorithm, both, n) in counts {
        out.push_str(&format!(
            "\n{algorithm}: (a) and (b) on {both} of {n} seeds.\n"
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Algorithm;
    use crate::curve::Evaluation;

    #[test]
    fn steps_read_in_thousands_then_millions() {
        assert_eq!(thousands(37_400), "37.4k");
        assert_eq!(thousands(999_900), "999.9k");
        assert_eq!(thousands(1_000_000), "1M");
        assert_eq!(thousands(2_163_200), "2.1632M");
        assert_eq!(thousands(20_000_000), "20M");
    }

    fn point(iteration: usize, ret: f64, eval: Option<(f64, bool)>) -> CurvePoint {
        CurvePoint {
            algorithm: Algorithm::Trpo,
            env: "cassie-stand".into(),
            seed: 2,
            run: String::new(),
            stats: rl_algos::IterationStats {
                iteration,
                average_return: ret,
                total_env_steps: 1000 * (iteration + 1),
                wall_time: 1.5 * iteration as f64,
                ..Default::default()
            },
            eval: eval.map(|(r, ok)| Evaluation {
                mean_return: r,
                full_length_fraction: 1.0,
                metrics: Vec::new(),
                success: Some(ok),
                episodes: 10,
                seconds: 0.0,
            }),
        }
    }

    #[test]
    fn the_training_course_reads_the_listed_iterations_and_the_last() {
        let run = [
            point(0, 100.0, None),
            point(1, 500.0, None),
            point(2, 900.0, Some((950.0, true))),
        ];
        let table = training_course(&run, &[0, 1, 5]);
        let row = table.lines().nth(2).unwrap();
        assert_eq!(
            row,
            "| trpo | 2 | 100.0 / 500.0 / - / 900.0 (iteration 2) | 0.00 | 950.0 | 100 % |  | yes |"
        );
    }

    #[test]
    fn the_criterion_sees_a_drop_after_success_and_a_failed_evaluation() {
        let steady = [
            point(0, 100.0, None),
            point(1, 960.0, Some((990.0, true))),
            point(2, 900.0, None),
            point(3, 1000.0, Some((995.0, true))),
        ];
        let run: Vec<&CurvePoint> = steady.iter().collect();
        let c = CollapseCheck::of(&run).unwrap();
        assert_eq!((c.best, c.lowest_after), (1000.0, 900.0));
        assert!(c.keeps_its_level() && c.keeps_succeeding());

        let collapsing = [
            point(0, 960.0, Some((500.0, false))),
            point(1, 1000.0, Some((990.0, true))),
            point(2, 800.0, Some((600.0, false))),
        ];
        let run: Vec<&CurvePoint> = collapsing.iter().collect();
        let c = CollapseCheck::of(&run).unwrap();
        assert!(!c.keeps_its_level(), "800 < 85 % of 1000");
        assert_eq!(c.failures_after, vec![(3000, 600.0)]);
        assert!(!c.keeps_succeeding());
        let table = collapse_criterion(&collapsing);
        assert!(
            table.contains(
                "| trpo | 2 | 1000 | 800 (80 %) | no | 2.0k | 3.0k (600) | no | 600 (fails) |"
            ),
            "{table}"
        );
        assert!(table.contains("on 0 of 1 seeds"), "{table}");
    }

    #[test]
    fn negative_returns_are_judged_from_the_best_down() {
        let pendulum = [
            point(0, -1200.0, Some((-900.0, false))),
            point(1, -200.0, Some((-180.0, true))),
            point(2, -225.0, Some((-190.0, true))),
            point(3, -240.0, None),
        ];
        let run: Vec<&CurvePoint> = pendulum.iter().collect();
        let c = CollapseCheck::of(&run).unwrap();
        assert_eq!((c.best, c.lowest_after), (-200.0, -240.0));
        assert!(
            !c.keeps_its_level(),
            "-240 is below the best less 15 % of it, -230"
        );
        assert!(c.keeps_succeeding());
        assert!(collapse_criterion(&pendulum).contains("| trpo | 2 | -200 | -240"));
    }

    #[test]
    fn final_evaluations_count_the_seeds_that_reach_a_level_in_time() {
        let mut points = vec![
            point(0, -900.0, Some((-800.0, false))),
            point(1, -300.0, Some((-190.0, false))),
            point(2, -200.0, Some((-170.0, false))),
        ];
        let mut other = points.clone();
        for p in &mut other {
            p.seed = 3;
        }
        other[1].eval.as_mut().unwrap().mean_return = -250.0;
        points.extend(other);
        let table = final_evaluations(&points, Reached::Level(-200.0), &[2000]);
        assert!(
            table.contains("| trpo | 2 | -170.0 | 2.0k | 3.0 s |"),
            "{table}"
        );
        assert!(
            table.contains("| trpo | 3 | -170.0 | 3.0k | 3.0 s |"),
            "{table}"
        );
        assert!(
            table.contains("| **trpo** | mean | **-170.0** | 2 of 2; 1 of 2 by 2.0k | 3.0 s |"),
            "{table}"
        );
    }

    #[test]
    fn the_variants_table_has_a_row_per_variant_with_each_seeds_final() {
        let base = vec![
            point(0, -900.0, Some((-800.0, false))),
            point(1, -300.0, Some((-190.0, false))),
        ];
        let mut variant = base.clone();
        variant[1].eval.as_mut().unwrap().mean_return = -250.0;
        let mut other_seed = variant.clone();
        for p in &mut other_seed {
            p.seed = 3;
        }
        other_seed[1].eval.as_mut().unwrap().mean_return = -150.0;
        variant.extend(other_seed);
        let table = variants_table(
            &[("the preset".into(), base), ("gamma 0.98".into(), variant)],
            Reached::Level(-200.0),
            &[1000],
        );
        let rows: Vec<&str> = table.lines().skip(2).collect();
        assert_eq!(
            rows,
            [
                "| the preset | trpo | -190.0 | -190.0 | 1 of 1; 0 of 1 by 1.0k |",
                "| gamma 0.98 | trpo | -250.0 / -150.0 | -200.0 | 1 of 2; 0 of 2 by 1.0k |",
            ]
        );
    }
}
