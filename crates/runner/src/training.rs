//! A training run into its run directory: [`run`](crate::run) with progress.csv written as it
//! goes, checkpoint.json on the spec's schedule (and at the end, and when stopped), and the
//! final policy.json.

use rl_algos::TrainingState;
use rl_core::Result;

use crate::agent::DynAgent;
use crate::catalog::EnvCatalog;
use crate::checkpoint::{RunCheckpoint, TrainedOn};
use crate::curve::CurvePoint;
use crate::experiment::RunObserver;
use crate::progress::ProgressCsv;
use crate::run_dir::{Resumption, RunDirectory};
use crate::spec::RunSpec;

/// A run about to train into its directory.
pub struct DirectoryRun {
    dir: RunDirectory,
    spec: RunSpec,
    trained_on: TrainedOn,
    kept: Vec<CurvePoint>,
    resume: Option<TrainingState>,
    command: Vec<String>,
}

/// What a finished (or stopped) run left.
pub struct FinishedRun {
    /// The whole curve, rows from before a resume included.
    pub curve: Vec<CurvePoint>,
    /// The trained agent.
    pub agent: DynAgent,
    /// Whether the observer stopped it before its budget.
    pub stopped: bool,
    /// The env it was trained on.
    pub trained_on: TrainedOn,
}

impl DirectoryRun {
    /// A fresh run of `spec` into `dir` (made by [`RunDirectory::create`]), whose command
    /// line `command` goes into command.txt.
    ///
    /// # Errors
    /// An unknown env or unreadable env file.
    pub fn fresh(
        catalog: &EnvCatalog,
        dir: RunDirectory,
        spec: RunSpec,
        command: Vec<String>,
    ) -> Result<Self> {
        let trained_on = TrainedOn::of(catalog, &spec.settings.env)?;
        Ok(Self {
            dir,
            spec,
            trained_on,
            kept: Vec::new(),
            resume: None,
            command,
        })
    }

    /// The stopped run `resumption` (checked by [`crate::run_dir::prepare_resume`]).
    pub fn resumed(resumption: Resumption, command: Vec<String>) -> Self {
        let Resumption {
            dir,
            spec,
            checkpoint,
            kept,
        } = resumption;
        Self {
            dir,
            spec,
            trained_on: checkpoint.trained_on,
            kept,
            resume: Some(checkpoint.training),
            command,
        }
    }

    /// The spec it runs.
    pub fn spec(&self) -> &RunSpec {
        &self.spec
    }

    /// Its directory.
    pub fn dir(&self) -> &RunDirectory {
        &self.dir
    }

    /// Trains, telling `observer` as it goes (it may stop the run), writing the directory's
    /// files; returns the whole curve and the agent.
    ///
    /// # Errors
    /// A file that cannot be written; the agent's errors (what was written stays).
    pub fn execute(
        self,
        catalog: &EnvCatalog,
        observer: &mut dyn RunObserver,
    ) -> Result<FinishedRun> {
        let Self {
            dir,
            spec,
            trained_on,
            kept,
            resume,
            command,
        } = self;
        let metrics = catalog.get(&spec.settings.env.name)?.metrics();
        let resuming = resume.is_some();
        if !resuming || dir.settings().ok().as_ref() != Some(&spec.settings) {
            dir.write_settings(&spec.settings)?;
        }
        dir.record_command(&command, resuming)?;
        let progress = if resuming {
            ProgressCsv::continue_after(&dir.file("progress.csv"), &kept, metrics)?
        } else {
            ProgressCsv::create(&dir.file("progress.csv"), metrics)?
        };
        let mut writer = DirectoryObserver {
            inner: observer,
            progress,
            checkpoint: dir.file("checkpoint.json"),
            spec: &spec,
            trained_on: &trained_on,
        };
        let outcome = crate::run(catalog, &spec, resume.as_ref(), &mut writer)?;
        writer.progress.finish()?;
        let curve: Vec<CurvePoint> = kept.into_iter().chain(outcome.curve).collect();
        let last = curve.last().expect("at least one iteration");
        save_policy(&outcome.agent, last, &trained_on, &dir.file("policy.json"))?;
        Ok(FinishedRun {
            curve,
            agent: outcome.agent,
            stopped: outcome.stopped,
            trained_on,
        })
    }
}

/// The caller's observer, with the rows and checkpoints written.
struct DirectoryObserver<'a> {
    inner: &'a mut dyn RunObserver,
    progress: ProgressCsv,
    checkpoint: std::path::PathBuf,
    spec: &'a RunSpec,
    trained_on: &'a TrainedOn,
}

impl RunObserver for DirectoryObserver<'_> {
    fn on_point(&mut self, point: &CurvePoint) {
        self.progress.append(point);
        self.inner.on_point(point);
    }

    fn on_checkpoint(&mut self, state: &TrainingState) -> Result<()> {
        RunCheckpoint::new(
            self.spec.algorithm,
            self.spec.seed,
            self.spec.settings.steps,
            self.trained_on.clone(),
            state.clone(),
        )
        .save(&self.checkpoint)?;
        self.inner.on_checkpoint(state)
    }

    fn should_stop(&mut self) -> bool {
        self.inner.should_stop()
    }
}

/// Saves the agent's policy at `path` (one atomic write), recording the env it was trained
/// on and where training stood at `last` (the run's last iteration).
///
/// # Errors
/// If it cannot be written.
pub fn save_policy(
    agent: &DynAgent,
    last: &CurvePoint,
    trained_on: &TrainedOn,
    path: &std::path::Path,
) -> Result<()> {
    let mut checkpoint = rl_core::checkpoint::PolicyCheckpoint::new(
        last.algorithm.name(),
        agent.policy(),
        last.stats.iteration + 1,
        last.stats.total_env_steps,
    );
    checkpoint.env = Some(serde_json::to_value(trained_on).expect("serialises"));
    checkpoint.save(path)
}
