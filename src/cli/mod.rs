//! The `cassie-rl` command line's pieces: one file per command, plus what they share. The
//! binary only parses, calls the runner (`rl_runner`) and prints; nothing here is public API.

pub mod args;
pub mod build;
pub mod compare;
pub mod console;
pub mod draw;
pub mod evaluate;
pub mod experiments;
pub mod interrupt;
pub mod output;
pub mod plot;
pub mod presets;
pub mod render;
pub mod results;
pub mod suite;
pub mod train;
