//! Loading MuJoCo models with errors that name the file (feature `mujoco`).

use mujoco_rs::prelude::*;
use rl_core::{Result, RlError};
use std::path::Path;

/// Loads an MJCF file. A missing, malformed or semantically invalid file gives
/// [`RlError::InvalidConfig`] naming the file and carrying MuJoCo's message.
///
/// ```no_run
/// let model = rl_envs::mujoco_model::load_model("cassie.xml").unwrap();
/// ```
pub fn load_model(path: impl AsRef<Path>) -> Result<MjModel> {
    warnings_to_stderr();
    let path = path.as_ref();
    if let Some(problem) = not_a_file(path) {
        return Err(RlError::InvalidConfig(format!(
            "model file {}: {problem}",
            path.display()
        )));
    }
    MjModel::from_xml(path).map_err(|e| {
        RlError::InvalidConfig(format!(
            "model file {}: MuJoCo could not load it: {e}",
            path.display()
        ))
    })
}

/// Sends MuJoCo's warnings to stderr instead of its default, a `MUJOCO_LOG.TXT` file left in
/// the working folder (once per process; called before any model is compiled).
pub fn warnings_to_stderr() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    unsafe extern "C" fn to_stderr(message: *const std::os::raw::c_char) {
        // SAFETY: MuJoCo passes a NUL-terminated message that lives for the call.
        let text = unsafe { std::ffi::CStr::from_ptr(message) }.to_string_lossy();
        eprintln!("MuJoCo warning: {text}");
    }
    // SAFETY: MuJoCo reads this global handler when it warns; it is set once, before any
    // model of this process is compiled, and never changed again.
    ONCE.call_once(|| unsafe {
        mujoco_rs::mujoco_c::mju_user_warning = Some(to_stderr);
    });
}

/// The version of the MuJoCo library loaded at run time, e.g. "3.17.0".
pub fn mujoco_version() -> &'static str {
    mujoco_rs::mujoco_version()
}

/// Why `path` cannot be read as a model file (`None` when it is a file): it does not exist, or
/// it is a folder.
///
/// ```
/// assert_eq!(rl_envs::mujoco_model::not_a_file(std::path::Path::new("/")), Some("is a folder, not a model file"));
/// assert_eq!(rl_envs::mujoco_model::not_a_file(std::path::Path::new("/no/such.xml")), Some("does not exist"));
/// ```
pub fn not_a_file(path: &Path) -> Option<&'static str> {
    if path.is_dir() {
        Some("is a folder, not a model file")
    } else if !path.is_file() {
        Some("does not exist")
    } else {
        None
    }
}
