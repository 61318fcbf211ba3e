//! Run configuration files: presets under `configs/` that `train --config` and
//! `compare --config` read, and `--set KEY=VALUE` over them. [`crate::RunSettings`] resolves
//! one against an env's defaults, once.
//!
//! A file is a JSON object whose sections are all optional:
//!
//! ```json
//! {
//!   "extends": "cassie-operational-space-study.json",
//!   "description": "what this preset is for",
//!   "env": { "name": "cassie-stand", "action_space": "operational-space", "model": null },
//!   "steps": 450000,
//!   "threads": 2,
//!   "eval_every": 10,
//!   "eval_episodes": 10,
//!   "baseline": { "kind": "mlp", "epochs": 5 },
//!   "trpo": { "policy": { "init_std": 0.5 } },
//!   "reinforce": { "learning_rate": 0.01 },
//!   "ppo": { "epochs": 10, "clip_range": 0.2, "baseline": { "normalize_outputs": true } }
//! }
//! ```
//!
//! A file gives only what it changes. `extends` names a file (relative to this one) whose
//! settings it starts from; the rest comes from the env's own defaults (e.g.
//! [`rl_envs::Pendulum::preset`] under [`TrpoConfig::for_env`], or the Cassie study's
//! [`TrpoConfig::default`]). Objects merge key by
//! key; any other value replaces. Unknown fields anywhere are errors naming the file and the
//! field. The `env` section is `name` and the env's own options
//! ([`crate::catalog::CatalogEnv::Options`]), checked by the env.
//!
//! `baseline` is every algorithm's value function; a `baseline` inside an algorithm's section
//! is that algorithm's own, merged over the shared one (so `--set ppo.baseline.epochs=5`
//! changes PPO's critic alone, and a shared `--set baseline.kind=linear` still reaches every
//! algorithm).

use std::path::Path;

use rl_algos::{PpoConfig, ReinforceConfig, TrpoConfig};
use rl_core::{MlpBaselineConfig, Result, RlError};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// Top-level keys a config file may have.
pub const SECTIONS: [&str; 11] = [
    "extends",
    "description",
    "env",
    "steps",
    "threads",
    "eval_every",
    "eval_episodes",
    "baseline",
    "trpo",
    "reinforce",
    "ppo",
];

/// The value function that reduces the variance of the policy gradient.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum BaselineConfig {
    /// rllab's linear feature baseline (the study's).
    Linear,
    /// A learned MLP value function.
    Mlp(MlpBaselineConfig),
    /// No baseline.
    Zero,
}

/// The `env` section: which env, and its options (checked by the env when a run is set up;
/// relative paths are to the working directory, as on the command line).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnvSection {
    /// The env's name in the catalog.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Its options.
    #[serde(flatten)]
    pub options: Map<String, Value>,
}

/// A loaded (and `extends`-resolved) config file; the algorithms' settings are resolved
/// against an env's defaults by [`RunConfig::trpo`], [`RunConfig::reinforce`] and
/// [`RunConfig::baseline`].
///
/// ```
/// let config = rl_runner::config::RunConfig::from_json_str(
///     r#"{"trpo": {"step_size": 0.01}}"#, "inline").unwrap();
/// let trpo = config.trpo(rl_algos::TrpoConfig::for_env(rl_envs::Pendulum::preset())).unwrap();
/// assert_eq!(trpo.step_size, 0.01);
/// assert_eq!(trpo.common.batch_size, 1000); // from the pendulum's preset
/// assert!(rl_runner::config::RunConfig::from_json_str(r#"{"trpo": {"stepsize": 1}}"#, "typo")
///     .unwrap().trpo(rl_algos::TrpoConfig::for_env(rl_envs::Pendulum::preset())).unwrap_err().to_string()
///     .contains("stepsize"));
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunConfig {
    source: String,
    merged: Map<String, Value>,
    env: EnvSection,
}

impl RunConfig {
    /// Reads `path` and every file it `extends`.
    ///
    /// # Errors
    /// [`RlError::Io`] naming an unreadable file; [`RlError::InvalidConfig`] naming the file
    /// and the problem (bad JSON, unknown section, an `extends` cycle).
    pub fn load(path: &Path) -> Result<Self> {
        let merged = load_chain(path, 0)?;
        Self::from_merged(merged, &path.display().to_string())
    }

    /// A config from JSON text (`source` names it in errors). `extends` is resolved against
    /// the working directory.
    ///
    /// # Errors
    /// As [`RunConfig::load`].
    pub fn from_json_str(text: &str, source: &str) -> Result<Self> {
        let object = parse_object(text, source)?;
        let merged = resolve_extends(object, source, 0, &|name, depth| {
            load_chain(&Path::new(".").join(name), depth)
        })?;
        Self::from_merged(merged, source)
    }

