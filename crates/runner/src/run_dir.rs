//! Run directories: where one training run keeps its settings (config.json), command line
//! (command.txt), curve (progress.csv), checkpoint (checkpoint.json) and policy
//! (policy.json); figures go beside them. Every check of a resume happens before anything is
//! written, so a refused resume leaves the directory as it was.

use std::path::{Path, PathBuf};

use rl_core::{Result, RlError};

use crate::catalog::EnvCatalog;
use crate::checkpoint::RunCheckpoint;
use crate::curve::CurvePoint;
use crate::spec::{RunSettings, RunSpec};

/// The files a run directory holds (figures aside): what `--force` clears.
pub const RUN_FILES: [&str; 6] = [
    "config.json",
    "command.txt",
    "progress.csv",
    "checkpoint.json",
    "policy.json",
    "mpi.csv",
];

/// Extensions of the figures a run draws into its directory (also cleared by `--force`).
const FIGURE_EXTENSIONS: [&str; 2] = ["svg", "png"];

/// A run directory.
#[derive(Clone, Debug, PartialEq)]
pub struct RunDirectory {
    path: PathBuf,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RlError + '_ {
    move |source| RlError::Io {
        path: path.display().to_string(),
        source,
    }
}

impl RunDirectory {
    /// A directory for a new run at `path`: created if missing; an existing non-empty one is
    /// an error unless `force`, which removes the run files and figures of an earlier run
    /// there (and nothing else).
    ///
    /// # Errors
    /// If it exists and is not a directory, is not empty (without `force`), or cannot be
    /// written.
    pub fn create(path: &Path, force: bool) -> Result<Self> {
        if path.exists() {
            if !path.is_dir() {
                return Err(io(path)(std::io::Error::other(
                    "exists and is not a directory",
                )));
            }
            let non_empty = std::fs::read_dir(path).map_err(io(path))?.next().is_some();
            if non_empty && !force {
                return Err(io(path)(std::io::Error::other(
                    "the run directory exists and is not empty (give --force to overwrite it, or another --run-dir)",
                )));
            }
            if force {
                clear_run_files(path)?;
            }
        }
        std::fs::create_dir_all(path).map_err(io(path))?;
        ensure_writable(&path.join("progress.csv"))?;
        Ok(Self {
            path: path.to_path_buf(),
        })
    }

    /// The existing run directory at `path`.
    pub fn existing(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
        }
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The path of its file `name`.
    pub fn file(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// Writes config.json.
    ///
    /// # Errors
    /// If it cannot be written.
    pub fn write_settings(&self, settings: &RunSettings) -> Result<()> {
        write_file(&self.file("config.json"), settings.to_json().as_bytes())
    }

    /// Reads config.json.
    ///
    /// # Errors
    /// Unreadable, or not the settings of this version (one line naming the file).
    pub fn settings(&self) -> Result<RunSettings> {
        let path = self.file("config.json");
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        serde_json::from_str(&text).map_err(|e| {
            RlError::InvalidConfig(format!(
                "{}: not the run settings of this version ({e}); a run directory written by an \
                 older cassie-rl resumes with that version",
                path.display()
            ))
        })
    }

    /// Records `command` (the program's arguments) in command.txt, shell-quoted, one line;
    /// appended on a resume.
    ///
    /// # Errors
    /// If it cannot be written.
    pub fn record_command(&self, command: &[String], append: bool) -> Result<()> {
        let path = self.file("command.txt");
        let mut text = if append {
            std::fs::read_to_string(&path).unwrap_or_default()
        } else {
            String::new()
        };
        let quoted: Vec<String> = command.iter().map(|a| shell_quote(a)).collect();
        text.push_str(&quoted.join(" "));
        text.push('\n');
        write_file(&path, text.as_bytes())
    }
}

/// Removes the run files and figures directly in `dir`.
fn clear_run_files(dir: &Path) -> Result<()> {
    for entry in std::fs::read_dir(dir).map_err(io(dir))? {
        let path = entry.map_err(io(dir))?.path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let figure = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| FIGURE_EXTENSIONS.contains(&e));
        if path.is_file() && (RUN_FILES.contains(&name) || figure) {
            std::fs::remove_file(&path).map_err(io(&path))?;
        }
    }
    Ok(())
}

