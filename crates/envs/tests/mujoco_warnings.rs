//! MuJoCo's warnings go to stderr, not to a `MUJOCO_LOG.TXT` left in the working folder.

#![cfg(feature = "mujoco")]

#[test]
fn a_mujoco_warning_leaves_no_log_file_in_the_working_folder() {
    let log = std::env::current_dir().unwrap().join("MUJOCO_LOG.TXT");
    let _ = std::fs::remove_file(&log);
    rl_envs::mujoco_model::warnings_to_stderr();
    // SAFETY: a NUL-terminated message with no format directives.
    unsafe { mujoco_rs::mujoco_c::mju_warning(c"a test warning".as_ptr()) };
    assert!(!log.exists(), "MuJoCo wrote {}", log.display());
}
