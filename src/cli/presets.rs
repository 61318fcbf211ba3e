//! The presets built into the binary for `suite` and `results`.

/// The presets `suite` and `results` train on, with those they extend, built into the
/// binary (the files in configs/).
pub const PRESETS: [(&str, &str); 7] = [
    (
        "cassie-operational-space-study.json",
        include_str!("../../configs/cassie-operational-space-study.json"),
    ),
    (
        "cassie-operational-space-tuned.json",
        include_str!("../../configs/cassie-operational-space-tuned.json"),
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
        "cassie-walk.json",
        include_str!("../../configs/cassie-walk.json"),
    ),
    ("pendulum.json", include_str!("../../configs/pendulum.json")),
];
