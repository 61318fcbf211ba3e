//! Our Gymnasium v5 tasks against Gymnasium's: the compiled models' figures, and one step
//! from every recorded state (traces of gymnasium 1.4.0 on MuJoCo 3.17.0) giving the same
//! observation, reward and flags. The reference data live outside the repository: the
//! folder `GYMNASIUM_REFERENCE_DIR` names (absolute, or relative to the repository root), by
//! default `../shared/reference/gymnasium`. Absent, these tests say they skipped; with
//! `GYMNASIUM_REFERENCE_REQUIRED` set (as `.ci/run` sets it) they fail.

#![cfg(feature = "mujoco")]

use std::path::PathBuf;

use mujoco_rs::prelude::*;
use rl_core::Env;
use rl_envs::gymnasium::{InvertedDoublePendulum, InvertedPendulum, Locomotion, LocomotionTask};

mod common;

/// Gymnasium's reference file `name` (see the module docs), or `None` when absent.
fn reference_file(name: &str) -> Option<PathBuf> {
    common::reference_file_in(
        "GYMNASIUM_REFERENCE_DIR",
        "../shared/reference/gymnasium",
        "GYMNASIUM_REFERENCE_REQUIRED",
        name,
    )
}

fn close(ours: f64, theirs: f64) -> bool {
    (ours - theirs).abs() <= 1e-6_f64.max(1e-6 * theirs.abs())
}

fn same_figures(ours: &MjModel, theirs: &MjModel) {
    assert_eq!(
        (ours.ffi().nq, ours.ffi().nv, ours.ffi().nu),
        (theirs.ffi().nq, theirs.ffi().nv, theirs.ffi().nu)
    );
    assert_eq!(ours.opt().timestep, theirs.opt().timestep);
    assert_eq!(ours.opt().integrator, theirs.opt().integrator);
    assert_eq!(ours.opt().gravity, theirs.opt().gravity);
    assert_eq!(ours.body_mass(), theirs.body_mass());
    assert_eq!(ours.body_inertia(), theirs.body_inertia());
    assert_eq!(ours.body_pos(), theirs.body_pos());
    assert_eq!(ours.body_ipos(), theirs.body_ipos());
    assert_eq!(ours.jnt_range(), theirs.jnt_range());
    assert_eq!(ours.jnt_limited(), theirs.jnt_limited());
    assert_eq!(ours.dof_damping(), theirs.dof_damping());
    assert_eq!(ours.dof_armature(), theirs.dof_armature());
    assert_eq!(ours.actuator_gear(), theirs.actuator_gear());
    assert_eq!(ours.actuator_ctrlrange(), theirs.actuator_ctrlrange());
    assert_eq!(ours.geom_size(), theirs.geom_size());
    assert_eq!(ours.jnt_margin(), theirs.jnt_margin());
    assert_eq!(ours.site_pos(), theirs.site_pos());
    // What contacts, limits and passive forces depend on (the locomotion tasks).
    assert_eq!(ours.opt().density, theirs.opt().density);
    assert_eq!(ours.opt().viscosity, theirs.opt().viscosity);
    assert_eq!(ours.qpos0(), theirs.qpos0());
    assert_eq!(ours.geom_friction(), theirs.geom_friction());
    assert_eq!(ours.geom_solref(), theirs.geom_solref());
    assert_eq!(ours.geom_solimp(), theirs.geom_solimp());
    assert_eq!(ours.geom_margin(), theirs.geom_margin());
    assert_eq!(ours.geom_condim(), theirs.geom_condim());
    assert_eq!(ours.geom_contype(), theirs.geom_contype());
    assert_eq!(ours.geom_conaffinity(), theirs.geom_conaffinity());
    assert_eq!(ours.geom_pos(), theirs.geom_pos());
    assert_eq!(ours.geom_quat(), theirs.geom_quat());
    assert_eq!(ours.jnt_stiffness(), theirs.jnt_stiffness());
    assert_eq!(ours.jnt_solref(), theirs.jnt_solref());
    assert_eq!(ours.jnt_solimp(), theirs.jnt_solimp());
    assert_eq!(ours.jnt_pos(), theirs.jnt_pos());
    assert_eq!(ours.jnt_axis(), theirs.jnt_axis());
    assert_eq!(ours.dof_frictionloss(), theirs.dof_frictionloss());
}

