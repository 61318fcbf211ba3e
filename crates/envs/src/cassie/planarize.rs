//! Loading any Cassie MJCF, such as MuJoCo Menagerie's free-floating `cassie.xml`, as the
//! planar robot of `cassie-stand`.

use std::path::Path;

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::MjtLimited;
use rl_core::{Result, RlError};

/// The names `cassie-stand` looks the pelvis up by.
pub(crate) const PELVIS_NAMES: [&str; 2] = ["pelvis", "cassie-pelvis"];
/// The planar pelvis joints, in order: slide along x, slide along z (absolute height), hinge
/// about y (pitch).
const ROOT_JOINTS: [(&str, MjtJoint, [f64; 3]); 3] = [
    ("rootx", MjtJoint::mjJNT_SLIDE, [1.0, 0.0, 0.0]),
    ("rootz", MjtJoint::mjJNT_SLIDE, [0.0, 0.0, 1.0]),
    ("rooty", MjtJoint::mjJNT_HINGE, [0.0, 1.0, 0.0]),
];

/// Loads the Cassie MJCF at `path` and makes it planar before compiling it (with `MjSpec`):
///
/// - a free joint on the pelvis is replaced by the planar joints `rootx`, `rootz`, `rooty`,
///   the pelvis placed at the origin (so `rootz` is its height) and the keyframes, written for
///   the free joint's 7 coordinates, dropped; a model that is already planar is kept as is;
/// - a floor (a plane, as in Menagerie's `scene.xml`) is added if the world has no plane;
/// - the sites `<side>-toe`, `<side>-heel` and `<side>-foot-mid` are added where missing, at
///   the two ends and the middle of the foot's collision capsule (which must be given by
///   `fromto`, as in Menagerie's model).
///
/// The joint, actuator and body names must be Menagerie's (`left-hip-roll`, ...,
/// `right-foot`).
///
/// # Errors
/// [`RlError::InvalidConfig`] naming the file: missing or unreadable, MuJoCo's message for a
/// malformed or uncompilable model, or what is missing to make it a planar Cassie.
///
/// ```no_run
/// let model = rl_envs::cassie::load_planar_cassie("mujoco_menagerie/agility_cassie/scene.xml")?;
/// assert_eq!(model.ffi().nv, 29);
/// # Ok::<(), rl_core::RlError>(())
/// ```
pub fn load_planar_cassie(path: impl AsRef<Path>) -> Result<MjModel> {
    let path = path.as_ref();
    let fail =
        |what: String| RlError::InvalidConfig(format!("model file {}: {what}", path.display()));
    if let Some(problem) = crate::mujoco_model::not_a_file(path) {
        return Err(fail(problem.into()));
    }
    crate::mujoco_model::warnings_to_stderr();
    let mut spec =
        MjSpec::from_xml(path).map_err(|e| fail(format!("MuJoCo could not parse it: {e}")))?;
    let pelvis_name = PELVIS_NAMES
        .iter()
        .find(|name| spec.body(name).is_some())
        .ok_or_else(|| fail(format!("no pelvis body (named one of {PELVIS_NAMES:?})")))?
        .to_string();

    let pelvis = spec.body_mut(&pelvis_name).expect("found above");
    let has_planar_root = pelvis
        .joint_iter(false)
        .any(|j| j.name() == ROOT_JOINTS[0].0);
    if !has_planar_root {
        let free = pelvis
            .joint_iter_mut(false)
            .find(|j| j.type_() == MjtJoint::mjJNT_FREE)
            .ok_or_else(|| {
                fail(
                    "the pelvis has neither a free joint nor the planar joints rootx, rootz, rooty"
                        .into(),
                )
            })?;
        // SAFETY: the joint is a live element of this spec, deleted once; no other handle
        // to it is kept.
        unsafe { free.delete() }.map_err(|e| fail(format!("cannot remove the free joint: {e}")))?;
        let pelvis = spec.body_mut(&pelvis_name).expect("found above");
        *pelvis.pos_mut() = [0.0; 3];
        for (name, kind, axis) in ROOT_JOINTS {
            pelvis
                .add_joint()
                .with_name(name)
                .with_type(kind)
                .with_axis(axis)
                .with_limited(MjtLimited::mjLIMITED_FALSE);
        }
        while let Some(key) = spec.key_iter_mut().next() {
            // SAFETY: as above, one live keyframe at a time.
            unsafe { key.delete() }.map_err(|e| fail(format!("cannot drop a keyframe: {e}")))?;
        }
    }

    let has_floor = spec
        .world_body()
        .geom_iter(false)
        .any(|g| g.type_() == MjtGeomBase::mjGEOM_PLANE);
    if !has_floor {
        spec.world_body_mut()
            .add_geom()
            .with_name("floor")
            .with_type(MjtGeomBase::mjGEOM_PLANE)
            .with_size([0.0, 0.0, 0.125])
            .with_conaffinity(15)
            .with_condim(3);
    }

    for side in ["left", "right"] {
        if spec.site(&format!("{side}-foot-mid")).is_some() {
            continue;
        }
        let foot_name = format!("{side}-foot");
        let foot = spec
            .body_mut(&foot_name)
            .ok_or_else(|| fail(format!("no body named {foot_name}")))?;
        let fromto = foot
            .geom_iter(false)
            .filter(|g| g.type_() == MjtGeomBase::mjGEOM_CAPSULE)
            .map(|g| *g.fromto())
            .find(|f| f.iter().all(|x| x.is_finite()))
            .ok_or_else(|| {
                fail(format!(
                    "{foot_name} has no collision capsule given by fromto"
                ))
            })?;
        let toe = [fromto[0], fromto[1], fromto[2]];
        let heel = [fromto[3], fromto[4], fromto[5]];
        let mid = std::array::from_fn(|i| 0.5 * (toe[i] + heel[i]));
        for (site, pos) in [("toe", toe), ("heel", heel), ("foot-mid", mid)] {
            foot.add_site()
                .with_name(&format!("{side}-{site}"))
                .with_pos(pos)
                .with_size([0.005, 0.0, 0.0]);
        }
    }

    spec.compile()
        .map_err(|e| fail(format!("MuJoCo could not compile the planar model: {e}")))
}