/// `arg` as a POSIX shell reads it back: unquoted when safe, else in single quotes.
///
/// ```
/// assert_eq!(rl_runner::run_dir::shell_quote("--steps"), "--steps");
/// assert_eq!(rl_runner::run_dir::shell_quote("a b"), "'a b'");
/// assert_eq!(rl_runner::run_dir::shell_quote("it's"), r#"'it'\''s'"#);
/// ```
pub fn shell_quote(arg: &str) -> String {
    let safe = !arg.is_empty()
        && arg
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if safe {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// Writes a whole file atomically (temporary file, then rename).
///
/// # Errors
/// If it cannot be written.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    rl_core::checkpoint::write_atomically(path, bytes).map_err(io(path))
}

/// Creates the parent folder of `path` and checks that a file can be written there, before
/// any training: a bad output path is an error naming it, not lost hours.
///
/// # Errors
/// If `path` is a directory or cannot be written.
pub fn ensure_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(io(path)(std::io::Error::other(
            "is a directory, not a file",
        )));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(path))?;
    }
    let probe = path.with_extension("write-test.tmp");
    std::fs::write(&probe, b"").map_err(io(path))?;
    std::fs::remove_file(&probe).map_err(io(path))
}

/// A stopped run, checked and ready to continue: nothing has been written yet.
#[derive(Debug)]
pub struct Resumption {
    /// The directory.
    pub dir: RunDirectory,
    /// The run, with the new budget and threads.
    pub spec: RunSpec,
    /// Its checkpoint.
    pub checkpoint: RunCheckpoint,
    /// The rows of progress.csv the checkpoint covers.
    pub kept: Vec<CurvePoint>,
}

/// Checks that the run in `dir` can continue, with a new budget `steps` and `threads` where
/// given: checkpoint, settings and progress.csv agree with each other and with the env's
/// files. Writes nothing.
///
/// # Errors
/// One line naming what does not fit: an unreadable or foreign checkpoint, settings of
/// another env or version, a changed model file, a budget already spent, a progress.csv
/// shorter than the checkpoint.
pub fn prepare_resume(
    catalog: &EnvCatalog,
    dir: &Path,
    steps: Option<usize>,
    threads: Option<usize>,
    checkpoint_every: usize,
) -> Result<Resumption> {
    let dir = RunDirectory::existing(dir);
    let checkpoint_path = dir.file("checkpoint.json");
    let checkpoint = RunCheckpoint::load(&checkpoint_path)?;
    let mut settings = dir.settings()?;
    let bad = |msg: String| RlError::InvalidConfig(format!("{}: {msg}", checkpoint_path.display()));
    ensure_same_env(&checkpoint_path, &checkpoint, &settings)?;
    if checkpoint.trained_on.files_changed(catalog) {
        return Err(bad(format!(
            "a file of the env's options ({}) changed since the run started; a resumed run \
             would not be the same run",
            crate::checkpoint::describe_options(&settings.env.options)
        )));
    }
    let steps = steps.unwrap_or(checkpoint.steps);
    let done = checkpoint.training.total_env_steps;
    if steps <= done {
        return Err(bad(format!(
            "the run has taken {done} env steps of its budget of {steps}; give a larger --steps \
             to train it further"
        )));
    }
    settings.steps = steps;
    if let Some(t) = threads {
        rl_core::error::require(t > 0, "--threads must be positive")?;
        settings.threads = t;
    }
    let progress = dir.file("progress.csv");
    let rows = checkpoint.training.iteration;
    let mut kept = crate::progress::read_csv(&progress, "")?;
    if kept.len() < rows {
        return Err(RlError::InvalidConfig(format!(
            "{}: holds {} rows, the checkpoint covers {rows}",
            progress.display(),
            kept.len()
        )));
    }
    kept.truncate(rows);
    let spec = RunSpec {
        algorithm: checkpoint.algorithm,
        seed: checkpoint.seed,
        settings,
        checkpoint_every,
    };
    Ok(Resumption {
        dir,
        spec,
        checkpoint,
        kept,
    })
}

