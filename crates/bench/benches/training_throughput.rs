//! Where a Cassie training run's time goes, and how it scales with sampler threads, each
//! ratio measured in this one run: the raw physics rate of the model (10 `mj_step`s per
//! control step), then TRPO with the study's settings (batch 15000, paths of 1000, linear
//! baseline, Fisher products on 10% of the batch) on 1 and 2 threads, in both action spaces.
//!
//! `cargo xtask bench --bench training_throughput` (`THROUGHPUT_ITERATIONS`, default 6,
//! iterations per run). Prints a markdown table; docs/performance.md holds the figures.
//!
//! Two measures of the overhead over the physics: the training rate against a raw loop that
//! steps the model from the standing pose with zero control until the pelvis falls below
//! 0.5 m, then resets (the kind of motion early batches hold, but not the same motion); and,
//! exactly, the share of each thread's time spent in the physics substeps of the very steps
//! being trained on ([`rl_envs::cassie::physics_seconds`]). The raw loop also runs on two
//! threads at once: the machine's own ceiling for two-thread scaling. Both thread counts
//! collect the very same batches (the sampler is deterministic), so their rates compare the
//! same work.

#[cfg(feature = "mujoco")]
fn main() {
    use rl_envs::cassie::{CassieActionSpace, StandingCassie};
    let iterations: usize = std::env::var("THROUGHPUT_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6);
    let cassie = StandingCassie::builtin().expect("the built-in model loads");
    let raw = raw_control_steps_per_second(&cassie, 3.0);
    let raw_two = std::thread::scope(|s| {
        let a = s.spawn(|| raw_control_steps_per_second(&cassie, 3.0));
        let b = s.spawn(|| raw_control_steps_per_second(&cassie, 3.0));
        a.join().unwrap() + b.join().unwrap()
    });
    println!(
        "raw physics, zero-control falls: {raw:.0} control steps/s on one thread (10 mj_step \
         each); {raw_two:.0} on two threads together ({:.2}x: this machine's ceiling)\n",
        raw_two / raw
    );
    println!(
        "| action space | threads | env steps/s | vs 1 thread | physics share of thread time | physics rate per thread | sampling | baseline | update |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for kind in [
        CassieActionSpace::Torque,
        CassieActionSpace::OperationalSpace,
    ] {
        let mut one_thread = None;
        for threads in [1, 2] {
            let run = train(&cassie, kind, threads, iterations);
            let rate = run.steps as f64 / run.wall;
            let speedup = one_thread.map_or(1.0, |r1: f64| rate / r1);
            one_thread.get_or_insert(rate);
            println!(
                "| {kind:?} | {threads} | {rate:.0} | {speedup:.2}x | {:.1}% | {:.0} steps/s | {:.1}% | {:.1}% | {:.1}% |",
                100.0 * run.physics / (threads as f64 * run.wall),
                run.steps as f64 / run.physics,
                100.0 * run.sampling / run.wall,
                100.0 * run.baseline / run.wall,
                100.0 * run.update / run.wall,
            );
        }
    }
}

#[cfg(feature = "mujoco")]
struct Run {
    steps: usize,
    wall: f64,
    /// Seconds in the physics substeps, summed over threads.
    physics: f64,
    sampling: f64,
    baseline: f64,
    update: f64,
}

/// Zero-control falls from the standing pose, reset below 0.5 m.
#[cfg(feature = "mujoco")]
fn raw_control_steps_per_second(cassie: &rl_envs::cassie::StandingCassie, seconds: f64) -> f64 {
    use mujoco_rs::prelude::*;
    let model = cassie.model().clone();
    let mut data = MjData::new(model);
    let stand = cassie.standing_pose().to_vec();
    let start = std::time::Instant::now();
    let mut control_steps = 0u64;
    let mut reset = true;
    while start.elapsed().as_secs_f64() < seconds {
        if reset {
            data.reset();
            data.qpos_mut().copy_from_slice(&stand);
            data.forward();
        }
        for _ in 0..10 {
            data.step();
        }
        control_steps += 1;
        reset = data.qpos()[1] < 0.5;
    }
    control_steps as f64 / start.elapsed().as_secs_f64()
}

/// TRPO with the study's settings for `iterations` iterations on `threads` sampler threads.
#[cfg(feature = "mujoco")]
fn train(
    cassie: &rl_envs::cassie::StandingCassie,
    kind: rl_envs::cassie::CassieActionSpace,
    threads: usize,
    iterations: usize,
) -> Run {
    use rl_algos::{Trpo, TrpoConfig};
    use rl_core::{LinearFeatureBaseline, ParallelSampler};
    let config = TrpoConfig::default();
    let model = cassie.clone();
    let factory = move || model.env(kind).expect("the env builds");
    let sampler = ParallelSampler::new(
        &factory,
        threads,
        config.common.max_path_length,
        config.common.seed,
    )
    .expect("a valid sampler");
    let baseline = LinearFeatureBaseline::new(18);
    let mut agent =
        Trpo::with_sampler(factory, baseline, sampler, config).expect("the study's config");
    let mut run = Run {
        steps: 0,
        wall: 0.0,
        physics: 0.0,
        sampling: 0.0,
        baseline: 0.0,
        update: 0.0,
    };
    let physics_before = rl_envs::cassie::physics_seconds();
    let start = std::time::Instant::now();
    for _ in 0..iterations {
        let stats = agent.train_iteration().expect("training runs");
        run.sampling += stats.times.time_sampling;
        run.baseline += stats.times.time_baseline;
        run.update += stats.times.time_update;
    }
    run.wall = start.elapsed().as_secs_f64();
    run.physics = rl_envs::cassie::physics_seconds() - physics_before;
    run.steps = agent.total_env_steps();
    run
}

#[cfg(not(feature = "mujoco"))]
fn main() {
    eprintln!("training_throughput needs MuJoCo: cargo xtask bench --bench training_throughput");
}
