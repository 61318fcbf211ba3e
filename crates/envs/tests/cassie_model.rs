//! Fidelity of our planar Cassie model against the reference derivative of Agility Robotics'
//! model (read from `CASSIE_REFERENCE_DIR` at test time, see `common`).
#![cfg(feature = "mujoco")]

use mujoco_rs::prelude::*;
mod common;

/// The reference planar derivative, or `None` (the test skips) when it is absent.
fn reference() -> Option<MjModel> {
    let path = common::reference_file("cassie_planar_scene_nomesh.xml")?;
    Some(rl_envs::mujoco_model::load_model(path).unwrap())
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
    let Some(r) = reference() else {
        return;
    };
    let o = ours();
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
            .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, name)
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
    let Some(r) = reference() else {
        return;
    };
    let o = ours();
    let key = r.name_to_id(MjtObjBase::mjOBJ_KEY, "stand").unwrap();
    let nq = r.ffi().nq as usize;
    let qpos = r.key_qpos()[key * nq..(key + 1) * nq].to_vec();
    let (tr, to) = (time_to_fall(&r, &qpos), time_to_fall(&o, &qpos));
    eprintln!("fall below 0.5 m: reference {tr:.4} s, ours {to:.4} s");
    assert!((to / tr - 1.0).abs() <= 0.25, "ours {to} vs reference {tr}");
}

/// Pelvis height after 2 s of the joint PD of NOTES (at 200 Hz, torques held for 10 physics
/// steps) holding every motor at its angle in `qpos`, started at rest from `qpos`.
fn settled_height(m: &MjModel, qpos: &[f64]) -> f64 {
    let gains = |name: &str| match name.split_once('-').map(|(_, j)| j) {
        Some("hip-roll") | Some("hip-yaw") => (400.0, 20.0),
        Some("hip-pitch") | Some("knee") => (2500.0, 25.0),
        _ => (800.0, 20.0),
    };
    let motors: Vec<(usize, usize, usize, f64, f64, f64)> = (0..m.ffi().nu as usize)
        .map(|a| {
            let joint = m.actuator_trnid()[a][0] as usize;
            let (kp, kd) = gains(m.id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a).unwrap());
            let q = m.jnt_qposadr()[joint] as usize;
            (a, q, m.jnt_dofadr()[joint] as usize, kp, kd, qpos[q])
        })
        .collect();
    let mut d = MjData::new(m);
    d.qpos_mut().copy_from_slice(qpos);
    d.forward();
    for _ in 0..400 {
        let torques: Vec<(usize, f64)> = motors
            .iter()
            .map(|&(a, q, v, kp, kd, target)| {
                let tau = kp * (target - d.qpos()[q]) - kd * d.qvel()[v];
                let (lo, hi) = (m.actuator_ctrlrange()[a][0], m.actuator_ctrlrange()[a][1]);
                (a, (tau / m.actuator_gear()[a][0]).clamp(lo, hi))
            })
            .collect();
        for (a, c) in torques {
            d.ctrl_mut()[a] = c;
        }
        for _ in 0..10 {
            d.step();
        }
    }
    d.qpos()[1]
}

/// Settled standing height, measured the same way on both models: from the reference's
/// spring-settled `stand` keyframe, the joint PD holds its joint angles for 2 s.
#[test]
fn held_standing_it_settles_at_the_reference_height() {
    let Some(r) = reference() else {
        return;
    };
    let o = ours();
    let key = r.name_to_id(MjtObjBase::mjOBJ_KEY, "stand").unwrap();
    let nq = r.ffi().nq as usize;
    let qpos = r.key_qpos()[key * nq..(key + 1) * nq].to_vec();
    let (hr, ho) = (settled_height(&r, &qpos), settled_height(&o, &qpos));
    eprintln!("settled pelvis height: reference {hr:.4} m, ours {ho:.4} m");
    assert!((ho - hr).abs() <= 0.01, "ours {ho} vs reference {hr}");
    assert!((ho - 0.965).abs() <= 0.01, "ours {ho} vs the nominal 0.965");
}

/// Every compiled figure of the two models: body frames, centres of mass, principal inertias,
/// joint ranges, springs, damping, rotor inertias, collision geometry.
#[test]
fn every_compiled_figure_matches_the_reference() {
    let Some(r) = reference() else {
        return;
    };
    let o = ours();
    let mut mismatches = Vec::new();
    let mut cmp = |what: &str, a: Vec<f64>, b: Vec<f64>| {
        assert_eq!(a.len(), b.len(), "{what}: sizes differ");
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            if (x - y).abs() > 1e-9 * (1.0 + x.abs()) {
                mismatches.push(format!("{what}[{i}]: reference {x}, ours {y}"));
            }
        }
    };
    let f3 = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
    let f4 = |v: &[[f64; 4]]| v.iter().flatten().copied().collect::<Vec<_>>();
    let f2 = |v: &[[f64; 2]]| v.iter().flatten().copied().collect::<Vec<_>>();
    let fi = |v: &[i32]| v.iter().map(|&x| x as f64).collect::<Vec<_>>();
    cmp("body_pos", f3(r.body_pos()), f3(o.body_pos()));
    cmp("body_quat", f4(r.body_quat()), f4(o.body_quat()));
    cmp("body_ipos", f3(r.body_ipos()), f3(o.body_ipos()));
    cmp("body_iquat", f4(r.body_iquat()), f4(o.body_iquat()));
    cmp("body_inertia", f3(r.body_inertia()), f3(o.body_inertia()));
    cmp(
        "dof_damping",
        r.dof_damping().to_vec(),
        o.dof_damping().to_vec(),
    );
    cmp(
        "dof_armature",
        r.dof_armature().to_vec(),
        o.dof_armature().to_vec(),
    );
    cmp(
        "jnt_stiffness",
        r.jnt_stiffness().to_vec(),
        o.jnt_stiffness().to_vec(),
    );
    cmp("jnt_range", f2(r.jnt_range()), f2(o.jnt_range()));
    cmp("qpos0", r.qpos0().to_vec(), o.qpos0().to_vec());
    cmp(
        "qpos_spring",
        r.qpos_spring().to_vec(),
        o.qpos_spring().to_vec(),
    );
    cmp("geom_size", f3(r.geom_size()), f3(o.geom_size()));
    cmp("geom_pos", f3(r.geom_pos()), f3(o.geom_pos()));
    cmp("geom_contype", fi(r.geom_contype()), fi(o.geom_contype()));
    cmp(
        "geom_conaffinity",
        fi(r.geom_conaffinity()),
        fi(o.geom_conaffinity()),
    );
    assert!(
        mismatches.is_empty(),
        "{} mismatches:\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}
