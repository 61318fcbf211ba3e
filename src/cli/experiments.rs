//! The experiments `results` reruns, in docs/results.md's order: each a `compare` of a
//! built-in preset over seeds, and the tables its docs/results/<id>.md file holds.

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

/// One experiment of docs/results.md.
pub struct Experiment {
    /// Its name for `--only` and its file, docs/results/<id>.md.
    pub id: &'static str,
    /// The file's heading.
    pub title: &'static str,
    /// The built-in preset it runs ([`super::presets::PRESETS`]).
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

/// One of Gymnasium's locomotion tasks as docs/results.md runs it: TRPO and PPO on its
/// preset (RL Zoo's TRPO settings, the PPO paper's), 1M env steps, seeds 0-2, evaluations
/// every 25 iterations (the preset's); the per-seed final evaluations with the first to
/// reach `$level`, 90 % of RL Zoo's published TRPO agent (#22's "within 10 %").
macro_rules! locomotion {
    ($id:literal, $title:literal, $preset:literal, $level:literal $(,)?) => {
        Experiment {
            id: $id,
            title: $title,
            preset: $preset,
            algos: &[Algorithm::Trpo, Algorithm::Ppo],
            seeds: &THREE_SEEDS,
            steps: None,
            eval_every: None,
            sets: &[],
            // No summary table: these tasks have no success criterion for its columns.
            variants: &[],
            tables: &[Table::FinalEvaluations(Reached::Level($level), &[])],
        }
    };
}

/// Pendulum's tables: final evaluations, and which seeds reach -200 by 40k and 80k steps
/// (issues #20 and #23).
const PENDULUM_TABLES: &[Table] = &[Table::FinalEvaluations(
    Reached::Level(-200.0),
    &[40_000, 80_000],
)];

/// A 450k-step stand's tables: the suite's summary and the per-seed final evaluations.
const STAND_TABLES: &[Table] = &[
    Table::Summary,
    Table::FinalEvaluations(Reached::Success, &[]),
];

/// The largest push (N s) the robustness tables try each way: past every stance's margin so
/// far (the best survived 16 N s).
const ROBUSTNESS_MAX_IMPULSE: f64 = 20.0;

/// A 2M-3M-step stand's tables (pushed, torque): the summary, the final evaluations with who
/// stood by 1M and 2M, and the robustness of the final policies.
const LONG_STAND_TABLES: &[Table] = &[
    Table::Summary,
    Table::FinalEvaluations(Reached::Success, &[1_000_000, 2_000_000]),
    Table::Robustness(ROBUSTNESS_MAX_IMPULSE),
];

/// The pushes at other times than `robustness`' step 200 (#21 asks random times too): two
/// forwards, two backwards, early, midway and late in the 1000-step episode.
const PUSH_TIMES: Table = Table::PushTimes {
    steps: &[100, 400, 700],
    impulses: &[8.0, 4.0, -2.0, -4.0],
};

/// TRPO on Pendulum-v1's preset over 15 seeds, with `sets` over it: the preset checked on
/// seeds it was not tuned on, beside the one before it.
const fn pendulum_trpo_seeds(
    id: &'static str,
    title: &'static str,
    sets: &'static [&'static str],
) -> Experiment {
    Experiment {
        id,
        title,
        preset: "pendulum.json",
        algos: &[Algorithm::Trpo],
        seeds: &FIFTEEN_SEEDS,
        steps: None,
        eval_every: Some(1),
        sets,
        variants: &[],
        tables: PENDULUM_TABLES,
    }
}

/// A task of the suite (`cassie-rl suite`, docs/benchmarks.md) as `suite` runs it:
/// REINFORCE, TRPO and PPO on its preset, seeds 0-2, the preset's budget and evaluations;
/// the suite's table and the per-seed final evaluations. `suite-<task>`, one per suite task
/// (a test keeps the two lists together).
const fn suite_task(id: &'static str, title: &'static str, preset: &'static str) -> Experiment {
    Experiment {
        id,
        title,
        preset,
        algos: &[Algorithm::Reinforce, Algorithm::Trpo, Algorithm::Ppo],
        seeds: &THREE_SEEDS,
        steps: None,
        eval_every: None,
        sets: &[],
        variants: &[],
        tables: STAND_TABLES,
    }
}

