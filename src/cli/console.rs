//! What a training run shows on the console: a progress bar (on a terminal), rllab's
//! statistics per iteration and each evaluation's line; and Ctrl-C as the run's stop.

use rl_runner::{CurvePoint, RunObserver};

use super::output::{is_silent, say};

/// The console's observer of one run of `steps` env steps.
pub struct Console {
    bar: indicatif::ProgressBar,
    steps: usize,
    success_label: &'static str,
}

impl Console {
    /// A console for a run of `steps` env steps; `success_label` names the env's success
    /// (`stands`) in evaluation lines.
    pub fn new(steps: usize, success_label: &'static str) -> Self {
        Self {
            bar: progress_bar(steps),
            steps,
            success_label,
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl RunObserver for Console {
    fn on_point(&mut self, p: &CurvePoint) {
        self.bar
            .set_position(p.stats.total_env_steps.min(self.steps) as u64);
        self.bar.set_message(format!(
            "iter {} | {:.0} steps/s | AverageReturn {:.1}",
            p.stats.iteration,
            p.stats.total_env_steps as f64 / p.stats.wall_time.max(1e-9),
            p.stats.average_return
        ));
        self.bar.suspend(|| say!("{}", p.stats));
        if let Some(e) = &p.eval {
            self.bar
                .suspend(|| say!("     eval: {}", e.line(self.success_label)));
        }
    }

    fn should_stop(&mut self) -> bool {
        super::interrupt::requested()
    }
}

/// A progress bar over `steps` env steps with the iteration, the step rate, the average
/// return and the time left, drawn on stderr only when it is a terminal (and not under
/// `--quiet`); otherwise it draws nothing.
fn progress_bar(steps: usize) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if is_silent() || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(steps as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} env steps, ETA {eta} | {msg}",
        )
        .expect("a valid template"),
    );
    bar
}