/// The recorded steps of `file`: each with the state before it.
fn recorded_steps(file: &str) -> Option<Vec<serde_json::Value>> {
    let trace = reference_file(file)?;
    let trace: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(trace).unwrap()).unwrap();
    let cases = trace["cases"].as_array().unwrap();
    Some(
        cases
            .iter()
            .flat_map(|c| c["steps"].as_array().unwrap().clone())
            .collect(),
    )
}

fn vector(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The state a recorded step starts from (Gymnasium's `set_state`: positions, velocities,
/// the solver's warm start, the time) and the action it took.
struct Before {
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    warmstart: Vec<f64>,
    time: f64,
    action: Vec<f32>,
}

fn before(step: &serde_json::Value) -> Before {
    Before {
        qpos: vector(&step["qpos_before"]),
        qvel: vector(&step["qvel_before"]),
        warmstart: vector(&step["qacc_warmstart_before"]),
        time: step["time_before"].as_f64().unwrap(),
        action: vector(&step["action"]).iter().map(|&a| a as f32).collect(),
    }
}

#[test]
fn the_inverted_pendulum_model_has_gymnasiums_figures() {
    let Some(xml) = reference_file("inverted_pendulum.xml") else {
        return;
    };
    let theirs = MjModel::from_xml(&xml).unwrap();
    let env = InvertedPendulum::new().unwrap();
    same_figures(env.model(), &theirs);
}

#[test]
fn one_step_from_every_recorded_state_is_gymnasiums_inverted_pendulum_step() {
    let Some(trace) = reference_file("InvertedPendulum-v5.json") else {
        return;
    };
    let trace: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(trace).unwrap()).unwrap();
    let vector = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let mut env = InvertedPendulum::new().unwrap();
    let mut checked = 0;
    for case in trace["cases"].as_array().unwrap() {
        for step in case["steps"].as_array().unwrap() {
            env.reset(Some(0));
            let b = before(step);
            env.set_state(&b.qpos, &b.qvel, &b.warmstart, b.time)
                .unwrap();
            let ours = env.step(&b.action).unwrap();
            let expected = vector(&step["obs"]);
            for (o, e) in env.observation_f64().iter().zip(&expected) {
                assert!(close(*o, *e), "obs {o} vs {e} at step {checked}");
            }
            assert_eq!(ours.reward, step["reward"].as_f64().unwrap());
            assert_eq!(
                ours.reward,
                step["info"]["reward_survive"].as_f64().unwrap()
            );
            assert_eq!(ours.terminated, step["terminated"].as_bool().unwrap());
            assert_eq!(ours.truncated, step["truncated"].as_bool().unwrap());
            checked += 1;
        }
    }
    // Four recorded episodes of random actions: the pole falls within a dozen steps each.
    assert!(checked >= 40, "{checked} steps");
}

#[test]
fn a_seeded_reset_is_uniform_within_the_reset_noise() {
    let mut env = InvertedPendulum::new().unwrap();
    let starts: Vec<Vec<f32>> = (0..200).map(|seed| env.reset(Some(seed))).collect();
    assert_eq!(
        env.reset(Some(7)),
        starts[7],
        "a seed gives its start again"
    );
    let all: Vec<f64> = starts.iter().flatten().map(|&x| f64::from(x)).collect();
    assert!(
        all.iter()
            .all(|x| x.abs() <= InvertedPendulum::RESET_NOISE_SCALE + 1e-9)
    );
    let mean = all.iter().sum::<f64>() / all.len() as f64;
    let var = all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / all.len() as f64;
    // Uniform on [-0.01, 0.01]: mean 0, variance 0.01^2 / 3.
    assert!(mean.abs() < 1e-3, "{mean}");
    assert!((var / (1e-4 / 3.0) - 1.0).abs() < 0.15, "{var}");
}

#[test]
fn the_double_pendulum_model_has_gymnasiums_figures() {
    let Some(xml) = reference_file("inverted_double_pendulum.xml") else {
        return;
    };
    let theirs = MjModel::from_xml(&xml).unwrap();
    same_figures(InvertedDoublePendulum::new().unwrap().model(), &theirs);
}

#[test]
fn one_step_from_every_recorded_state_is_gymnasiums_double_pendulum_step() {
    let Some(steps) = recorded_steps("InvertedDoublePendulum-v5.json") else {
        return;
    };
    let mut env = InvertedDoublePendulum::new().unwrap();
    for (n, step) in steps.iter().enumerate() {
        env.reset(Some(0));
        let b = before(step);
        env.set_state(&b.qpos, &b.qvel, &b.warmstart, b.time)
            .unwrap();
        let ours = env.step(&b.action).unwrap();
        for (o, e) in env.observation_f64().iter().zip(&vector(&step["obs"])) {
            assert!(close(*o, *e), "obs {o} vs {e} at step {n}");
        }
        assert!(
            close(ours.reward, step["reward"].as_f64().unwrap()),
            "reward at step {n}"
        );
        let info = &step["info"];
        let terms = env.last_reward();
        assert_eq!(
            terms.reward_survive,
            info["reward_survive"].as_f64().unwrap()
        );
        assert!(close(
            terms.distance_penalty,
            info["distance_penalty"].as_f64().unwrap()
        ));
        assert!(close(
            terms.velocity_penalty,
            info["velocity_penalty"].as_f64().unwrap()
        ));
        assert_eq!(
            ours.terminated,
            step["terminated"].as_bool().unwrap(),
            "step {n}"
        );
        assert_eq!(ours.truncated, step["truncated"].as_bool().unwrap());
    }
    assert!(steps.len() >= 30, "{} steps", steps.len());
}

#[test]
fn a_seeded_double_pendulum_reset_has_gymnasiums_noise() {
    let mut env = InvertedDoublePendulum::new().unwrap();
    let mut positions = Vec::new();
    let mut speeds = Vec::new();
    for seed in 0..300 {
        env.reset(Some(seed));
        positions.extend(env.positions());
        speeds.extend(env.observation_f64()[5..8].iter().copied());
    }
    assert!(
        positions
            .iter()
            .all(|x| x.abs() <= InvertedDoublePendulum::RESET_NOISE_SCALE + 1e-12)
    );
    let var = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
    };
    // Uniform within +-0.1 (variance 0.01 / 3) and normal with std 0.1 (variance 0.01).
    assert!(
        (var(&positions) / (0.01 / 3.0) - 1.0).abs() < 0.15,
        "{}",
        var(&positions)
    );
    assert!((var(&speeds) / 0.01 - 1.0).abs() < 0.15, "{}", var(&speeds));
}

