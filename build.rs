//! With the `mujoco` feature, records MuJoCo's directory in the run path of the `cassie-rl`
//! binary and the examples, so they find `libmujoco.so.3.17.0` without `LD_LIBRARY_PATH`.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_some()
        && let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR")
    {
        println!("cargo::rustc-link-arg-bins=-Wl,-rpath,{dir}");
        println!("cargo::rustc-link-arg-examples=-Wl,-rpath,{dir}");
    }
}
