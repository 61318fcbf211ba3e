//! The experiments `results` reruns, grouped by the docs page that reads them: each a
//! `compare` of a built-in preset over seeds, and the tables its docs/results/<id>.md file
//! holds.

mod table;
mod variants;

use rl_runner::Algorithm;
use rl_runner::seed_tables::Reached;

pub use table::{Experiment, SweepTable, Table, Variant};

use super::suite::{SuiteTask, TASKS};
use variants::{PENDULUM_PPO_VARIANTS, PENDULUM_TRPO_VARIANTS, TORQUE_PUSHED_VARIANTS};

/// One of Gymnasium's locomotion tasks as `results` runs it: TRPO and PPO on its
/// preset (RL Zoo's TRPO settings, the PPO paper's), 1M env steps, seeds 0-2, evaluations
/// every 25 iterations (the preset's); the per-seed final evaluations with the first to
/// reach `$level`, 90 % of RL Zoo's published TRPO agent (#22's "within 10 %").
macro_rules! locomotion {
    ($id:literal, $title:literal, $preset:literal, $level:literal $(,)?) => {
        Experiment {
            id: $id,
            page: GYMNASIUM,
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

// The docs pages (relative to docs/) that read each experiment's tables.
const PENDULUM: &str = "findings/pendulum.md";
const CASSIE_STAND: &str = "findings/cassie-stand.md";
const COLLAPSE: &str = "findings/collapse.md";
const PUSHES: &str = "findings/pushes.md";
const WALK: &str = "findings/walk.md";
const GYMNASIUM: &str = "findings/gymnasium-tasks.md";
const SUITE: &str = "benchmarks.md";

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

/// `algorithm` on Pendulum-v1's preset over 15 seeds, with `sets` over it: the preset checked
/// on seeds it was not tuned on, beside the one before it.
const fn pendulum_seeds(
    id: &'static str,
    title: &'static str,
    algorithm: &'static [Algorithm; 1],
    sets: &'static [&'static str],
) -> Experiment {
    Experiment {
        id,
        page: PENDULUM,
        title,
        preset: "pendulum.json",
        algos: algorithm,
        seeds: &FIFTEEN_SEEDS,
        steps: None,
        eval_every: Some(1),
        sets,
        variants: &[],
        tables: PENDULUM_TABLES,
    }
}

/// A task of the suite (`cassie-rl suite`, docs/benchmarks.md) as `suite` runs it:
/// REINFORCE, TRPO and PPO on its preset, seeds 0-2, the preset's budget and evaluations,
/// into `tables` (the suite's table and the per-seed final evaluations, and what the task
/// adds: robustness and push times for the torque pushed stand, the acceptance check for
/// walking). `id` is `suite-<task name>` (a test keeps the two lists together).
const fn suite_task(
    task: &'static SuiteTask,
    id: &'static str,
    title: &'static str,
    tables: &'static [Table],
) -> Experiment {
    Experiment {
        id,
        page: SUITE,
        title,
        preset: task.preset,
        algos: &[Algorithm::Reinforce, Algorithm::Trpo, Algorithm::Ppo],
        seeds: &THREE_SEEDS,
        steps: None,
        eval_every: None,
        sets: &[],
        variants: &[],
        tables,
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
        page: CASSIE_STAND,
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

/// The torque pushed stand's tables (its experiment and the suite's task): the summary, the
/// final evaluations with who stood by 1M and 2M, the robustness of the final policies and
/// #21's pushes of 10 N s either way at every 100th step.
const TORQUE_PUSHED_TABLES: &[Table] = &[
    Table::Summary,
    Table::FinalEvaluations(Reached::Success, &[1_000_000, 2_000_000]),
    Table::Robustness(ROBUSTNESS_MAX_IMPULSE),
    PUSH_TIMES_10,
];

/// #21's acceptance check of a walking policy: 10 episodes at each of the two commands.
const WALK_ACCEPTANCE: Table = Table::OptionSweep(SweepTable {
    key: "command",
    values: &[0.5, 1.0],
    episodes: 10,
    figure: None,
});

/// The suite's walk task: the suite's tables and #21's acceptance check of every final
/// policy, so that PPO's and REINFORCE's are measured as TRPO's are in `walk`.
const WALK_SUITE_TABLES: &[Table] = &[
    Table::Summary,
    Table::FinalEvaluations(Reached::Success, &[]),
    WALK_ACCEPTANCE,
];

/// The torque pushed preset on three seeds (#21's pushes); its ablation runs the same with
/// each change undone.
const TORQUE_PUSHED: Experiment = Experiment {
    id: "torque-pushed",
    page: PUSHES,
    title: "cassie-stand, torque space, the push-trained preset (one push of 2-14 N s either way per episode, no foot term, the support term at weight 2, KL 0.0025, the std taken from 0.2 to 0.05 over 1M-2.5M), TRPO, 3M env steps, seeds 0-2",
    preset: "cassie-torque-pushed.json",
    algos: &[Algorithm::Trpo],
    seeds: &THREE_SEEDS,
    steps: None,
    eval_every: None,
    sets: &[],
    variants: &[],
    tables: TORQUE_PUSHED_TABLES,
};

/// The experiments, grouped by task.
pub const EXPERIMENTS: [Experiment; 34] = [
    Experiment {
        id: "pendulum",
        page: PENDULUM,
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
    pendulum_seeds(
        "pendulum-ppo-seeds",
        "Pendulum-v1, PPO on the preset (gamma 0.99, GAE 0.9, a critic on normalised inputs and targets, Adam's rate from 1e-3 at 40k to 1e-4 at 80k), 100k env steps, seeds 0-14",
        &[Algorithm::Ppo],
        &[],
    ),
    pendulum_seeds(
        "pendulum-ppo-fixed-rate",
        "Pendulum-v1, PPO on the preset with a fixed learning rate (the preset of 2026-12-23), 100k env steps, seeds 0-14",
        &[Algorithm::Ppo],
        &[variants::PPO_FIXED_LEARNING_RATE],
    ),
    pendulum_seeds(
        "pendulum-ppo-before",
        "Pendulum-v1, PPO on the preset before 2026-12-23 (gamma 0.97, GAE 0.95, the critic on raw inputs and targets, a fixed learning rate), 100k env steps, seeds 0-14",
        &[Algorithm::Ppo],
        variants::PENDULUM_PPO_BEFORE,
    ),
    pendulum_seeds(
        "pendulum-trpo-seeds",
        "Pendulum-v1, TRPO on the preset (gamma 0.98, GAE 0.9, gSDE noise held 8 steps), 100k env steps, seeds 0-14",
        &[Algorithm::Trpo],
        &[],
    ),
    pendulum_seeds(
        "pendulum-trpo-before",
        "Pendulum-v1, TRPO on the preset before 2026-12-22 (gamma 0.95, GAE 0.95, gSDE noise held 4 steps), 100k env steps, seeds 0-14",
        &[Algorithm::Trpo],
        &[
            "trpo.advantage.discount=0.95",
            "trpo.advantage.gae_lambda=0.95",
            r#"trpo.policy.exploration={"kind":"state_dependent","resample_every":4}"#,
        ],
    ),
    Experiment {
        id: "pendulum-ppo-variants",
        page: PENDULUM,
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
        page: PENDULUM,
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
        page: CASSIE_STAND,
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
        page: PUSHES,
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
        page: CASSIE_STAND,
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
        page: CASSIE_STAND,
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
        page: COLLAPSE,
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
        page: COLLAPSE,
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
        page: COLLAPSE,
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
        page: COLLAPSE,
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
        page: CASSIE_STAND,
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
        page: CASSIE_STAND,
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
    TORQUE_PUSHED,
    Experiment {
        id: "torque-pushed-ablation",
        page: PUSHES,
        title: "cassie-stand, torque space, the push-trained preset and each of its changes undone, TRPO, 3M env steps, seeds 0-2",
        variants: TORQUE_PUSHED_VARIANTS,
        tables: &[
            Table::Variants(Reached::Success, &[1_000_000, 2_000_000]),
            Table::Robustness(ROBUSTNESS_MAX_IMPULSE),
        ],
        ..TORQUE_PUSHED
    },
    study(false),
    study(true),
    Experiment {
        id: "inverted-pendulum",
        page: GYMNASIUM,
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
        page: GYMNASIUM,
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
        page: WALK,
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
            WALK_ACCEPTANCE,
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
        &TASKS[0],
        "suite-stand-operational-space",
        "The suite's stand-operational-space: cassie-stand, operational space, the tuned preset, REINFORCE, TRPO and PPO, 450k env steps, seeds 0-2",
        STAND_TABLES,
    ),
    suite_task(
        &TASKS[1],
        "suite-stand-pushed",
        "The suite's stand-pushed: cassie-stand, operational space, the push-trained preset, REINFORCE, TRPO and PPO, 1M env steps, seeds 0-2",
        STAND_TABLES,
    ),
    suite_task(
        &TASKS[2],
        "suite-stand-torque",
        "The suite's stand-torque: cassie-stand, torque space, the tuned preset, REINFORCE, TRPO and PPO, 2M env steps, seeds 0-2",
        STAND_TABLES,
    ),
    suite_task(
        &TASKS[3],
        "suite-stand-torque-pushed",
        "The suite's stand-torque-pushed: cassie-stand, torque space, the push-trained preset, REINFORCE, TRPO and PPO, 3M env steps, seeds 0-2",
        TORQUE_PUSHED_TABLES,
    ),
    suite_task(
        &TASKS[4],
        "suite-walk",
        "The suite's walk: cassie-walk, the presets, REINFORCE, TRPO and PPO, 8M env steps, seeds 0-2",
        WALK_SUITE_TABLES,
    ),
];