    /// A config from files held in memory (e.g. presets built into the binary): `main` is
    /// one of `files` (name, JSON text), and `extends` names are looked up among them.
    ///
    /// # Errors
    /// As [`RunConfig::load`]; an `extends` naming no file of `files` is an error.
    pub fn from_embedded(files: &[(&str, &str)], main: &str) -> Result<Self> {
        fn chain(files: &[(&str, &str)], name: &str, depth: usize) -> Result<Map<String, Value>> {
            let (_, text) = files.iter().find(|(n, _)| *n == name).ok_or_else(|| {
                RlError::InvalidConfig(format!("built-in config {name} does not exist"))
            })?;
            let object = parse_object(text, name)?;
            resolve_extends(object, name, depth, &|parent, depth| {
                chain(files, parent, depth)
            })
        }
        Self::from_merged(chain(files, main, 0)?, main)
    }

    fn from_merged(merged: Map<String, Value>, source: &str) -> Result<Self> {
        let bad = |msg: String| RlError::InvalidConfig(format!("{source}: {msg}"));
        if let Some(key) = merged.keys().find(|k| !SECTIONS.contains(&k.as_str())) {
            return Err(bad(format!(
                "unknown section \"{key}\" (expected one of {})",
                SECTIONS.join(", ")
            )));
        }
        let env = match merged.get("env") {
            None => EnvSection::default(),
            Some(v) => serde_json::from_value(v.clone()).map_err(|e| bad(format!("env: {e}")))?,
        };
        Ok(Self {
            source: source.into(),
            merged,
            env,
        })
    }

