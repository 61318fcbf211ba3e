//! A binary built without the `mpi` feature refuses to be started by `mpirun` with several
//! ranks (each would train alone, into the same run directory). Needs `mpirun`; without it
//! the test says it skipped and passes.

#![cfg(all(feature = "cli", not(feature = "mpi")))]

use std::process::Command;

#[test]
fn a_binary_without_mpi_refuses_several_ranks() {
    let have = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        eprintln!("skipped: mpirun is not installed");
        return;
    }
    let dir = std::env::temp_dir().join(format!("cassie-rl-no-mpi-{}", std::process::id()));
    let out = Command::new("mpirun")
        .args(["--oversubscribe", "--allow-run-as-root", "-n", "2"])
        .arg(env!("CARGO_BIN_EXE_cassie-rl"))
        .args(["train", "--env", "pendulum", "--steps", "1000", "--run-dir"])
        .arg(&dir)
        .output()
        .expect("mpirun runs");
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{text}");
    assert!(
        text.contains("built without the `mpi` feature, so each rank would train alone"),
        "{text}"
    );
    assert!(!dir.exists(), "no rank trained");
}
