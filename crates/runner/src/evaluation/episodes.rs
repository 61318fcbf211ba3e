//! An evaluation's episodes, each from its own seeded reset: on one env, or spread over
//! several envs with a thread each. An episode depends on its reset seed alone (the env's
//! reset sets its whole state, the sampled actions' noise is seeded from the same seed), and
//! the reports come back in episode order, so the summary is the same for any number of envs.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rl_core::policy::Actor;
use rl_core::{Env, GaussianMlpPolicy, Policy, Result};

use super::{
    Aggregate, EpisodeReport, EvalActions, EvalSummary, Metric, Success, ensure_policy_fits,
};

/// Mixed into an episode's reset seed to seed its action noise ([`EvalActions::Sampled`]), so
/// that the noise is not the reset's own random stream.
const ACTION_NOISE_SEED: u64 = 0x6e6f_6973_655f_6576;

/// What every episode of one evaluation shares.
struct Episode<'a, M> {
    measure: &'a M,
    metrics: &'static [Metric],
    policy: &'a GaussianMlpPolicy,
    /// The exploring policy, for [`EvalActions::Sampled`].
    actor: Option<&'a <GaussianMlpPolicy as Policy>::Actor>,
}

impl<M> Episode<'_, M> {
    /// The episode from the reset seeded `episode_seed`, measuring the metrics every step.
    fn run<E: Env>(&self, env: &mut E, episode_seed: u64) -> Result<EpisodeReport>
    where
        M: Fn(&E, &mut [f64]),
    {
        let mut observation = env.reset(Some(episode_seed));
        // The sampled episode's noise generator and path noise state (gSDE's held draw).
        let mut sampling = self.actor.map(|actor| {
            let rng = ChaCha8Rng::seed_from_u64(episode_seed ^ ACTION_NOISE_SEED);
            (actor, rng, Vec::new())
        });
        let (mut total, mut length) = (0.0, 0);
        let mut values = vec![0.0; self.metrics.len()];
        let mut sums = vec![0.0; self.metrics.len()];
        loop {
            let action = match &mut sampling {
                None => self.policy.deterministic_action(&observation),
                Some((actor, rng, noise)) => {
                    actor.sample_action_in_path(&observation, length, noise, rng)
                }
            };
            let step = env.step(&action)?;
            total += step.reward;
            length += 1;
            (self.measure)(env, &mut values);
            for (s, v) in sums.iter_mut().zip(&values) {
                *s += v;
            }
            observation = step.observation;
            if step.terminated || step.truncated {
                break;
            }
        }
        Ok(EpisodeReport {
            episode_return: total,
            length,
            metrics: self
                .metrics
                .iter()
                .zip(sums.iter().zip(&values))
                .map(|(m, (sum, last))| match m.aggregate {
                    Aggregate::StepMean => sum / length as f64,
                    Aggregate::AtEnd => *last,
                })
                .collect(),
        })
    }
}

/// Runs `episodes` episodes from resets seeded `seed, seed + 1, ...` on `envs` (at least
/// one): with one env in turn, with more each on its own thread, env `k` taking episodes
/// `k, k + n, ...`. The summary lists the episodes in seed order; on an error, the error of
/// the first episode that failed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_episodes<E: Env + Send>(
    envs: &mut [E],
    measure: &(impl Fn(&E, &mut [f64]) + Sync),
    metrics: &'static [Metric],
    success: Option<Success>,
    policy: &GaussianMlpPolicy,
    episodes: usize,
    seed: u64,
    actions: EvalActions,
) -> Result<EvalSummary> {
    let first = envs
        .first()
        .expect("an evaluation runs on at least one env");
    ensure_policy_fits(first, policy)?;
    let max_episode_steps = first.max_episode_steps();
    let actor = (actions == EvalActions::Sampled).then(|| policy.actor());
    let episode = Episode {
        measure,
        metrics,
        policy,
        actor: actor.as_ref(),
    };
    let seed_of = |i: usize| seed.wrapping_add(i as u64);
    let workers = envs.len().min(episodes).max(1);
    let reports: Vec<EpisodeReport> = if workers == 1 {
        (0..episodes)
            .map(|i| episode.run(&mut envs[0], seed_of(i)))
            .collect::<Result<_>>()?
    } else {
        let mut slots: Vec<Option<Result<EpisodeReport>>> = (0..episodes).map(|_| None).collect();
        std::thread::scope(|scope| {
            let episode = &episode;
            let runs: Vec<_> = envs[..workers]
                .iter_mut()
                .enumerate()
                .map(|(k, env)| {
                    scope.spawn(move || {
                        (k..episodes)
                            .step_by(workers)
                            .map(|i| (i, episode.run(env, seed_of(i))))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            for run in runs {
                let done = run
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
                for (i, report) in done {
                    slots[i] = Some(report);
                }
            }
        });
        slots
            .into_iter()
            .map(|slot| slot.expect("every episode ran"))
            .collect::<Result<_>>()?
    };
    Ok(EvalSummary {
        episodes: reports,
        max_episode_steps,
        metrics,
        success,
    })
}
