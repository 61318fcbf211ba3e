//! Any Cassie MJCF with a free joint (MuJoCo Menagerie's, read from
//! `CASSIE_REFERENCE_DIR` at test time, see `common`) made planar with `MjSpec`, and the standing task on it.
#![cfg(feature = "mujoco")]

use mujoco_rs::prelude::*;
use rl_core::Env;
use rl_envs::cassie::{CassieActionSpace, StandingCassie, load_planar_cassie};
mod common;

/// Sizes, and every body's mass, gear and control range, as the reference planar derivative.
fn assert_same_robot(planar: &MjModel, reference: &MjModel) {
    let (p, r) = (planar.ffi(), reference.ffi());
    assert_eq!((p.nq, p.nv, p.nu, p.neq), (r.nq, r.nv, r.nu, r.neq));
    for b in 1..r.nbody as usize {
        let name = reference.id_to_name(MjtObjBase::mjOBJ_BODY, b).unwrap();
        let ours = planar
            .name_to_id(MjtObjBase::mjOBJ_BODY, name)
            .unwrap_or_else(|| panic!("body {name} missing"));
        assert_eq!(planar.body_mass()[ours], reference.body_mass()[b], "{name}");
    }
    for a in 0..r.nu as usize {
        assert_eq!(
            planar.actuator_gear()[a][0],
            reference.actuator_gear()[a][0]
        );
        assert_eq!(
            planar.actuator_ctrlrange()[a],
            reference.actuator_ctrlrange()[a]
        );
    }
    for name in ["rootx", "rootz", "rooty", "left-foot-mid", "right-toe"] {
        let kind = if name.starts_with("root") {
            MjtObjBase::mjOBJ_JOINT
        } else {
            MjtObjBase::mjOBJ_SITE
        };
        assert!(planar.name_to_id(kind, name).is_some(), "{name} missing");
    }
}

/// Seconds until the pelvis is below 0.5 m with zero control, from `qpos`.
fn fall_time(model: &MjModel, qpos: &[f64]) -> f64 {
    let mut data = MjData::new(model);
    data.qpos_mut().copy_from_slice(qpos);
    data.forward();
    while data.qpos()[1] >= 0.5 && data.time() < 3.0 {
        data.step();
    }
    data.time()
}

#[test]
fn menagerie_cassie_with_its_free_joint_becomes_the_reference_planar_robot() {
    let Some(path) = common::reference_file("cassie_planar_scene_nomesh.xml") else {
        return;
    };
    let reference = rl_envs::mujoco_model::load_model(path).unwrap();
    for file in ["cassie.xml", "scene.xml"] {
        let Some(path) = common::reference_file(file) else {
            return;
        };
        let planar = load_planar_cassie(path).unwrap();
        assert_same_robot(&planar, &reference);
        let planes = (0..planar.ffi().ngeom as usize)
            .filter(|&g| planar.geom_type()[g] == MjtGeomBase::mjGEOM_PLANE)
            .count();
        assert_eq!(planes, 1, "{file}: one floor");
        // Same physics: the same fall with zero control from the reference's stand keyframe.
        let nq = reference.ffi().nq as usize;
        let key = reference
            .name_to_id(MjtObjBase::mjOBJ_KEY, "stand")
            .unwrap();
        let stand = reference.key_qpos()[key * nq..(key + 1) * nq].to_vec();
        let (ours, theirs) = (fall_time(&planar, &stand), fall_time(&reference, &stand));
        assert!(
            (ours - theirs).abs() < 1e-9,
            "{file}: fall at {ours} s vs {theirs} s"
        );
    }
}

#[test]
fn an_already_planar_model_is_kept_as_it_is() {
    let Some(path) = common::reference_file("cassie_planar_scene_nomesh.xml") else {
        return;
    };
    let reference = rl_envs::mujoco_model::load_model(&path).unwrap();
    let planar = load_planar_cassie(&path).unwrap();
    assert_same_robot(&planar, &reference);
    assert_eq!(planar.ffi().nkey, reference.ffi().nkey);
}

#[test]
fn the_standing_task_runs_on_menagerie_cassie() {
    let Some(path) = common::reference_file("cassie.xml") else {
        return;
    };
    let cassie = StandingCassie::from_file(path).unwrap();
    let height = cassie.standing_pose()[1];
    assert!((height - 0.965).abs() < 0.01, "stands at {height} m");
    let mut env = cassie.env(CassieActionSpace::OperationalSpace).unwrap();
    env.reset(Some(0));
    for step in 0..1000 {
        let s = env.step(&[0.0; 7]).unwrap();
        assert!(!s.terminated, "fell after {step} steps");
    }
}

#[test]
fn bad_model_files_give_errors_naming_the_file() {
    let missing = load_planar_cassie("/nonexistent/cassie.xml")
        .err()
        .unwrap()
        .to_string();
    assert!(missing.contains("/nonexistent/cassie.xml"), "{missing}");

    let dir = std::env::temp_dir().join(format!("cassie-rl-planarize-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let folder = load_planar_cassie(&dir).err().unwrap().to_string();
    assert!(folder.contains("is a folder"), "{folder}");
    let folder = StandingCassie::from_file(&dir).err().unwrap().to_string();
    assert!(folder.contains("is a folder"), "{folder}");
    let malformed = dir.join("malformed.xml");
    std::fs::write(&malformed, "<mujoco><worldbody><body></mujoco>").unwrap();
    let e = load_planar_cassie(&malformed).err().unwrap().to_string();
    assert!(e.contains("malformed.xml") && e.contains("MuJoCo"), "{e}");

    let no_pelvis = dir.join("no_pelvis.xml");
    std::fs::write(
        &no_pelvis,
        "<mujoco><worldbody><body name=\"box\"><freejoint/><geom size=\"0.1\"/></body></worldbody></mujoco>",
    )
    .unwrap();
    let e = load_planar_cassie(&no_pelvis).err().unwrap().to_string();
    assert!(e.contains("no_pelvis.xml") && e.contains("pelvis"), "{e}");

    let no_legs = dir.join("no_legs.xml");
    std::fs::write(
        &no_legs,
        "<mujoco><worldbody><body name=\"pelvis\"><freejoint/><geom size=\"0.1\"/></body></worldbody></mujoco>",
    )
    .unwrap();
    let e = StandingCassie::from_file(&no_legs)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("no_legs.xml") && e.contains("left-foot"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