    /// Sets one field from the command line: `key` is a dotted path (`trpo.step_size`,
    /// `baseline.epochs`, `steps`), `value` is JSON (`0.01`, `true`, `[64, 64]`) or else a
    /// plain string (`operational-space`). Checked as the file's own fields are: an unknown
    /// section here, an unknown field when the section is resolved.
    ///
    /// ```
    /// let mut config = rl_runner::config::RunConfig::default();
    /// config.set("trpo.step_size", "0.01").unwrap();
    /// config.set("trpo.policy.hidden_sizes", "[16, 16]").unwrap();
    /// let trpo = config.trpo(rl_algos::TrpoConfig::for_env(rl_envs::Pendulum::preset())).unwrap();
    /// assert_eq!((trpo.step_size, trpo.common.policy.hidden_sizes), (0.01, vec![16, 16]));
    /// assert!(config.set("tpro.step_size", "1").is_err());
    /// ```
    ///
    /// # Errors
    /// [`RlError::InvalidConfig`] for a malformed key or an unknown section.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let bad = |msg: String| RlError::InvalidConfig(format!("--set {key}={value}: {msg}"));
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(bad("the key is a dotted path such as trpo.step_size".into()));
        }
        if !SECTIONS.contains(&parts[0]) || parts[0] == "extends" {
            return Err(bad(format!(
                "unknown section \"{}\" (expected one of {})",
                parts[0],
                SECTIONS[1..].join(", ")
            )));
        }
        let mut patch = serde_json::from_str::<Value>(value)
            .unwrap_or_else(|_| Value::String(value.to_string()));
        for part in parts[1..].iter().rev() {
            patch = Value::Object(Map::from_iter([(part.to_string(), patch)]));
        }
        let mut merged = Value::Object(std::mem::take(&mut self.merged));
        merge(
            &mut merged,
            Value::Object(Map::from_iter([(parts[0].to_string(), patch)])),
        );
        let Value::Object(merged) = merged else {
            unreachable!("merging objects gives an object")
        };
        let source = if self.source.is_empty() {
            "--set".to_string()
        } else if self.source.ends_with("--set") {
            self.source.clone()
        } else {
            format!("{} with --set", self.source)
        };
        *self = Self::from_merged(merged, &source)?;
        Ok(())
    }

    /// Makes `name` the env; the options of another env the section named are dropped (they
    /// would not fit).
    ///
    /// ```
    /// let mut config = rl_runner::config::RunConfig::from_json_str(
    ///     r#"{"env": {"name": "cassie-stand", "action_space": "torque"}}"#, "inline").unwrap();
    /// config.set_env_name("pendulum");
    /// assert_eq!(config.env().name.as_deref(), Some("pendulum"));
    /// assert!(config.env().options.is_empty());
    /// ```
    pub fn set_env_name(&mut self, name: &str) {
        let same = self.env.name.as_deref() == Some(name);
        let mut section = if same {
            self.merged
                .get("env")
                .cloned()
                .unwrap_or_else(|| Value::Object(Map::new()))
        } else {
            Value::Object(Map::new())
        };
        section["name"] = Value::String(name.to_string());
        self.merged.insert("env".into(), section);
        self.env = EnvSection {
            name: Some(name.to_string()),
            options: if same {
                std::mem::take(&mut self.env.options)
            } else {
                Map::new()
            },
        };
    }

    /// The file it was read from (or the name given to [`RunConfig::from_json_str`]).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Whether the file (or one it extends) has the section `key` (e.g. `"reinforce"`).
    pub fn has_section(&self, key: &str) -> bool {
        self.merged.contains_key(key)
    }

    /// The `env` section.
    pub fn env(&self) -> &EnvSection {
        &self.env
    }

    /// The env-step budget the file suggests (`steps`), if any.
    ///
    /// # Errors
    /// If `steps` is not a positive integer.
    pub fn steps(&self) -> Result<Option<usize>> {
        self.positive_integer("steps")
    }

    /// The sampler threads the file asks for (`threads`), if any. Any number gives the same
    /// batches, bit for bit; only the speed differs.
    ///
    /// # Errors
    /// If `threads` is not a positive integer.
    pub fn threads(&self) -> Result<Option<usize>> {
        self.positive_integer("threads")
    }

    /// Evaluate every this many iterations (`eval_every`), if the file says.
    ///
    /// # Errors
    /// If `eval_every` is not a positive integer.
    pub fn eval_every(&self) -> Result<Option<usize>> {
        self.positive_integer("eval_every")
    }

    /// Episodes per evaluation (`eval_episodes`), if the file says.
    ///
    /// # Errors
    /// If `eval_episodes` is not a positive integer.
    pub fn eval_episodes(&self) -> Result<Option<usize>> {
        self.positive_integer("eval_episodes")
    }

    fn positive_integer(&self, key: &str) -> Result<Option<usize>> {
        match self.merged.get(key) {
            None => Ok(None),
            Some(v) => match v.as_u64() {
                Some(n) if n > 0 => Ok(Some(n as usize)),
                _ => Err(RlError::InvalidConfig(format!(
                    "{}: {key} must be a positive integer, not {v}",
                    self.source
                ))),
            },
        }
    }

    /// TRPO's settings: `default` with the file's `trpo` section merged in.
    ///
    /// # Errors
    /// [`RlError::InvalidConfig`] naming the file and the unknown or mistyped field.
    pub fn trpo(&self, default: TrpoConfig) -> Result<TrpoConfig> {
        self.algorithm_section("trpo", default)
    }

    /// REINFORCE's settings: `default` with the file's `reinforce` section merged in.
    ///
    /// # Errors
    /// As [`RunConfig::trpo`].
    pub fn reinforce(&self, default: ReinforceConfig) -> Result<ReinforceConfig> {
        self.algorithm_section("reinforce", default)
    }

    /// PPO's settings: `default` with the file's `ppo` section merged in.
    ///
    /// # Errors
    /// As [`RunConfig::trpo`].
    pub fn ppo(&self, default: PpoConfig) -> Result<PpoConfig> {
        self.algorithm_section("ppo", default)
    }

    /// The baseline: `default`, or the file's `baseline` section over the defaults of the
    /// kind it names.
    ///
    /// # Errors
    /// As [`RunConfig::trpo`].
    pub fn baseline(&self, default: BaselineConfig) -> Result<BaselineConfig> {
        self.baseline_section("baseline", self.merged.get("baseline"), default)
    }

    /// Whether the algorithm's section has a `baseline` of its own.
    pub fn has_algorithm_baseline(&self, algorithm: &str) -> bool {
        self.merged
            .get(algorithm)
            .is_some_and(|s| s.get("baseline").is_some())
    }

    /// One algorithm's baseline: `default` (the env's for that algorithm) under the file's
    /// shared `baseline` section, then the algorithm's own `baseline` (`ppo.baseline`) over
    /// both.
    ///
    /// ```
    /// use rl_runner::config::{BaselineConfig, RunConfig};
    /// let text = r#"{"baseline": {"kind": "mlp", "epochs": 5}, "ppo": {"baseline": {"normalize_outputs": true}}}"#;
    /// let config = RunConfig::from_json_str(text, "inline").unwrap();
    /// let default = BaselineConfig::Mlp(Default::default());
    /// let BaselineConfig::Mlp(ppo) = config.algorithm_baseline("ppo", default.clone()).unwrap() else { panic!() };
    /// assert_eq!((ppo.epochs, ppo.normalize_outputs), (5, true));
    /// let BaselineConfig::Mlp(trpo) = config.algorithm_baseline("trpo", default).unwrap() else { panic!() };
    /// assert_eq!((trpo.epochs, trpo.normalize_outputs), (5, false));
    /// ```
    ///
    /// # Errors
    /// As [`RunConfig::trpo`].
    pub fn algorithm_baseline(
        &self,
        algorithm: &str,
        default: BaselineConfig,
    ) -> Result<BaselineConfig> {
        let shared = self.baseline(default)?;
        let own = self.merged.get(algorithm).and_then(|s| s.get("baseline"));
        self.baseline_section(&format!("{algorithm}.baseline"), own, shared)
    }

    /// `default` with `section` (the file's, at `key`) merged in, starting from the defaults
    /// of another kind when the section names one.
    fn baseline_section(
        &self,
        key: &str,
        section: Option<&Value>,
        default: BaselineConfig,
    ) -> Result<BaselineConfig> {
        let Some(section) = section else {
            return Ok(default);
        };
        let kind = section.get("kind").and_then(Value::as_str);
        let base = match (kind, &default) {
            (Some("mlp"), BaselineConfig::Mlp(_)) | (None, _) => default,
            (Some("mlp"), _) => BaselineConfig::Mlp(MlpBaselineConfig::default()),
            (Some("linear"), _) => BaselineConfig::Linear,
            (Some("zero"), _) => BaselineConfig::Zero,
            (Some(other), _) => {
                return Err(RlError::InvalidConfig(format!(
                    "{}: {key}: unknown kind \"{other}\" (expected linear, mlp or zero)",
                    self.source
                )));
            }
        };
        self.merge_into(key, base, section)
    }

    /// An algorithm's section without its `baseline` (read by
    /// [`algorithm_baseline`](Self::algorithm_baseline)), merged over `default`.
    fn algorithm_section<T: Serialize + for<'de> Deserialize<'de>>(
        &self,
        key: &str,
        default: T,
    ) -> Result<T> {
        let Some(section) = self.merged.get(key) else {
            return Ok(default);
        };
        let mut section = section.clone();
        if let Value::Object(fields) = &mut section {
            fields.remove("baseline");
        }
        self.merge_into(key, default, &section)
    }

    fn merge_into<T: Serialize + for<'de> Deserialize<'de>>(
        &self,
        key: &str,
        default: T,
        section: &Value,
    ) -> Result<T> {
        let mut value = serde_json::to_value(default).expect("configs serialise");
        merge(&mut value, section.clone());
        // The error names the field's path (e.g. `trpo.policy.init_std`), not only the value.
        serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." {
                String::new()
            } else {
                format!(".{path}")
            };
            RlError::InvalidConfig(format!("{}: {key}{field}: {}", self.source, e.inner()))
        })
    }
}

