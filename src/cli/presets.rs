//! The presets built into the binary for `suite` and `results`, and their `--quick` form.

/// The presets `suite` and `results` train on, with those they extend, built into the
/// binary (the files in configs/).
pub const PRESETS: [(&str, &str); 16] = [
    (
        "cassie-operational-space-study.json",
        include_str!("../../configs/cassie-operational-space-study.json"),
    ),
    (
        "cassie-operational-space-tuned.json",
        include_str!("../../configs/cassie-operational-space-tuned.json"),
    ),
    (
        "cassie-operational-space-steady.json",
        include_str!("../../configs/cassie-operational-space-steady.json"),
    ),
    (
        "cassie-operational-space-pushed.json",
        include_str!("../../configs/cassie-operational-space-pushed.json"),
    ),
    (
        "cassie-torque-study.json",
        include_str!("../../configs/cassie-torque-study.json"),
    ),
    (
        "cassie-torque-tuned.json",
        include_str!("../../configs/cassie-torque-tuned.json"),
    ),
    (
        "cassie-torque-pushed.json",
        include_str!("../../configs/cassie-torque-pushed.json"),
    ),
    (
        "cassie-torque-height.json",
        include_str!("../../configs/cassie-torque-height.json"),
    ),
    (
        "cassie-walk.json",
        include_str!("../../configs/cassie-walk.json"),
    ),
    ("pendulum.json", include_str!("../../configs/pendulum.json")),
    (
        "inverted-pendulum.json",
        include_str!("../../configs/inverted-pendulum.json"),
    ),
    (
        "inverted-double-pendulum.json",
        include_str!("../../configs/inverted-double-pendulum.json"),
    ),
    ("hopper.json", include_str!("../../configs/hopper.json")),
    ("walker2d.json", include_str!("../../configs/walker2d.json")),
    (
        "half-cheetah.json",
        include_str!("../../configs/half-cheetah.json"),
    ),
    ("swimmer.json", include_str!("../../configs/swimmer.json")),
];

/// `--quick`'s settings over every preset's (`suite`, `results`): batches of two short
/// paths and (with [`QUICK_STEPS`]) two iterations. A smoke test of the whole pipeline, not
/// a result.
pub const QUICK_SETS: [&str; 6] = [
    "trpo.batch_size=400",
    "trpo.max_path_length=200",
    "ppo.batch_size=400",
    "ppo.max_path_length=200",
    "reinforce.batch_size=400",
    "reinforce.max_path_length=200",
];

/// `--quick`'s budget per run.
pub const QUICK_STEPS: u64 = 800;