/// Gymnasium's model file and trace of a locomotion task.
fn locomotion_files(task: LocomotionTask) -> (&'static str, &'static str) {
    match task {
        LocomotionTask::Hopper => ("hopper.xml", "Hopper-v5.json"),
        LocomotionTask::Walker2d => ("walker2d_v5.xml", "Walker2d-v5.json"),
        LocomotionTask::HalfCheetah => ("half_cheetah.xml", "HalfCheetah-v5.json"),
        LocomotionTask::Swimmer => ("swimmer.xml", "Swimmer-v5.json"),
    }
}

#[test]
fn the_locomotion_models_have_gymnasiums_figures() {
    for task in LocomotionTask::ALL {
        let Some(xml) = reference_file(locomotion_files(task).0) else {
            return;
        };
        let theirs = MjModel::from_xml(&xml).unwrap();
        same_figures(Locomotion::new(task).unwrap().model(), &theirs);
    }
}

/// One step from every recorded state of `task`: Gymnasium's observation, reward, flags and
/// every `info` value (and no other `info` key).
fn one_step_from_every_recorded_state(task: LocomotionTask) {
    let Some(steps) = recorded_steps(locomotion_files(task).1) else {
        return;
    };
    let mut env = Locomotion::new(task).unwrap();
    for (n, step) in steps.iter().enumerate() {
        env.reset(Some(0));
        let b = before(step);
        env.set_state(&b.qpos, &b.qvel, &b.warmstart, b.time)
            .unwrap();
        let ours = env.step(&b.action).unwrap();
        let expected = vector(&step["obs"]);
        assert_eq!(env.observation_f64().len(), expected.len());
        for (i, (o, e)) in env.observation_f64().iter().zip(&expected).enumerate() {
            assert!(close(*o, *e), "{task:?} obs[{i}] {o} vs {e} at step {n}");
        }
        let reward = step["reward"].as_f64().unwrap();
        assert!(
            close(ours.reward, reward),
            "{task:?} reward {} vs {reward} at step {n}",
            ours.reward
        );
        let info = step["info"].as_object().unwrap();
        let keys: Vec<&str> = env.info().iter().map(|(k, _)| *k).collect();
        let theirs: Vec<&str> = info.keys().map(String::as_str).collect();
        assert_eq!(
            keys.len(),
            theirs.len(),
            "{task:?} info keys {keys:?} vs {theirs:?}"
        );
        for (key, value) in env.info() {
            let expected = info[key].as_f64().unwrap();
            assert!(
                close(value, expected),
                "{task:?} {key} {value} vs {expected} at step {n}"
            );
        }
        assert_eq!(
            ours.terminated,
            step["terminated"].as_bool().unwrap(),
            "{task:?} step {n}"
        );
        assert_eq!(ours.truncated, step["truncated"].as_bool().unwrap());
    }
    assert!(steps.len() >= 100, "{task:?}: {} steps", steps.len());
}

