//! The parallel sampler on the shipped envs: the batches of the serial sampler, bit for bit,
//! for 1 to 4 threads, over consecutive batches (so the path count carries over).

use rl_core::tensor::cpu_device;
use rl_core::{
    Env, EnvFactory, GaussianMlpConfig, GaussianMlpPolicy, ParallelSampler, Sampler, SerialSampler,
};

fn same_batches_for_any_thread_count<F>(factory: F, max_path_length: usize, batches: &[usize])
where
    F: EnvFactory,
    F::Env: Send,
{
    let env = factory.make();
    let (od, ad) = (env.observation_space().dim(), env.action_space().dim());
    let config = GaussianMlpConfig {
        init_std: 2.0,
        ..GaussianMlpConfig::default()
    };
    let policy = GaussianMlpPolicy::new(od, ad, &config, 3, &cpu_device()).unwrap();
    let mut serial = SerialSampler::new(&factory, max_path_length, 17).unwrap();
    let expected: Vec<_> = batches
        .iter()
        .map(|&n| serial.obtain_samples(&policy, n).unwrap())
        .collect();
    for threads in 1..=4 {
        let mut parallel = ParallelSampler::new(&factory, threads, max_path_length, 17).unwrap();
        for (i, (&n, want)) in batches.iter().zip(&expected).enumerate() {
            let got = parallel.obtain_samples(&policy, n).unwrap();
            assert!(got == *want, "{threads} threads: batch {i} differs");
        }
    }
}

#[test]
fn pendulum_batches_do_not_depend_on_the_thread_count() {
    same_batches_for_any_thread_count(rl_envs::Pendulum::new, 200, &[1000, 450, 1]);
}

#[cfg(feature = "mujoco")]
#[test]
fn cassie_stand_batches_do_not_depend_on_the_thread_count_in_either_action_space() {
    use rl_envs::cassie::{CassieActionSpace, StandingCassie};
    let cassie = StandingCassie::builtin().unwrap();
    for kind in [
        CassieActionSpace::Torque,
        CassieActionSpace::OperationalSpace,
    ] {
        let model = cassie.clone();
        let factory = move || model.env(kind).unwrap();
        same_batches_for_any_thread_count(factory, 300, &[1200, 700]);
    }
}
