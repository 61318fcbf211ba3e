//! What every rank checks at start: that it runs the same configuration on the same env as
//! rank 0, so that a path rolled out anywhere is the path rank 0 would have rolled out.

use rl_core::Env;
use serde::{Deserialize, Serialize};

/// A rank's identity card, sent to rank 0 at start and compared field by field.
///
/// ```
/// use rl_mpi::Fingerprint;
/// # struct Toy(rl_core::BoxSpace);
/// # impl rl_core::Env for Toy {
/// #   fn observation_space(&self) -> &rl_core::BoxSpace { &self.0 }
/// #   fn action_space(&self) -> &rl_core::BoxSpace { &self.0 }
/// #   fn max_episode_steps(&self) -> usize { 5 }
/// #   fn reset(&mut self, s: Option<u64>) -> Vec<f32> { vec![s.unwrap_or(0) as f32] }
/// #   fn step(&mut self, a: &[f32]) -> rl_core::Result<rl_core::Step> {
/// #     Ok(rl_core::Step { observation: a.to_vec(), reward: 1.0, terminated: false, truncated: false })
/// #   }
/// # }
/// let mut env = Toy(rl_core::BoxSpace::symmetric(1, 1.0));
/// let a = Fingerprint::new(r#"{"trpo":{"step_size":0.01}}"#, &mut env);
/// let b = Fingerprint::new(r#"{"trpo":{"step_size":0.02}}"#, &mut env);
/// assert!(a.mismatch(&a).is_none());
/// assert!(b.mismatch(&a).unwrap().contains("configuration"));
/// // The same version built from another commit: its paths may differ, so it is refused.
/// let c = a.clone().with_build("f827eee");
/// assert!(c.mismatch(&a.clone().with_build("fabdc75")).unwrap().contains("f827eee"));
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fingerprint {
    /// FNV-1a of the resolved configuration (JSON), as 16 hex digits.
    pub config: String,
    /// FNV-1a of a short probe of the env (spaces, a seeded reset, three zero-action steps):
    /// a different model file or build of the env changes it.
    pub env: String,
    /// This program's version.
    pub version: String,
    /// The program's build (the CLI gives its full commit hash, with `-dirty` for
    /// uncommitted changes), empty where the caller does not know it
    /// ([`Fingerprint::with_build`]). Two trees with different uncommitted changes on one
    /// commit read the same: only the configuration and the env probe can tell them apart,
    /// and a change to the algorithm or sampler code slips through. A rank 0 from before this
    /// field ignores it (same version): it does not refuse a newer worker.
    #[serde(default)]
    pub build: String,
    /// The host, for the error message.
    pub host: String,
}

impl Fingerprint {
    /// The fingerprint of a rank that resolved `config_json` and built `env` (which it
    /// resets and steps: build a fresh one afterwards if that matters).
    pub fn new<E: Env>(config_json: &str, env: &mut E) -> Self {
        Self {
            config: hex(fnv1a(config_json.as_bytes())),
            env: hex(env_probe(env)),
            version: env!("CARGO_PKG_VERSION").to_string(),
            build: String::new(),
            host: host_name(),
        }
    }

    /// The same fingerprint naming the program's `build`: ranks of one version built from
    /// different commits (whose policies or samplers may roll out other paths) are then
    /// refused at the handshake.
    #[must_use]
    pub fn with_build(self, build: &str) -> Self {
        Self {
            build: build.to_string(),
            ..self
        }
    }

    /// What differs between this (a worker's) fingerprint and rank 0's, as a sentence;
    /// `None` if they agree.
    pub fn mismatch(&self, root: &Self) -> Option<String> {
        if self.version != root.version {
            Some(format!(
                "runs version {} of rl-mpi, rank 0 runs {}: install the same build on every host",
                self.version, root.version
            ))
        } else if self.build != root.build {
            Some(format!(
                "runs build {}, rank 0 runs build {}: install the same build on every host",
                or_unknown(&self.build),
                or_unknown(&root.build)
            ))
        } else if self.config != root.config {
            Some(
                "resolved another configuration than rank 0 (config file, --set, --steps or env \
                 flags differ): give every rank the same command line and files"
                    .into(),
            )
        } else if self.env != root.env {
            Some(
                "built another env than rank 0 (its first steps differ: another model file, \
                 or another MuJoCo build?)"
                    .into(),
            )
        } else {
            None
        }
    }
}

fn or_unknown(build: &str) -> &str {
    if build.is_empty() { "(unknown)" } else { build }
}

/// FNV-1a, 64 bit.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn hex(h: u64) -> String {
    format!("{h:016x}")
}

/// Hashes the env's spaces, a reset with a fixed seed and three steps of the zero action
/// (or the error the env gives), as bits.
fn env_probe<E: Env>(env: &mut E) -> u64 {
    let mut bytes = Vec::new();
    let (obs, act) = (env.observation_space(), env.action_space());
    for v in obs
        .low
        .iter()
        .chain(&obs.high)
        .chain(&act.low)
        .chain(&act.high)
    {
        bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    bytes.extend_from_slice(&(env.max_episode_steps() as u64).to_le_bytes());
    let zero = vec![0.0f32; act.dim()];
    for x in env.reset(Some(0x5EED)) {
        bytes.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    for _ in 0..3 {
        match env.step(&zero) {
            Ok(step) => {
                for x in &step.observation {
                    bytes.extend_from_slice(&x.to_bits().to_le_bytes());
                }
                bytes.extend_from_slice(&step.reward.to_bits().to_le_bytes());
                bytes.push(u8::from(step.terminated) | (u8::from(step.truncated) << 1));
                if step.terminated || step.truncated {
                    break;
                }
            }
            Err(e) => {
                bytes.extend_from_slice(e.to_string().as_bytes());
                break;
            }
        }
    }
    fnv1a(&bytes)
}

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown host".into())
}

#[cfg(test)]
mod tests {
    use super::Fingerprint;

    fn card(build: &str) -> Fingerprint {
        Fingerprint {
            config: "c".into(),
            env: "e".into(),
            version: "0.1.0".into(),
            build: build.into(),
            host: "h".into(),
        }
    }

    /// A worker from before the build field sends none: it reads as unknown and is refused
    /// by a rank 0 that knows its own, with both named.
    #[test]
    fn a_worker_that_sends_no_build_is_refused_by_a_rank_0_that_has_one() {
        let old = r#"{"config":"c","env":"e","version":"0.1.0","host":"h"}"#;
        let worker: Fingerprint = serde_json::from_str(old).unwrap();
        assert_eq!(worker, card(""));
        let why = worker.mismatch(&card("4f1c0de")).unwrap();
        assert!(
            why.contains("(unknown)") && why.contains("4f1c0de"),
            "{why}"
        );
        assert!(card("4f1c0de").mismatch(&card("4f1c0de")).is_none());
    }
}
