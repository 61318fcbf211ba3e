//! Fidelity of our planar Cassie model against the reference derivative of Agility Robotics'
//! model (read from `../shared` at test time).
#![cfg(feature = "mujoco")]

use mujoco_rs::prelude::*;
use std::path::PathBuf;

fn reference() -> MjModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/reference/agility_cassie/cassie_planar_scene_nomesh.xml");
    rl_envs::mujoco_model::load_model(path).unwrap()
}

fn ours() -> MjModel {
    MjModel::from_xml_string(&rl_envs::cassie::planar_cassie_mjcf()).expect("our model compiles")
}

fn body_masses(m: &MjModel) -> Vec<(String, f64)> {
    (1..m.ffi().nbody as usize)
        .map(|b| {
            (
                m.id_to_name(MjtObjBase::mjOBJ_BODY, b)
                    .unwrap_or_default()
                    .replace("cassie-", ""),
                m.body_mass()[b],
            )
        })
        .collect()
}

#[test]
fn sizes_masses_gears_and_control_ranges_match_the_reference() {
    let (r, o) = (reference(), ours());
    assert_eq!(
        (o.ffi().nq, o.ffi().nv, o.ffi().nu, o.ffi().neq),
        (r.ffi().nq, r.ffi().nv, r.ffi().nu, r.ffi().neq)
    );
    let (rm, om) = (body_masses(&r), body_masses(&o));
    let total = |v: &[(String, f64)]| v.iter().map(|x| x.1).sum::<f64>();
    assert!(
        (total(&om) / total(&rm) - 1.0).abs() < 0.005,
        "total mass {} vs {}",
        total(&om),
        total(&rm)
    );
    for (name, mass) in &rm {
        let ours = om
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("body {name} missing"))
            .1;
        assert!((ours / mass - 1.0).abs() < 0.01, "{name}: {ours} vs {mass}");
    }
    for a in 0..r.ffi().nu as usize {
        let name = r.id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a).unwrap();
        let b = o
            .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &name)
            .unwrap_or_else(|| panic!("motor {name} missing"));
        assert_eq!(
            o.actuator_gear()[b][0],
            r.actuator_gear()[a][0],
            "{name} gear"
        );
        assert_eq!(
            o.actuator_ctrlrange()[b],
            r.actuator_ctrlrange()[a],
            "{name} ctrlrange"
        );
    }
}

fn time_to_fall(m: &MjModel, qpos: &[f64]) -> f64 {
    let mut d = MjData::new(m);
    d.qpos_mut().copy_from_slice(qpos);
    d.forward();
    let mut t = 0.0;
    while d.qpos()[1] >= 0.5 && t < 3.0 {
        d.step();
        t += m.opt().timestep;
    }
    t
}

#[test]
fn with_zero_control_it_falls_as_fast_as_the_reference() {
    let (r, o) = (reference(), ours());
    let key = r.name_to_id(MjtObjBase::mjOBJ_KEY, "stand").unwrap();
    let nq = r.ffi().nq as usize;
    let qpos = r.key_qpos()[key * nq..(key + 1) * nq].to_vec();
    let (tr, to) = (time_to_fall(&r, &qpos), time_to_fall(&o, &qpos));
    eprintln!("fall below 0.5 m: reference {tr:.4} s, ours {to:.4} s");
    assert!((to / tr - 1.0).abs() <= 0.25, "ours {to} vs reference {tr}");
}