/// Merges `patch` into `base`: objects key by key (recursively), anything else replaced.
fn merge(base: &mut Value, patch: Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(&k) {
                    Some(existing) => merge(existing, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (base, patch) => *base = patch,
    }
}

fn parse_object(text: &str, source: &str) -> Result<Map<String, Value>> {
    match serde_json::from_str::<Value>(text) {
        Ok(Value::Object(map)) => Ok(map),
        Ok(_) => Err(RlError::InvalidConfig(format!(
            "{source}: a config file holds one JSON object"
        ))),
        Err(e) => Err(RlError::InvalidConfig(format!(
            "{source}: not valid JSON ({e})"
        ))),
    }
}

fn load_chain(path: &Path, depth: usize) -> Result<Map<String, Value>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| RlError::Io {
        path: name.clone(),
        source,
    })?;
    let object = parse_object(&text, &name)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    resolve_extends(object, &name, depth, &|parent, depth| {
        load_chain(&dir.join(parent), depth)
    })
}

/// A loader of the file an `extends` names (with the nesting depth, to stop cycles).
type Loader<'a> = dyn Fn(&str, usize) -> Result<Map<String, Value>> + 'a;

/// The object with the file it `extends` (read by `load`) merged under it.
fn resolve_extends(
    mut object: Map<String, Value>,
    source: &str,
    depth: usize,
    load: &Loader<'_>,
) -> Result<Map<String, Value>> {
    let Some(parent) = object.remove("extends") else {
        return Ok(object);
    };
    let Value::String(parent) = parent else {
        return Err(RlError::InvalidConfig(format!(
            "{source}: \"extends\" must be a file name"
        )));
    };
    if depth >= 8 {
        return Err(RlError::InvalidConfig(format!(
            "{source}: \"extends\" nests more than 8 files deep (a cycle?)"
        )));
    }
    let mut base = Value::Object(load(&parent, depth + 1)?);
    base.as_object_mut()
        .expect("an object")
        .remove("description");
    merge(&mut base, Value::Object(object));
    match base {
        Value::Object(map) => Ok(map),
        _ => unreachable!("merging objects gives an object"),
    }
}