/// The study's own settings (`configs/cassie-<space>-study.json`, torque or operational
/// space), TRPO on seed 0 for 1M
/// env steps: 67 of its 5000 iterations of 15000 steps (one run is 75M steps, hours here).
const fn study(torque: bool) -> Experiment {
    let (id, title, preset) = if torque {
        (
            "study-torque",
            "cassie-stand, torque space, the study's own settings, TRPO, 1M env steps, seed 0",
            "cassie-torque-study.json",
        )
    } else {
        (
            "study-operational-space",
            "cassie-stand, operational space, the study's own settings, TRPO, 1M env steps, seed 0",
            "cassie-operational-space-study.json",
        )
    };
    Experiment {
        id,
        title,
        preset,
        algos: &[Algorithm::Trpo],
        seeds: &[0],
        steps: Some(1_000_000),
        eval_every: Some(10),
        sets: &[],
        variants: &[],
        tables: &[Table::TrainingCourse(&[0, 20, 40, 60])],
    }
}

// The `--set`s PPO's Pendulum variants combine (#20: the search for every seed at -200 by 40k).
const PPO_GAMMA_97: &str = "ppo.advantage.discount=0.97";
const PPO_GAMMA_98: &str = "ppo.advantage.discount=0.98";
const PPO_GAMMA_99: &str = "ppo.advantage.discount=0.99";
const PPO_GAE_95: &str = "ppo.advantage.gae_lambda=0.95";
const PPO_GAE_9: &str = "ppo.advantage.gae_lambda=0.9";
const PPO_GAE_8: &str = "ppo.advantage.gae_lambda=0.8";
const PPO_HOLD_8: &str = r#"ppo.policy.exploration={"kind":"state_dependent","resample_every":8}"#;
const PPO_LR_5E4: &str = "ppo.learning_rate=0.0005";

/// PPO's Pendulum preset beside its variants: longer discounts with shorter GAE (which
/// met TRPO's line), the gSDE noise held longer, slower or more cautious updates.
const PENDULUM_PPO_VARIANTS: &[Variant] = &[
    Variant {
        id: "gamma-0.98-gae-0.9",
        sets: &[PPO_GAMMA_98, PPO_GAE_9],
    },
    Variant {
        id: "gamma-0.98-gae-0.8",
        sets: &[PPO_GAMMA_98, PPO_GAE_8],
    },
    Variant {
        id: "gamma-0.99-gae-0.8",
        sets: &[PPO_GAMMA_99, PPO_GAE_8],
    },
    Variant {
        id: "hold-8",
        sets: &[PPO_HOLD_8],
    },
    Variant {
        id: "gamma-0.97-gae-0.9-hold-8",
        sets: &[PPO_GAMMA_97, PPO_GAE_9, PPO_HOLD_8],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8",
        sets: &[PPO_GAMMA_98, PPO_GAE_9, PPO_HOLD_8],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8-epochs-10",
        sets: &[PPO_GAMMA_98, PPO_GAE_9, PPO_HOLD_8, "ppo.epochs=10"],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8-batch-1024",
        sets: &[PPO_GAMMA_98, PPO_GAE_9, PPO_HOLD_8, "ppo.batch_size=1024"],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8-lr-5e-4",
        sets: &[PPO_GAMMA_98, PPO_GAE_9, PPO_HOLD_8, PPO_LR_5E4],
    },
    Variant {
        id: "gamma-0.98-gae-0.95-hold-8-lr-5e-4",
        sets: &[PPO_GAMMA_98, PPO_GAE_95, PPO_HOLD_8, PPO_LR_5E4],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8-lr-5e-4-clip-0.1",
        sets: &[
            PPO_GAMMA_98,
            PPO_GAE_9,
            PPO_HOLD_8,
            PPO_LR_5E4,
            "ppo.clip_range=0.1",
        ],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8-lr-5e-4-epochs-10",
        sets: &[
            PPO_GAMMA_98,
            PPO_GAE_9,
            PPO_HOLD_8,
            PPO_LR_5E4,
            "ppo.epochs=10",
        ],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8-lr-5e-4-no-entropy",
        sets: &[
            PPO_GAMMA_98,
            PPO_GAE_9,
            PPO_HOLD_8,
            PPO_LR_5E4,
            "ppo.entropy_coefficient=0",
        ],
    },
    Variant {
        id: "gamma-0.98-gae-0.9-hold-8-target-kl-0.02",
        sets: &[PPO_GAMMA_98, PPO_GAE_9, PPO_HOLD_8, "ppo.target_kl=0.02"],
    },
];

