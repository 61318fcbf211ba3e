//! Cassie's step rate: the `cassie-stand` env step (observation, reward, roll/yaw servo,
//! 10 physics steps) against the raw 10 `mj_step`s of the same model from the same standing
//! state, the env step in the operational-space action space (the task-space controller on
//! top), and the `cassie-walk` step (the same body plus clock, contact forces, periodic
//! reward and gait counters). `cargo xtask bench --bench mujoco_step`.

use criterion::{Criterion, criterion_group, criterion_main};

#[cfg(feature = "mujoco")]
fn cassie(c: &mut Criterion) {
    use mujoco_rs::prelude::*;
    use rl_core::Env;
    use rl_envs::cassie::{CassieActionSpace, CassieStand};

    let mut env = CassieStand::new(CassieActionSpace::Torque).unwrap();
    let stand = env.standing_pose().to_vec();
    let model = MjModel::from_xml_string(&rl_envs::cassie::planar_cassie_mjcf()).unwrap();
    let mut data = MjData::new(&model);
    let mut group = c.benchmark_group("cassie");
    group.throughput(criterion::Throughput::Elements(1));
    // Both run 200-step (1 s) episodes from the standing pose with the scripted controller's
    // first action held, so both simulate the same kind of motion (standing, then sagging).
    let action = {
        env.reset_to_standing_pose();
        env.pd_standing_action()
    };
    group.bench_function("raw_mj_step_x10_per_control_step", |b| {
        let mut k = 0;
        b.iter(|| {
            if k % 200 == 0 {
                data.reset();
                data.qpos_mut().copy_from_slice(&stand);
                data.forward();
            }
            k += 1;
            for _ in 0..10 {
                data.step();
            }
        })
    });
    group.bench_function("cassie_stand_env_step", |b| {
        let mut k = 0;
        b.iter(|| {
            if k % 200 == 0 {
                env.reset_to_standing_pose();
            }
            k += 1;
            std::hint::black_box(env.step(&action).unwrap())
        })
    });
    // The operational-space action space adds the task-space controller (mass matrix,
    // constraint projection, a 6x6 solve) once per control step; zero command stands still.
    let mut os_env = CassieStand::new(CassieActionSpace::OperationalSpace).unwrap();
    group.bench_function("cassie_stand_operational_space_env_step", |b| {
        let mut k = 0;
        b.iter(|| {
            if k % 200 == 0 {
                os_env.reset_to_standing_pose();
            }
            k += 1;
            std::hint::black_box(os_env.step(&[0.0; 7]).unwrap())
        })
    });
    // Walking adds the feet's contact forces (one pass, shared by counters and reward),
    // foot velocities and the clock to the torque step; the standing action held, as above.
    let mut walk = rl_envs::cassie::CassieWalk::new().unwrap();
    walk.set_command(Some(0.5)).unwrap();
    group.bench_function("cassie_walk_env_step", |b| {
        let mut k = 0;
        b.iter(|| {
            if k % 200 == 0 {
                walk.reset(Some(k as u64));
            }
            k += 1;
            std::hint::black_box(walk.step(&action).unwrap())
        })
    });
    group.finish();
}

#[cfg(not(feature = "mujoco"))]
fn cassie(_: &mut Criterion) {
    eprintln!("cassie benchmarks need the `mujoco` feature: cargo xtask bench");
}

criterion_group!(benches, cassie);
criterion_main!(benches);