#[test]
fn one_step_from_every_recorded_state_is_gymnasiums_hopper_step() {
    one_step_from_every_recorded_state(LocomotionTask::Hopper);
}

#[test]
fn one_step_from_every_recorded_state_is_gymnasiums_walker2d_step() {
    one_step_from_every_recorded_state(LocomotionTask::Walker2d);
}

#[test]
fn one_step_from_every_recorded_state_is_gymnasiums_half_cheetah_step() {
    one_step_from_every_recorded_state(LocomotionTask::HalfCheetah);
}

#[test]
fn one_step_from_every_recorded_state_is_gymnasiums_swimmer_step() {
    one_step_from_every_recorded_state(LocomotionTask::Swimmer);
}

/// Variance of `v` about its mean.
fn variance(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
}

#[test]
fn a_seeded_locomotion_reset_has_gymnasiums_noise() {
    for task in LocomotionTask::ALL {
        let spec = task.spec();
        let mut env = Locomotion::new(task).unwrap();
        let rest = env.model().qpos0().to_vec();
        assert_eq!(
            env.reset(Some(3)),
            env.reset(Some(3)),
            "{task:?}: a seed repeats"
        );
        let (mut positions, mut velocities) = (Vec::new(), Vec::new());
        for seed in 0..300 {
            env.reset(Some(seed));
            positions.extend(env.data().qpos().iter().zip(&rest).map(|(q, r)| q - r));
            velocities.extend(env.data().qvel().iter().copied());
            assert!(env.is_healthy(), "{task:?}: an unhealthy start");
        }
        let s = spec.reset_noise_scale;
        assert!(
            positions.iter().all(|x| x.abs() <= s * (1.0 + 1e-9)),
            "{task:?}"
        );
        let uniform = s * s / 3.0;
        assert!(
            (variance(&positions) / uniform - 1.0).abs() < 0.15,
            "{task:?} positions"
        );
        let expected = match spec.velocity_noise {
            rl_envs::gymnasium::VelocityNoise::Uniform => uniform,
            rl_envs::gymnasium::VelocityNoise::Normal => s * s,
        };
        assert!(
            (variance(&velocities) / expected - 1.0).abs() < 0.15,
            "{task:?} velocities"
        );
    }
}
