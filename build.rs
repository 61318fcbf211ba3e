//! With the `mujoco` feature, records MuJoCo's directory in the run path of the `cassie-rl`
//! binary and the examples, so they find `libmujoco.so.3.17.0` without `LD_LIBRARY_PATH`.
//! And records the build: `git describe` of the tree it was built from, with the package
//! version, as `CASSIE_RL_VERSION` (`0.1.0 (fabdc75)`), which `--version` prints and
//! `results` stamps on its tables (a run can outlive many commits, and the tables come from
//! the binary, not from whatever is checked out when they are written); and the commit's
//! full hash as `CASSIE_RL_COMMIT`, which every rank of an MPI job must share.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    record_build();
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_some()
        && let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR")
    {
        println!("cargo::rustc-link-arg-bins=-Wl,-rpath,{dir}");
        println!("cargo::rustc-link-arg-examples=-Wl,-rpath,{dir}");
    }
}

/// `CASSIE_RL_VERSION`: the package version with `git describe --always --long --dirty` now
/// (`0.1.0 (fabdc75)`, or `0.1.0 (v0.2-3-gfabdc75)` once tagged, `-dirty` with uncommitted
/// changes), or the version alone outside a git checkout (a packaged crate);
/// `CASSIE_RL_COMMIT`: the full commit hash (with `-dirty`), which does not depend on the
/// clone's tags or its abbreviation length, for MPI ranks to compare. Reruns on a commit or a
/// checkout and on any change to the sources, so they name the tree the binary's code came
/// from.
fn record_build() {
    for watched in [
        ".git/HEAD",
        ".git/refs/heads",
        ".git/packed-refs",
        "src",
        "crates",
        "configs",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        // A path that is not there would make cargo rerun this on every build.
        if std::path::Path::new(watched).exists() {
            println!("cargo::rerun-if-changed={watched}");
        }
    }
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .map(|s| s.trim().to_string())
            .unwrap_or_default()
    };
    let describe = git(&["describe", "--always", "--long", "--dirty"]);
    let commit = match git(&["rev-parse", "HEAD"]) {
        hash if hash.is_empty() || !describe.ends_with("-dirty") => hash,
        hash => format!("{hash}-dirty"),
    };
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let full = if describe.is_empty() {
        version
    } else {
        format!("{version} ({describe})")
    };
    println!("cargo::rustc-env=CASSIE_RL_VERSION={full}");
    println!("cargo::rustc-env=CASSIE_RL_COMMIT={commit}");
}
