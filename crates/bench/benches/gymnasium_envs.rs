//! Gymnasium's MuJoCo tasks: env steps per second of our env (`Env::step`: the frame-skipped
//! physics, observation, reward, health check) against the raw `mj_step` x frame skip of the
//! same model, on one thread and on two threads side by side (one env each).
//! `cargo xtask bench --bench gymnasium_envs`.
//!
//! Both loops replay the same 2000 actions (uniform in [-1, 1], scaled by 0.3 so that the
//! legged tasks stay up for a while) and start over at the same steps: the env resets where
//! its episode ended, the raw loop resets the model to its rest pose there.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

#[cfg(feature = "mujoco")]
mod tasks {
    use std::time::{Duration, Instant};

    use mujoco_rs::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rl_core::Env;
    use rl_envs::gymnasium::{
        INVERTED_DOUBLE_PENDULUM_MJCF, INVERTED_PENDULUM_MJCF, InvertedDoublePendulum,
        InvertedPendulum, Locomotion, LocomotionTask,
    };

    /// Steps in one replay.
    pub const STEPS: usize = 2000;

    /// One task: how to make its env, its model file and frame skip.
    pub struct Task {
        pub name: &'static str,
        pub make: fn() -> Box<dyn Env>,
        pub mjcf: &'static str,
        pub frame_skip: usize,
    }

    pub fn all() -> Vec<Task> {
        let mut tasks: Vec<Task> = LocomotionTask::ALL
            .iter()
            .map(|&t| Task {
                name: t.spec().gymnasium_id,
                make: match t {
                    LocomotionTask::Hopper => || Box::new(loco(LocomotionTask::Hopper)),
                    LocomotionTask::Walker2d => || Box::new(loco(LocomotionTask::Walker2d)),
                    LocomotionTask::HalfCheetah => || Box::new(loco(LocomotionTask::HalfCheetah)),
                    LocomotionTask::Swimmer => || Box::new(loco(LocomotionTask::Swimmer)),
                },
                mjcf: t.spec().mjcf,
                frame_skip: t.spec().frame_skip,
            })
            .collect();
        tasks.push(Task {
            name: "InvertedPendulum-v5",
            make: || Box::new(InvertedPendulum::new().unwrap()),
            mjcf: INVERTED_PENDULUM_MJCF,
            frame_skip: 2,
        });
        tasks.push(Task {
            name: "InvertedDoublePendulum-v5",
            make: || Box::new(InvertedDoublePendulum::new().unwrap()),
            mjcf: INVERTED_DOUBLE_PENDULUM_MJCF,
            frame_skip: InvertedDoublePendulum::FRAME_SKIP,
        });
        tasks
    }

    fn loco(task: LocomotionTask) -> Locomotion {
        Locomotion::new(task).unwrap().with_action_clipping(true)
    }

    /// The actions and, per step, whether the env's episode ended there.
    pub struct Replay {
        actions: Vec<Vec<f32>>,
        ends: Vec<bool>,
    }

    impl Replay {
        pub fn new(task: &Task) -> Self {
            let mut env = (task.make)();
            let dim = env.action_space().dim();
            let mut rng = ChaCha8Rng::seed_from_u64(0);
            let actions: Vec<Vec<f32>> = (0..STEPS)
                .map(|_| {
                    (0..dim)
                        .map(|_| 0.3 * rng.random_range(-1.0..1.0))
                        .collect()
                })
                .collect();
            env.reset(Some(0));
            let ends = actions
                .iter()
                .map(|a| {
                    let s = env.step(a).unwrap();
                    let end = s.terminated || s.truncated;
                    if end {
                        env.reset(None);
                    }
                    end
                })
                .collect();
            Self { actions, ends }
        }

        /// Our env over the replay.
        pub fn env(&self, task: &Task) -> Duration {
            let mut env = (task.make)();
            env.reset(Some(0));
            let start = Instant::now();
            for (a, &end) in self.actions.iter().zip(&self.ends) {
                std::hint::black_box(env.step(a).unwrap());
                if end {
                    env.reset(None);
                }
            }
            start.elapsed()
        }

        /// `mj_step` x frame skip over the replay.
        pub fn raw(&self, task: &Task) -> Duration {
            let model = MjModel::from_xml_string(task.mjcf).unwrap();
            let mut data = MjData::new(&model);
            let start = Instant::now();
            for (a, &end) in self.actions.iter().zip(&self.ends) {
                for (c, &x) in data.ctrl_mut().iter_mut().zip(a) {
                    *c = f64::from(x);
                }
                for _ in 0..task.frame_skip {
                    data.step();
                }
                if end {
                    data.reset();
                    data.forward();
                }
            }
            std::hint::black_box(data.qpos()[0]);
            start.elapsed()
        }
    }

    /// `run` on `threads` threads at once, `iters` times each: the slowest thread's time.
    pub fn side_by_side(
        threads: usize,
        iters: u64,
        run: &(dyn Fn() -> Duration + Sync),
    ) -> Duration {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|_| s.spawn(|| (0..iters).map(|_| run()).sum::<Duration>()))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap())
                .max()
                .unwrap()
        })
    }
}

#[cfg(feature = "mujoco")]
fn gymnasium(c: &mut Criterion) {
    for task in tasks::all() {
        let replay = tasks::Replay::new(&task);
        let mut group = c.benchmark_group(task.name);
        group.sample_size(10);
        for threads in [1usize, 2] {
            // Elements: env steps over all threads, so steps/s compare across thread counts.
            group.throughput(Throughput::Elements((tasks::STEPS * threads) as u64));
            group.bench_with_input(BenchmarkId::new("env_step", threads), &threads, |b, &n| {
                b.iter_custom(|iters| tasks::side_by_side(n, iters, &|| replay.env(&task)))
            });
            group.bench_with_input(
                BenchmarkId::new("raw_mj_step_x_frame_skip", threads),
                &threads,
                |b, &n| b.iter_custom(|iters| tasks::side_by_side(n, iters, &|| replay.raw(&task))),
            );
        }
        group.finish();
    }
}

#[cfg(not(feature = "mujoco"))]
fn gymnasium(_: &mut Criterion) {
    eprintln!("gymnasium_envs: built without the `mujoco` feature; nothing to measure");
}

criterion_group!(benches, gymnasium);
criterion_main!(benches);
