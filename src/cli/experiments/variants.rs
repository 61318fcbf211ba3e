//! The variant lists of the experiments that have them: the Pendulum searches and the
//! torque pushed preset's ablation.

use super::Variant;

// The `--set`s PPO's Pendulum variants combine (#20: the search for every seed at -200 by 40k).
const PPO_RAW_CRITIC_INPUTS: &str = "ppo.baseline.normalize_inputs=false";
const PPO_RAW_CRITIC_TARGETS: &str = "ppo.baseline.normalize_outputs=false";
/// PPO's Pendulum preset with a fixed learning rate: the preset of 2026-12-23.
pub const PPO_FIXED_LEARNING_RATE: &str = "ppo.learning_rate_schedule=null";

/// PPO's Pendulum variant with the one `--set` `$set`.
macro_rules! ppo_one {
    ($id:literal, $set:expr) => {
        Variant {
            id: $id,
            sets: &[$set],
        }
    };
}

/// The `--set`s of PPO's Pendulum preset before 2026-12-23 (gamma 0.97, GAE 0.95, the shared
/// critic on raw inputs and targets, a fixed learning rate), over the preset now.
pub const PENDULUM_PPO_BEFORE: &[&str] = &[
    "ppo.advantage.discount=0.97",
    "ppo.advantage.gae_lambda=0.95",
    PPO_RAW_CRITIC_INPUTS,
    PPO_RAW_CRITIC_TARGETS,
    PPO_FIXED_LEARNING_RATE,
];

/// PPO's Pendulum preset beside the presets before it and one change at a time around it:
/// the learning rate's schedule, the critic's normalisation, the discount and GAE, the gSDE
/// hold and sigma, the update's size.
pub const PENDULUM_PPO_VARIANTS: &[Variant] = &[
    Variant {
        id: "before-2026-12-23",
        sets: PENDULUM_PPO_BEFORE,
    },
    ppo_one!("before-2026-12-24", PPO_FIXED_LEARNING_RATE),
    ppo_one!(
        "lr-schedule-50k-100k",
        r#"ppo.learning_rate_schedule={"final_learning_rate":1e-4,"start_step":50000,"end_step":100000}"#
    ),
    ppo_one!(
        "lr-schedule-to-3e-4",
        r#"ppo.learning_rate_schedule={"final_learning_rate":3e-4,"start_step":40000,"end_step":80000}"#
    ),
    Variant {
        id: "raw-critic",
        sets: &[PPO_RAW_CRITIC_INPUTS, PPO_RAW_CRITIC_TARGETS],
    },
    ppo_one!("critic-targets-only", PPO_RAW_CRITIC_INPUTS),
    ppo_one!("gamma-0.98", "ppo.advantage.discount=0.98"),
    ppo_one!("gamma-0.995", "ppo.advantage.discount=0.995"),
    ppo_one!("gae-0.8", "ppo.advantage.gae_lambda=0.8"),
    ppo_one!("gae-0.85", "ppo.advantage.gae_lambda=0.85"),
    ppo_one!("gae-0.95", "ppo.advantage.gae_lambda=0.95"),
    ppo_one!(
        "hold-2",
        r#"ppo.policy.exploration={"kind":"state_dependent","resample_every":2}"#
    ),
    ppo_one!(
        "hold-8",
        r#"ppo.policy.exploration={"kind":"state_dependent","resample_every":8}"#
    ),
    ppo_one!("sigma-0.7", "ppo.policy.init_std=0.7"),
    ppo_one!("lr-5e-4", "ppo.learning_rate=0.0005"),
    ppo_one!("lr-7e-4", "ppo.learning_rate=0.0007"),
    Variant {
        id: "epochs-10-lr-5e-4",
        sets: &["ppo.epochs=10", "ppo.learning_rate=0.0005"],
    },
    ppo_one!("batch-1024", "ppo.batch_size=1024"),
    ppo_one!("clip-0.1", "ppo.clip_range=0.1"),
    ppo_one!("no-entropy", "ppo.entropy_coefficient=0"),
    ppo_one!("entropy-0.02", "ppo.entropy_coefficient=0.02"),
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
pub const PENDULUM_TRPO_VARIANTS: &[Variant] = &[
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

/// The torque pushed preset's changes over the tuned preset under pushes, each undone on its
/// own: no support term (without it seed 1 kept its feet side by side and only seed 0 met the
/// push line), the learned std without its schedule (the mean action came to need the noise),
/// the study's foot term back (it charges the step a recovery needs), and the tuned preset's
/// KL radius back (with it the stance that rode out the pushes was lost again).
pub const TORQUE_PUSHED_VARIANTS: &[Variant] = &[
    Variant {
        id: "no-support",
        sets: &["env.support_weight=0"],
    },
    Variant {
        id: "learned-std",
        sets: &["trpo.policy.std_schedule=null"],
    },
    Variant {
        id: "foot-weight-2",
        sets: &["env.foot_weight=2"],
    },
    Variant {
        id: "kl-0.02",
        sets: &["trpo.step_size=0.02"],
    },
];
