//! The raw physics rate of our planar Cassie model: one 200 Hz control step = 10 `mj_step`s
//! of 0.5 ms, from the zero-control fall (contacts included). `cargo xtask bench`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

#[cfg(feature = "mujoco")]
fn cassie(c: &mut Criterion) {
    use mujoco_rs::prelude::*;
    let model = MjModel::from_xml_string(&rl_envs::cassie::planar_cassie_mjcf()).unwrap();
    let mut data = MjData::new(&model);
    let mut group = c.benchmark_group("cassie");
    group.throughput(Throughput::Elements(1));
    group.bench_function("raw_mj_step_x10_per_control_step", |b| {
        let mut steps = 0;
        b.iter(|| {
            if steps % 400 == 0 {
                data.reset(); // 2 s episodes, standing height from the model's default pose
                data.qpos_mut()[1] = 1.0;
            }
            steps += 1;
            for _ in 0..10 {
                data.step();
            }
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
