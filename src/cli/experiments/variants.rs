//! The variant lists of the experiments that have them: the Pendulum searches and the
//! torque pushed preset's ablation.

use super::Variant;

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
pub const PENDULUM_PPO_VARIANTS: &[Variant] = &[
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
/// own: the learned std without its schedule (the mean action came to need the noise), the
/// study's foot term back (it charges the step a recovery needs), and the tuned preset's KL
/// radius back (with it the stance that rode out the pushes was lost again).
pub const TORQUE_PUSHED_VARIANTS: &[Variant] = &[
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