/// The policy of a run's checkpoint.json, also of a run still training (its latest
/// checkpoint), with the env it trains on: the agent rebuilt from the directory's config.json
/// and the checkpoint restored into it.
///
/// ```no_run
/// let catalog = rl_runner::EnvCatalog::builtin();
/// let (policy, trained_on) =
///     rl_runner::run_dir::policy_of_checkpoint(&catalog, "runs/walk/checkpoint.json".as_ref())?;
/// # Ok::<(), rl_core::RlError>(())
/// ```
///
/// # Errors
/// An unreadable or foreign checkpoint; a directory without config.json, or one of another
/// run.
pub fn policy_of_checkpoint(
    catalog: &EnvCatalog,
    checkpoint: &Path,
) -> Result<(rl_core::GaussianMlpPolicy, crate::checkpoint::TrainedOn)> {
    let saved = RunCheckpoint::load(checkpoint)?;
    let dir = RunDirectory::existing(checkpoint.parent().unwrap_or(Path::new(".")));
    let settings = dir.settings()?;
    ensure_same_env(checkpoint, &saved, &settings)?;
    let spec = RunSpec {
        algorithm: saved.algorithm,
        seed: saved.seed,
        settings,
        checkpoint_every: 0,
    };
    let mut agent = catalog.get(&spec.settings.env.name)?.agent(&spec)?;
    agent.restore(&saved.training)?;
    Ok((agent.policy().clone(), saved.trained_on))
}

/// The policy of the policy checkpoint at `path` (policy.json, `train --save`), or of a run
/// checkpoint (a run directory's checkpoint.json, also while the run still trains: its
/// latest policy), and the env it records.
///
/// ```no_run
/// let catalog = rl_runner::EnvCatalog::builtin();
/// let (policy, trained_on) = rl_runner::run_dir::load_policy(&catalog, "runs/R/policy.json".as_ref())?;
/// # Ok::<(), rl_core::RlError>(())
/// ```
///
/// # Errors
/// An unreadable or foreign file.
pub fn load_policy(
    catalog: &EnvCatalog,
    path: &Path,
) -> Result<(
    rl_core::GaussianMlpPolicy,
    Option<crate::checkpoint::TrainedOn>,
)> {
    if crate::checkpoint::is_run_checkpoint(path) {
        let (policy, trained_on) = policy_of_checkpoint(catalog, path)?;
        return Ok((policy, Some(trained_on)));
    }
    let saved = rl_core::checkpoint::PolicyCheckpoint::load(path)?;
    let policy = saved
        .policy(&rl_core::tensor::cpu_device())
        .map_err(|e| RlError::Checkpoint {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
    let trained_on = crate::checkpoint::trained_on_of_policy(saved.env.as_ref());
    Ok((policy, trained_on))
}

/// The checkpoint at `path` and its directory's config.json are of runs on the same env, or
/// an error naming both.
fn ensure_same_env(path: &Path, checkpoint: &RunCheckpoint, settings: &RunSettings) -> Result<()> {
    if checkpoint.trained_on.env == settings.env {
        return Ok(());
    }
    Err(RlError::InvalidConfig(format!(
        "{}: the checkpoint is of a run on {} ({}), the directory's config.json is for {} ({}): \
         they are not the same run",
        path.display(),
        checkpoint.trained_on.env.name,
        crate::checkpoint::describe_options(&checkpoint.trained_on.env.options),
        settings.env.name,
        crate::checkpoint::describe_options(&settings.env.options),
    )))
}