// The `--set`s TRPO's Pendulum variants combine (#23 item 3: what the discount costs).
const TRPO_HOLD_4: &str =
    r#"trpo.policy.exploration={"kind":"state_dependent","resample_every":4}"#;

/// TRPO's Pendulum variant with the discount `$gamma` and GAE `$lambda`, the gSDE noise held
/// 4 steps (as the grid was run, before the 8-step hold joined the preset).
macro_rules! trpo_discount {
    ($id:literal, $gamma:literal, $lambda:literal) => {
        Variant {
            id: $id,
            sets: &[
                concat!("trpo.advantage.discount=", $gamma),
                concat!("trpo.advantage.gae_lambda=", $lambda),
                TRPO_HOLD_4,
            ],
        }
    };
}

/// TRPO's Pendulum preset beside the discount / GAE grid that chose it and the settings
/// around it.
const PENDULUM_TRPO_VARIANTS: &[Variant] = &[
    trpo_discount!("gamma-0.97-gae-0.95", "0.97", "0.95"),
    trpo_discount!("gamma-0.98-gae-0.95", "0.98", "0.95"),
    trpo_discount!("gamma-0.99-gae-0.95", "0.99", "0.95"),
    trpo_discount!("gamma-0.97-gae-0.9", "0.97", "0.9"),
    trpo_discount!("gamma-0.97-gae-0.8", "0.97", "0.8"),
    trpo_discount!("gamma-0.98-gae-0.9", "0.98", "0.9"),
    trpo_discount!("gamma-0.98-gae-0.85", "0.98", "0.85"),
    trpo_discount!("gamma-0.98-gae-0.8", "0.98", "0.8"),
    trpo_discount!("gamma-0.99-gae-0.9", "0.99", "0.9"),
    trpo_discount!("gamma-0.99-gae-0.8", "0.99", "0.8"),
    Variant {
        id: "sigma-0.3",
        sets: &["trpo.policy.init_std=0.3"],
    },
    Variant {
        id: "sigma-0.7",
        sets: &["trpo.policy.init_std=0.7"],
    },
    Variant {
        id: "kl-0.007",
        sets: &["trpo.step_size=0.007"],
    },
    Variant {
        id: "kl-0.015",
        sets: &["trpo.step_size=0.015"],
    },
    Variant {
        id: "critic-epochs-40",
        sets: &["baseline.epochs=40"],
    },
    Variant {
        id: "batch-2000-kl-0.02",
        sets: &["trpo.batch_size=2000", "trpo.step_size=0.02"],
    },
    Variant {
        id: "normalised-observations",
        sets: &["trpo.policy.normalize_observations=true"],
    },
];

/// The torque pushed preset's two changes over the tuned preset under pushes, each undone
/// on its own: the study's foot term back (it charges the step a recovery needs), and the
/// tuned preset's KL radius back (with it the stance that rode out the pushes was lost again).
const TORQUE_PUSHED_VARIANTS: &[Variant] = &[
    Variant {
        id: "foot-weight-2",
        sets: &["env.foot_weight=2"],
    },
    Variant {
        id: "kl-0.02",
        sets: &["trpo.step_size=0.02"],
    },
];

/// #21's acceptance check on a push-trained stance: 10 N s either way at every 100th
/// control step of the pushed span (100-800), beside `robustness`' step 200.
const PUSH_TIMES_10: Table = Table::PushTimes {
    steps: &[100, 200, 300, 400, 500, 600, 700, 800],
    impulses: &[10.0, -10.0],
};

const PENDULUM_SEEDS: [u64; 5] = [0, 1, 2, 3, 4];
const FIFTEEN_SEEDS: [u64; 15] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14];
const SIX_SEEDS: [u64; 6] = [0, 1, 2, 3, 4, 5];
const THREE_SEEDS: [u64; 3] = [0, 1, 2];

