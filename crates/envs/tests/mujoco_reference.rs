//! MuJoCo is linked and behaves as the reference notes measured: the reference planar Cassie
//! (read from `CASSIE_REFERENCE_DIR` at test time, see `common`) falls below 0.5 m in about 0.33 s with zero control.
#![cfg(feature = "mujoco")]

use mujoco_rs::prelude::*;
use rl_envs::mujoco_model::{load_model, mujoco_version};
mod common;

#[test]
fn the_linked_library_is_mujoco_3_17_0() {
    assert_eq!(mujoco_version(), "3.17.0");
}

#[test]
fn reference_planar_cassie_falls_in_about_a_third_of_a_second_with_zero_control() {
    let Some(path) = common::reference_file("cassie_planar_scene_nomesh.xml") else {
        return;
    };
    let model = load_model(path).unwrap();
    assert_eq!(
        (model.ffi().nq, model.ffi().nv, model.ffi().nu),
        (31, 29, 10)
    );
    let stand = model
        .name_to_id(MjtObjBase::mjOBJ_KEY, "stand")
        .expect("keyframe stand");
    let mut data = MjData::new(&model);
    data.reset_keyframe(stand).unwrap();
    let dt = model.opt().timestep;
    let mut t = 0.0;
    while data.qpos()[1] >= 0.5 && t < 2.0 {
        data.step();
        t += dt;
    }
    assert!(
        (t - 0.33).abs() <= 0.25 * 0.33,
        "fell below 0.5 m at {t:.3} s"
    );
}

#[test]
fn missing_and_malformed_model_files_are_errors_naming_the_file() {
    let err = load_model("/no/such/cassie.xml").unwrap_err().to_string();
    assert!(err.contains("/no/such/cassie.xml"), "{err}");
    let bad = std::env::temp_dir().join(format!("malformed-{}.xml", std::process::id()));
    std::fs::write(
        &bad,
        "<mujoco><worldbody><body><geom type='nonsense'/></body></worldbody></mujoco>",
    )
    .unwrap();
    let err = load_model(&bad).unwrap_err().to_string();
    assert!(
        err.contains(&bad.display().to_string()) && err.contains("MuJoCo"),
        "{err}"
    );
    std::fs::remove_file(bad).unwrap();
}
