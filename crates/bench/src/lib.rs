//! Benchmarks of `cassie-rl` live in `benches/`: `cargo bench -p rl-bench`.
