//! A worker rank's loop: roll out the paths rank 0 asks for, with the actor it sends.

use std::time::Duration;

use rl_core::sampler::{path_seed, rollout_while};
use rl_core::{Actor, Env, Result, RlError};
use serde::de::DeserializeOwned;

use crate::protocol::{ToRoot, ToWorker};
use crate::transport::Link;

/// The next message from rank 0, polled with `poll` sleeps in between (without bound: a
/// worker idles while rank 0 updates the policy or evaluates).
pub(crate) fn wait_for_root(link: &mut Link, poll: Duration) -> Result<ToWorker> {
    loop {
        if let Some((_, tag, bytes)) = link.try_receive(Some(0)) {
            return ToWorker::decode(tag, &bytes)
                .map_err(|e| RlError::Distributed(format!("from rank 0: {e}")));
        }
        std::thread::sleep(poll);
    }
}

/// The current batch's actor and rollout settings.
struct Current<A> {
    epoch: u64,
    actor: A,
    seed: u64,
    max_path_length: usize,
}

/// Serves batches until rank 0 says [`ToWorker::Shutdown`].
pub(crate) fn serve<E: Env, A: Actor + DeserializeOwned>(
    link: &mut Link,
    mut env: E,
    poll: Duration,
) -> Result<()> {
    let mut current: Option<Current<A>> = None;
    loop {
        match wait_for_root(link, poll)? {
            ToWorker::Batch {
                epoch,
                seed,
                max_path_length,
                actor_type,
                actor,
            } => {
                let mine = std::any::type_name::<A>();
                let decoded = if actor_type == mine {
                    serde_json::from_slice::<A>(&actor).map_err(|e| e.to_string())
                } else {
                    Err(format!(
                        "rank 0 sends a {actor_type}, this rank rolls out a {mine}"
                    ))
                };
                let actor = match decoded {
                    Ok(actor) => actor,
                    Err(why) => return fatal(link, &why),
                };
                current = Some(Current {
                    epoch,
                    actor,
                    seed,
                    max_path_length: max_path_length as usize,
                });
                link.send_to_root(&ToRoot::Ready { epoch });
            }
            ToWorker::Work { epoch, k } => {
                let Some(c) = current.as_ref().filter(|c| c.epoch == epoch) else {
                    return fatal(
                        link,
                        &format!("path {k} of batch {epoch} without its actor"),
                    );
                };
                let result = {
                    let link: &Link = link;
                    rollout_while(
                        &mut env,
                        &c.actor,
                        c.max_path_length,
                        path_seed(c.seed, k),
                        || !link.stop_pending(),
                    )
                };
                match result {
                    Ok(Some(path)) => link.send_to_root(&ToRoot::Finished { epoch, k, path }),
                    Ok(None) => {} // abandoned: the `Stop` is the next message
                    Err(e) => link.send_to_root(&ToRoot::Failed {
                        epoch,
                        k,
                        message: e.to_string(),
                    }),
                }
            }
            ToWorker::Stop { epoch } => link.send_to_root(&ToRoot::Done { epoch }),
            ToWorker::Shutdown => return Ok(()),
            ToWorker::Welcome => return fatal(link, "a second welcome"),
        }
    }
}

/// Tells rank 0 why this worker stops, and returns that as the error.
fn fatal(link: &mut Link, why: &str) -> Result<()> {
    let message = format!("rank {}: {why}", link.rank());
    link.send_to_root(&ToRoot::Fatal(message.clone()));
    Err(RlError::Distributed(message))
}
