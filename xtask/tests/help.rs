//! `cargo xtask --help` prints the usage and succeeds; an unknown task fails.

#[test]
fn help_succeeds_and_an_unknown_task_fails() {
    let xtask = env!("CARGO_BIN_EXE_xtask");
    for flag in ["--help", "-h", "help"] {
        let out = std::process::Command::new(xtask)
            .arg(flag)
            .output()
            .unwrap();
        assert!(out.status.success(), "{flag}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("usage: cargo xtask"));
    }
    let out = std::process::Command::new(xtask)
        .arg("no-such-task")
        .output()
        .unwrap();
    assert!(!out.status.success());
}
