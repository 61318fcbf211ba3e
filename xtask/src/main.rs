//! Project tasks that need set-up before cargo can build: MuJoCo.
//!
//! - `cargo xtask fetch-mujoco`: make MuJoCo 3.17.0 available (see [`mujoco_dir`]).
//! - `cargo xtask test [ARGS]`: fetch MuJoCo, then `cargo test --release --workspace` with the
//!   MuJoCo environments enabled.
//! - `cargo xtask train|compare|evaluate [ARGS]`: fetch MuJoCo, then run that subcommand of
//!   the `cassie-rl` CLI (release build).
//!
//! MuJoCo comes from the PyPI wheel `mujoco==3.17.0` (which ships `libmujoco.so.3.17.0`),
//! downloaded with `python3 -m pip download` and unpacked into `.mujoco/lib/` of the repository,
//! once. Set `MUJOCO_DYNAMIC_LINK_DIR` to an existing MuJoCo 3.17.0 `lib/` directory to skip
//! the download.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const MUJOCO_VERSION: &str = "3.17.0";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (task, rest) = match args.split_first() {
        Some((t, r)) => (t.as_str(), r),
        None => ("help", &[][..]),
    };
    let result = match task {
        "fetch-mujoco" => {
            mujoco_dir().map(|dir| println!("MuJoCo {MUJOCO_VERSION}: {}", dir.display()))
        }
        "test" => mujoco_dir().and_then(|dir| {
            // Build every target (benches and examples too, so they keep compiling) in the
            // release profile, then run the tests with the same artifacts.
            let features = [
                "--features",
                "rl-envs/mujoco,rl-bench/mujoco,cassie-rl/mujoco",
            ];
            cargo(
                &dir,
                &[
                    &["build", "--release", "--workspace", "--all-targets"][..],
                    &features,
                ]
                .concat(),
                &[],
            )?;
            cargo(
                &dir,
                &[&["test", "--release", "--workspace"][..], &features].concat(),
                rest,
            )
        }),
        "train" | "compare" | "evaluate" => mujoco_dir().and_then(|dir| {
            cargo(
                &dir,
                &["run", "--release", "--features", "mujoco", "--", task],
                rest,
            )
        }),
        "example" => match rest.split_first() {
            Some((name, args)) => mujoco_dir().and_then(|dir| {
                cargo(
                    &dir,
                    &[
                        "run",
                        "--release",
                        "--features",
                        "mujoco",
                        "--example",
                        name.as_str(),
                        "--",
                    ],
                    args,
                )
            }),
            None => Err("usage: cargo xtask example NAME [ARGS]".into()),
        },
        "bench" => mujoco_dir().and_then(|dir| {
            cargo(
                &dir,
                &["bench", "-p", "rl-bench", "--features", "mujoco"],
                rest,
            )
        }),
        _ => {
            eprintln!(
                "usage: cargo xtask <fetch-mujoco | test [ARGS] | train|compare|evaluate [ARGS] | example NAME [ARGS] | bench [ARGS]>"
            );
            return if task == "help" {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            };
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask/ is inside the repository")
        .to_path_buf()
}

/// The directory holding `libmujoco.so` (-> `libmujoco.so.3.17.0`), fetched if needed.
fn mujoco_dir() -> Result<PathBuf, String> {
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        let dir = PathBuf::from(dir);
        let lib = dir.join(format!("libmujoco.so.{MUJOCO_VERSION}"));
        return if dir.is_absolute() && lib.exists() {
            Ok(dir)
        } else {
            Err(format!(
                "MUJOCO_DYNAMIC_LINK_DIR={} must be an absolute path to a directory with {}",
                dir.display(),
                lib.file_name().unwrap().to_string_lossy()
            ))
        };
    }
    let dir = repo_root().join(".mujoco").join("lib");
    let lib = dir.join(format!("libmujoco.so.{MUJOCO_VERSION}"));
    if !lib.exists() {
        fetch(&dir)?;
    }
    let link = dir.join("libmujoco.so");
    if std::fs::symlink_metadata(&link).is_err() {
        std::os::unix::fs::symlink(lib.file_name().unwrap(), &link)
            .map_err(|e| format!("symlink {}: {e}", link.display()))?;
    }
    Ok(dir)
}

fn fetch(dir: &Path) -> Result<(), String> {
    let download = dir.parent().unwrap().join("download");
    std::fs::create_dir_all(&download).map_err(|e| format!("{}: {e}", download.display()))?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    eprintln!(
        "xtask: fetching MuJoCo {MUJOCO_VERSION} (PyPI wheel) into {}",
        dir.display()
    );
    let how_else = format!(
        "or set MUJOCO_DYNAMIC_LINK_DIR to the absolute path of an existing MuJoCo {MUJOCO_VERSION} lib/ directory"
    );
    let status = Command::new("python3")
        .args([
            "-m",
            "pip",
            "download",
            &format!("mujoco=={MUJOCO_VERSION}"),
            "--no-deps",
            "--only-binary=:all:",
            "-q",
            "-d",
        ])
        .arg(&download)
        .status()
        .map_err(|e| {
            format!("could not run python3 -m pip ({e}): install python3 with pip, {how_else}")
        })?;
    if !status.success() {
        return Err(format!(
            "pip could not download mujoco=={MUJOCO_VERSION} ({status}); {how_else}"
        ));
    }
    // Unpack the one file we need with Python's zipfile (python3 is already required for pip).
    let script = format!(
        "import glob, sys, zipfile\n\
         wheels = sorted(glob.glob(sys.argv[1] + '/mujoco-{MUJOCO_VERSION}-*.whl'))\n\
         assert wheels, 'no mujoco wheel downloaded'\n\
         z = zipfile.ZipFile(wheels[-1])\n\
         data = z.read('mujoco/libmujoco.so.{MUJOCO_VERSION}')\n\
         tmp = sys.argv[2] + '/libmujoco.so.{MUJOCO_VERSION}.part'\n\
         open(tmp, 'wb').write(data)\n\
         import os; os.replace(tmp, sys.argv[2] + '/libmujoco.so.{MUJOCO_VERSION}')\n"
    );
    let status = Command::new("python3")
        .args(["-c", &script])
        .arg(&download)
        .arg(dir)
        .status()
        .map_err(|e| format!("python3: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "unpacking the MuJoCo wheel failed ({status}); {how_else}"
        ))
    }
}

/// Runs cargo with MuJoCo on the link and library paths.
fn cargo(mujoco: &Path, args: &[&str], rest: &[String]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let ld = match std::env::var("LD_LIBRARY_PATH") {
        Ok(old) if !old.is_empty() => format!("{}:{old}", mujoco.display()),
        _ => mujoco.display().to_string(),
    };
    let status = Command::new(cargo)
        .current_dir(repo_root())
        .args(args)
        .args(rest)
        .env("MUJOCO_DYNAMIC_LINK_DIR", mujoco)
        .env("LD_LIBRARY_PATH", ld)
        .status()
        .map_err(|e| format!("could not run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo {} failed ({status})", args[0]))
    }
}
