//! What an experiment is: its runs ([`Experiment`], [`Variant`]) and the tables its file
//! holds ([`Table`], [`SweepTable`]).

use rl_runner::Algorithm;
use rl_runner::seed_tables::Reached;

/// The tables an experiment's file holds.
#[derive(Clone, Copy, Debug)]
pub enum Table {
    /// Per seed: final evaluation and the first evaluation that reached a level or success,
    /// with the count of seeds that did, at all and by each of these env steps.
    FinalEvaluations(Reached, &'static [usize]),
    /// The suite's table: success over seeds, steps and wall time to first success, final
    /// evaluation and metrics.
    Summary,
    /// Issue #23's criterion: no collapse after success.
    Collapse,
    /// Per final policy, `robustness`' sweep (reset noise 1x, 10x, 100x; pushes at step 200
    /// in steps of 2 N s up to this many N s each way).
    Robustness(f64),
    /// Per seed, the exploring return at these iterations and the last, the last policy
    /// std and the final evaluation.
    TrainingCourse(&'static [usize]),
    /// Per final policy, `sweep`'s evaluation at each value of one env option.
    OptionSweep(SweepTable),
    /// The first seed's final policy in one episode (reset seed 0): `render`'s filmstrip,
    /// a frame every `every` steps, and its animation, into `img/<id>-episode.svg`; with
    /// `command`, cassie-walk's commanded speed for the episode.
    Filmstrip {
        /// `--command`.
        command: Option<f64>,
        /// `--every`.
        every: u64,
    },
    /// Per final policy, one push of each of `impulses` (N s, negative backwards) at each of
    /// the control `steps` (`evaluate --push-impulse I --push-step T`, 10 episodes from
    /// reset seed 0): the fraction of the episodes that run full length. Where
    /// `robustness` pushes at step 200 only.
    PushTimes {
        /// The control steps of the push.
        steps: &'static [usize],
        /// The impulses at each step.
        impulses: &'static [f64],
    },
    /// The experiment beside each of its [`Variant`]s: per algorithm, every seed's final
    /// evaluation, their mean, and how many seeds reached (at all and by these env steps).
    Variants(Reached, &'static [usize]),
}

/// A [`Table::OptionSweep`]: the env option `key` set to each of `values` in turn,
/// `episodes` deterministic episodes at each (reset seeds 0, 1, ...), a row per final policy
/// and value with every metric's mean and the env's success criterion.
#[derive(Clone, Copy, Debug)]
pub struct SweepTable {
    /// The env option, e.g. cassie-walk's `command`.
    pub key: &'static str,
    /// Its values, in order.
    pub values: &'static [f64],
    /// Episodes per value.
    pub episodes: usize,
    /// The metric the first seed's figure draws against the option, with the diagonal
    /// (`sweep --figure --diagonal`), into `img/<id>-<key>.svg` (so at most one sweep of a
    /// key per experiment draws one); none for no figure.
    pub figure: Option<&'static str>,
}

/// One experiment of `cargo xtask results` (docs/results.md).
pub struct Experiment {
    /// Its name for `--only` and its file, docs/results/<id>.md.
    pub id: &'static str,
    /// The file's heading.
    pub title: &'static str,
    /// The docs page that reads its tables, relative to docs/ (e.g. `findings/walk.md`).
    pub page: &'static str,
    /// The built-in preset it runs ([`crate::cli::presets::PRESETS`]).
    pub preset: &'static str,
    /// The algorithms compared.
    pub algos: &'static [Algorithm],
    /// The seeds each runs.
    pub seeds: &'static [u64],
    /// The env-step budget [default: the preset's].
    pub steps: Option<u64>,
    /// Evaluate every this many iterations [default: the preset's].
    pub eval_every: Option<u64>,
    /// `--set KEY=VALUE`s over the preset.
    pub sets: &'static [&'static str],
    /// Variants: the same runs again with more `--set`s each, for a [`Table::Variants`].
    pub variants: &'static [Variant],
    /// The tables its file holds.
    pub tables: &'static [Table],
}

/// One variant of an experiment: its runs with `sets` over the experiment's own, into the
/// folder `<experiment>/<id>` of the results directory.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// Its folder's name: one plain path component, not a folder of the experiment's own
    /// run directory (`policies`, `checkpoints`).
    pub id: &'static str,
    /// The `--set KEY=VALUE`s it adds.
    pub sets: &'static [&'static str],
}