/// The experiments, grouped by task.
pub const EXPERIMENTS: [Experiment; 30] = [
    Experiment {
        id: "pendulum",
        title: "Pendulum-v1, PPO and TRPO, 100k env steps, seeds 0-4",
        preset: "pendulum.json",
        algos: &[Algorithm::Ppo, Algorithm::Trpo],
        seeds: &PENDULUM_SEEDS,
        steps: None,
        eval_every: Some(1),
        sets: &[],
        variants: &[],
        tables: PENDULUM_TABLES,
    },
    pendulum_trpo_seeds(
        "pendulum-trpo-seeds",
        "Pendulum-v1, TRPO on the preset (gamma 0.98, GAE 0.9, gSDE noise held 8 steps), 100k env steps, seeds 0-14",
        &[],
    ),
    pendulum_trpo_seeds(
        "pendulum-trpo-before",
        "Pendulum-v1, TRPO on the preset before 2026-12-22 (gamma 0.95, GAE 0.95, gSDE noise held 4 steps), 100k env steps, seeds 0-14",
        &[
            "trpo.advantage.discount=0.95",
            "trpo.advantage.gae_lambda=0.95",
            r#"trpo.policy.exploration={"kind":"state_dependent","resample_every":4}"#,
        ],
    ),
    Experiment {
        id: "pendulum-ppo-variants",
        title: "Pendulum-v1, PPO on the preset and on variants of it, 100k env steps, seeds 0-4",
        preset: "pendulum.json",
        algos: &[Algorithm::Ppo],
        seeds: &PENDULUM_SEEDS,
        steps: None,
        eval_every: Some(1),
        sets: &[],
        variants: PENDULUM_PPO_VARIANTS,
        tables: &[Table::Variants(Reached::Level(-200.0), &[40_000, 80_000])],
    },
    Experiment {
        id: "pendulum-trpo-variants",
        title: "Pendulum-v1, TRPO on the preset and on variants of it, 100k env steps, seeds 0-4",
        preset: "pendulum.json",
        algos: &[Algorithm::Trpo],
        seeds: &PENDULUM_SEEDS,
        steps: None,
        eval_every: Some(1),
        sets: &[],
        variants: PENDULUM_TRPO_VARIANTS,
        tables: &[Table::Variants(Reached::Level(-200.0), &[40_000, 80_000])],
    },
    Experiment {
        id: "main-job",
        title: "cassie-stand, operational space, the tuned preset (the main job), TRPO, 450k env steps, seeds 0-5",
        preset: "cassie-operational-space-tuned.json",
        algos: &[Algorithm::Trpo],
        seeds: &SIX_SEEDS,
        steps: None,
        eval_every: Some(5),
        sets: &[],
        variants: &[],
        tables: &[
            Table::Summary,
            Table::FinalEvaluations(Reached::Success, &[]),
            Table::Robustness(ROBUSTNESS_MAX_IMPULSE),
            PUSH_TIMES,
        ],
    },
    Experiment {
        id: "pushed",
        title: "cassie-stand, operational space, the push-trained preset (one push of 2-14 N s either way per episode, in training and evaluation), TRPO, 2M env steps, seeds 0-2",
        preset: "cassie-operational-space-pushed.json",
        algos: &[Algorithm::Trpo],
        seeds: &THREE_SEEDS,
        steps: Some(2_000_000),
        eval_every: Some(10),
        sets: &[],
        variants: &[],
        tables: &[
            Table::Summary,
            Table::FinalEvaluations(Reached::Success, &[1_000_000, 2_000_000]),
            Table::Robustness(ROBUSTNESS_MAX_IMPULSE),
            PUSH_TIMES,
        ],
    },
    Experiment {
        id: "reinforce-tuned",
        title: "cassie-stand, operational space, the tuned preset's reinforce section, REINFORCE, 450k env steps, seeds 0-2",
        preset: "cassie-operational-space-tuned.json",
        algos: &[Algorithm::Reinforce],
        seeds: &THREE_SEEDS,
        steps: None,
        eval_every: Some(5),
        sets: &[],
        variants: &[],
        tables: STAND_TABLES,
    },
    Experiment {
        id: "ppo-operational-space",
        title: "cassie-stand, operational space, the tuned preset's ppo section, PPO, 1M env steps, seeds 0-2",
        preset: "cassie-operational-space-tuned.json",
        algos: &[Algorithm::Ppo],
        seeds: &THREE_SEEDS,
        steps: Some(1_000_000),
        eval_every: Some(10),
        sets: &[],
        variants: &[],
        tables: &[
            Table::Summary,
            Table::FinalEvaluations(Reached::Success, &[500_000, 1_000_000]),
            Table::Collapse,
        ],
    },
    Experiment {
        id: "collapse",
        title: "Collapse after success: the tuned operational-space preset, TRPO, 1M env steps, seeds 0-5",
        preset: "cassie-operational-space-tuned.json",
        algos: &[Algorithm::Trpo],
        seeds: &SIX_SEEDS,
        steps: Some(1_000_000),
        eval_every: Some(5),
        sets: &[],
        variants: &[],
        tables: &[Table::Collapse],
    },
    Experiment {
        id: "collapse-keep-actions",
        title: "Collapse after success with filter updates that keep the actions, TRPO, 1M env steps, seeds 0-5",
        preset: "cassie-operational-space-tuned.json",
        algos: &[Algorithm::Trpo],
        seeds: &SIX_SEEDS,
        steps: Some(1_000_000),
        eval_every: Some(5),
        sets: &["trpo.policy.keep_actions_on_filter_update=true"],
        variants: &[],
        tables: &[Table::Collapse],
    },
    Experiment {
        id: "collapse-steady",
        title: "Collapse after success: the steady operational-space preset (KL radius 0.0025, kept actions), TRPO, 1M env steps, seeds 0-5",
        preset: "cassie-operational-space-steady.json",
        algos: &[Algorithm::Trpo],
        seeds: &SIX_SEEDS,
        steps: None,
        eval_every: Some(5),
        sets: &[],
        variants: &[],
        tables: &[Table::Collapse],
    },
    Experiment {
        id: "reinforce-steady",
        title: "REINFORCE on the steady operational-space preset (Adam 3e-3 without momentum, steps capped at KL 0.0025, kept actions), 1M env steps, seeds 0-5",
        preset: "cassie-operational-space-steady.json",
        algos: &[Algorithm::Reinforce],
        seeds: &SIX_SEEDS,
        steps: None,
        eval_every: Some(5),
        sets: &[],
        variants: &[],
        tables: &[Table::Summary, Table::Collapse],
    },
    Experiment {
        id: "torque-height",
        title: "cassie-stand, torque space, the height preset (height weight 50, kept actions), TRPO, 3M env steps, seeds 0-5",
        preset: "cassie-torque-height.json",
        algos: &[Algorithm::Trpo],
        seeds: &SIX_SEEDS,
        steps: None,
        eval_every: Some(10),
        sets: &[],
        variants: &[],
        tables: &[
            Table::Summary,
            Table::FinalEvaluations(Reached::Success, &[1_000_000, 2_000_000]),
            // Whether the stances keep standing once they stand (#23 item 2).
            Table::Collapse,
            Table::Robustness(ROBUSTNESS_MAX_IMPULSE),
        ],
    },
    Experiment {
        id: "torque-ppo-trpo",
        title: "cassie-stand, torque space, the tuned preset, PPO and TRPO, 3M env steps, seeds 0-1",
        preset: "cassie-torque-tuned.json",
        algos: &[Algorithm::Ppo, Algorithm::Trpo],
        seeds: &[0, 1],
        steps: Some(3_000_000),
        eval_every: Some(10),
        sets: &[],
        variants: &[],
        tables: LONG_STAND_TABLES,
    },
    Experiment {
        id: "torque-pushed",
        title: "cassie-stand, torque space, the push-trained preset (one push of 2-14 N s either way per episode, no foot term, KL 0.0025), and each change undone, TRPO, 3M env steps, seeds 0-2",
        preset: "cassie-torque-pushed.json",
        algos: &[Algorithm::Trpo],
        seeds: &THREE_SEEDS,
        steps: None,
        eval_every: None,
        sets: &[],
        variants: TORQUE_PUSHED_VARIANTS,
        tables: &[
            Table::Variants(Reached::Success, &[1_000_000, 2_000_000]),
            Table::Robustness(ROBUSTNESS_MAX_IMPULSE),
            PUSH_TIMES_10,
        ],
    },
    study(false),
    study(true),
    Experiment {
        id: "inverted-pendulum",
        title: "InvertedPendulum-v5, TRPO and PPO, 300k env steps, seeds 0-2",
        preset: "inverted-pendulum.json",
        algos: &[Algorithm::Trpo, Algorithm::Ppo],
        seeds: &THREE_SEEDS,
        steps: None,
        eval_every: Some(4),
        sets: &[],
        variants: &[],
        tables: &[Table::FinalEvaluations(
            Reached::Success,
            &[100_000, 200_000],
        )],
    },
    Experiment {
        id: "inverted-double-pendulum",
        title: "InvertedDoublePendulum-v5, TRPO and PPO, 1M env steps, seeds 0-2",
        preset: "inverted-double-pendulum.json",
        algos: &[Algorithm::Trpo, Algorithm::Ppo],
        seeds: &THREE_SEEDS,
        steps: None,
        eval_every: Some(10),
        sets: &[],
        variants: &[],
        tables: &[Table::FinalEvaluations(
            Reached::Success,
            &[250_000, 500_000],
        )],
    },
    locomotion!(
        "hopper",
        "Hopper-v5, TRPO and PPO, 1M env steps, seeds 0-2",
        "hopper.json",
        3306.0,
    ),
    locomotion!(
        "walker2d",
        "Walker2d-v5, TRPO and PPO, 1M env steps, seeds 0-2",
        "walker2d.json",
        4440.0,
    ),
    locomotion!(
        "half-cheetah",
        "HalfCheetah-v5, TRPO and PPO, 1M env steps, seeds 0-2",
        "half-cheetah.json",
        1607.0,
    ),
    locomotion!(
        "swimmer",
        "Swimmer-v5, TRPO and PPO, 1M env steps, seeds 0-2",
        "swimmer.json",
        329.0,
    ),
    Experiment {
        id: "walk",
        title: "cassie-walk, TRPO, 8M env steps (the preset), seeds 0-2",
        preset: "cassie-walk.json",
        algos: &[Algorithm::Trpo],
        seeds: &THREE_SEEDS,
        steps: Some(8_000_000),
        eval_every: Some(10),
        sets: &[],
        variants: &[],
        tables: &[
            Table::Summary,
            Table::Collapse,
            // #21's acceptance check: 10 episodes at each of the two commands.
            Table::OptionSweep(SweepTable {
                key: "command",
                values: &[0.5, 1.0],
                episodes: 10,
                figure: None,
            }),
            // Speed against command, inside the training range (0.3-1.0 m/s) and past it.
            Table::OptionSweep(SweepTable {
                key: "command",
                values: &[0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2],
                episodes: 5,
                figure: Some("ForwardSpeed"),
            }),
            // A frame every 0.5 s of 10 s at the top command.
            Table::Filmstrip {
                command: Some(1.0),
                every: 100,
            },
        ],
    },
    // The suite's tasks (docs/benchmarks.md), as `cargo xtask suite` runs them.
    suite_task(
        "suite-stand-operational-space",
        "The suite's stand-operational-space: cassie-stand, operational space, the tuned preset, REINFORCE, TRPO and PPO, 450k env steps, seeds 0-2",
        "cassie-operational-space-tuned.json",
    ),
    suite_task(
        "suite-stand-pushed",
        "The suite's stand-pushed: cassie-stand, operational space, the push-trained preset, REINFORCE, TRPO and PPO, 1M env steps, seeds 0-2",
        "cassie-operational-space-pushed.json",
    ),
    suite_task(
        "suite-stand-torque",
        "The suite's stand-torque: cassie-stand, torque space, the tuned preset, REINFORCE, TRPO and PPO, 2M env steps, seeds 0-2",
        "cassie-torque-tuned.json",
    ),
    suite_task(
        "suite-stand-torque-pushed",
        "The suite's stand-torque-pushed: cassie-stand, torque space, the push-trained preset, REINFORCE, TRPO and PPO, 3M env steps, seeds 0-2",
        "cassie-torque-pushed.json",
    ),
    suite_task(
        "suite-walk",
        "The suite's walk: cassie-walk, the presets, REINFORCE, TRPO and PPO, 8M env steps, seeds 0-2",
        "cassie-walk.json",
    ),
];
