//! Project tasks that need set-up before cargo can build: MuJoCo.
//!
//! - `cargo xtask fetch-mujoco`: make MuJoCo 3.17.0 available (see [`mujoco_dir`]).
//! - `cargo xtask test [ARGS]`: fetch MuJoCo, then `cargo test --release --workspace` with the
//!   MuJoCo environments enabled.
//! - `cargo xtask build-mpi`: the same build with the `mpi` feature too (distributed sampling,
//!   `mpirun -n R target/release/cassie-rl train ...`; needs an MPI library, docs/cluster.md).
//! - `cargo xtask test-mpi [ARGS]`: `build-mpi`, then the doc tests with the feature and the
//!   MPI tests (`tests/mpi.rs`: they run `mpirun` with 1, 2 and 3 ranks).
//! - `cargo xtask train|compare|suite|results|evaluate|robustness|sweep|render|plot|envs [ARGS]`: fetch MuJoCo, build as `test`
//!   does (one feature set, so neither rebuilds burn after the other), then run that
//!   subcommand of the `cassie-rl` CLI.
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
            build_all(&dir)?;
            cargo(
                &dir,
                &[&["test", "--release", "--workspace"][..], &FEATURES].concat(),
                rest,
            )
        }),
        "build-mpi" => mujoco_dir().and_then(|dir| build_all_with(&dir, &MPI_FEATURES)),
        "test-mpi" => mujoco_dir().and_then(|dir| {
            build_all_with(&dir, &MPI_FEATURES)?;
            // The doc tests too: the MPI items' examples exist only with the feature.
            cargo(
                &dir,
                &[
                    &["test", "--release", "--workspace"][..],
                    &MPI_FEATURES,
                    &["--doc"],
                ]
                .concat(),
                &[],
            )?;
            cargo(
                &dir,
                &[
                    &["test", "--release", "--workspace"][..],
                    &MPI_FEATURES,
                    &["--test", "mpi"],
                ]
                .concat(),
                rest,
            )
        }),
        "train" | "compare" | "suite" | "results" | "evaluate" | "robustness" | "sweep"
        | "render" | "plot" | "envs" => {
            mujoco_dir().and_then(|dir| {
                // The same build as `test`'s, so that one never rebuilds what the other built.
                build_all(&dir)?;
                run_binary(&dir, "cassie-rl", &[task], rest)
            })
        }
        "regression" => mujoco_dir().and_then(|dir| {
            build_all(&dir)?;
            regression(&dir)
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
            // The test build's feature set, so the benchmarks add no rebuild of the libraries.
            cargo(
                &dir,
                &[&["bench", "--workspace"][..], &FEATURES].concat(),
                rest,
            )
        }),
        _ => {
            eprintln!(
                "usage: cargo xtask <fetch-mujoco | test [ARGS] | build-mpi | test-mpi [ARGS] | train|compare|suite|results|evaluate|robustness|sweep|render|plot|envs [ARGS] | regression | example NAME [ARGS] | bench [ARGS]>"
            );
            return if matches!(task, "help" | "--help" | "-h") {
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

/// The regression check: TRPO with the tuned operational-space preset, seed 0, for
/// [`REGRESSION_STEPS`] env steps; the last iteration's exploring return must reach
/// [`REGRESSION_MIN_RETURN`] and the final mean-action evaluation must stand. Deterministic:
/// on this project's reference machine the same command gives the same numbers (see
/// docs/findings/cassie-stand.md for the measured value).
const REGRESSION_STEPS: &str = "370000";
/// Measured: see docs/findings/cassie-stand.md ("Regression check"); set below the measured
/// value by a margin that a change of floating-point summation order cannot cross but a real
/// regression (a slower climb of the exploring return) does.
const REGRESSION_MIN_RETURN: f64 = 950.0;

fn regression(mujoco: &Path) -> Result<(), String> {
    let out = repo_root()
        .join("target")
        .join("regression")
        .join("curves.csv");
    let out_arg = out.display().to_string();
    run_binary(
        mujoco,
        "cassie-rl",
        &[
            "compare",
            "--config",
            "configs/cassie-operational-space-tuned.json",
            "--algos",
            "trpo",
            "--seeds",
            "0",
            "--steps",
            REGRESSION_STEPS,
            // Only the last iteration is evaluated.
            "--eval-every",
            "1000000",
            "--out",
            &out_arg,
        ],
        &[],
    )?;
    let text = std::fs::read_to_string(&out).map_err(|e| format!("{out_arg}: {e}"))?;
    let header: Vec<&str> = text.lines().next().unwrap_or_default().split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or(format!("{out_arg}: no column {name}"))
    };
    let (ret, stands) = (column("AverageReturn")?, column("EvalSuccess")?);
    let last: Vec<&str> = text
        .lines()
        .last()
        .ok_or(format!("{out_arg}: empty"))?
        .split(',')
        .collect();
    let average_return: f64 = last[ret]
        .parse()
        .map_err(|e| format!("{out_arg}: AverageReturn: {e}"))?;
    println!(
        "regression check: exploring return {average_return:.2} (must be >= {REGRESSION_MIN_RETURN}), \
         final evaluation stands: {}",
        last[stands]
    );
    if average_return >= REGRESSION_MIN_RETURN && last[stands] == "true" {
        Ok(())
    } else {
        Err("regression check failed".into())
    }
}

/// Every feature `test` and `train` build with: one feature set, so one build of burn.
const FEATURES: [&str; 2] = [
    "--features",
    "rl-envs/mujoco,rl-bench/mujoco,cassie-rl/mujoco",
];

/// [`FEATURES`] and distributed sampling (`mpi`): what `build-mpi` and `test-mpi` build with.
/// Only the facade and `rl-mpi` differ from the [`FEATURES`] build, so switching between the
/// two rebuilds those, not burn.
const MPI_FEATURES: [&str; 2] = [
    "--features",
    "rl-envs/mujoco,rl-bench/mujoco,cassie-rl/mujoco,cassie-rl/mpi",
];

/// Builds every target (benches and examples too, so they keep compiling) in the release
/// profile with [`FEATURES`]: the tests, the CLI and the examples then share one build.
fn build_all(mujoco: &Path) -> Result<(), String> {
    build_all_with(mujoco, &FEATURES)
}

/// [`build_all`] with another feature set.
fn build_all_with(mujoco: &Path, features: &[&str]) -> Result<(), String> {
    cargo(
        mujoco,
        &[
            &["build", "--release", "--workspace", "--all-targets"][..],
            features,
        ]
        .concat(),
        &[],
    )
}

/// Runs a binary of the release build with MuJoCo on its library path.
fn run_binary(mujoco: &Path, name: &str, args: &[&str], rest: &[String]) -> Result<(), String> {
    let binary = repo_root().join("target").join("release").join(name);
    let status = Command::new(&binary)
        .args(args)
        .args(rest)
        .env("LD_LIBRARY_PATH", library_path(mujoco))
        .status()
        .map_err(|e| format!("could not run {}: {e}", binary.display()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{name} {} failed ({status})", args.join(" ")))
    }
}

/// `LD_LIBRARY_PATH` with MuJoCo's directory first.
fn library_path(mujoco: &Path) -> String {
    match std::env::var("LD_LIBRARY_PATH") {
        Ok(old) if !old.is_empty() => format!("{}:{old}", mujoco.display()),
        _ => mujoco.display().to_string(),
    }
}

/// Runs cargo with MuJoCo on the link and library paths.
fn cargo(mujoco: &Path, args: &[&str], rest: &[String]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let ld = library_path(mujoco);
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
