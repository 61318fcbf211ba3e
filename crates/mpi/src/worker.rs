//! A worker rank's loop: roll out the paths rank 0 asks for, with the actor it sends, on one
//! thread (the one that talks to MPI, checking for `Stop` between steps) or on several
//! (the MPI thread then only relays).

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, mpsc};
use std::time::Duration;

use rl_core::sampler::{path_seed, rollout_while};
use rl_core::{Actor, Env, Path, Result, RlError};
use serde::de::DeserializeOwned;

use crate::protocol::{ToRoot, ToWorker};
use crate::transport::Link;

/// The next message from rank 0, polled with `poll` sleeps in between (without bound: a
/// worker idles while rank 0 updates the policy or evaluates).
pub(crate) fn wait_for_root(link: &mut Link, poll: Duration) -> Result<ToWorker> {
    loop {
        if let Some(message) = try_from_root(link)? {
            return Ok(message);
        }
        std::thread::sleep(poll);
    }
}

/// A message from rank 0, if one has arrived.
fn try_from_root(link: &mut Link) -> Result<Option<ToWorker>> {
    link.try_receive(Some(0))
        .map(|(_, tag, bytes)| {
            ToWorker::decode(tag, &bytes)
                .map_err(|e| RlError::Distributed(format!("from rank 0: {e}")))
        })
        .transpose()
}

/// One batch's actor and rollout settings.
struct Current<A> {
    epoch: u64,
    actor: A,
    seed: u64,
    max_path_length: usize,
}

/// Serves batches on `envs` (one path at a time on each) until rank 0 says
/// [`ToWorker::Shutdown`].
pub(crate) fn serve<E: Env + Send, A: Actor + DeserializeOwned>(
    link: &mut Link,
    mut envs: Vec<E>,
    poll: Duration,
) -> Result<()> {
    loop {
        let current: Current<A> = match wait_for_root(link, poll)? {
            ToWorker::Batch {
                epoch,
                seed,
                max_path_length,
                training_env_steps,
                actor_type,
                actor,
            } => {
                for env in &mut envs {
                    env.set_training_env_steps(training_env_steps as usize);
                }
                let mine = std::any::type_name::<A>();
                let decoded = if actor_type == mine {
                    serde_json::from_slice::<A>(&actor).map_err(|e| e.to_string())
                } else {
                    Err(format!(
                        "rank 0 sends a {actor_type}, this rank rolls out a {mine}"
                    ))
                };
                match decoded {
                    Ok(actor) => Current {
                        epoch,
                        actor,
                        seed,
                        max_path_length: max_path_length as usize,
                    },
                    Err(why) => return fatal(link, &why),
                }
            }
            ToWorker::Shutdown => return Ok(()),
            other => return fatal(link, &format!("{other:?} outside a batch")),
        };
        link.send_to_root(&ToRoot::Ready {
            epoch: current.epoch,
            slots: envs.len() as u64,
        });
        match envs.as_mut_slice() {
            [env] => serve_batch_inline(link, env, &current, poll)?,
            envs => serve_batch_threaded(link, envs, &current, poll)?,
        }
        link.send_to_root(&ToRoot::Done {
            epoch: current.epoch,
        });
    }
}

/// One batch on this thread: each `Work` rolled out here, checking for `Stop` between steps.
fn serve_batch_inline<E: Env, A: Actor>(
    link: &mut Link,
    env: &mut E,
    c: &Current<A>,
    poll: Duration,
) -> Result<()> {
    loop {
        match wait_for_root(link, poll)? {
            ToWorker::Work { epoch, k } if epoch == c.epoch => {
                let result = {
                    let link: &Link = link;
                    rollout_while(
                        env,
                        &c.actor,
                        c.max_path_length,
                        path_seed(c.seed, k),
                        || !link.stop_pending(),
                    )
                };
                send_result(link, c.epoch, k, result);
            }
            ToWorker::Stop { epoch } if epoch == c.epoch => return Ok(()),
            other => return fatal(link, &format!("{other:?} during batch {}", c.epoch)),
        }
    }
}

/// What the rollout threads share with the thread that talks to MPI.
struct Queue {
    /// Paths assigned and not yet started.
    waiting: Mutex<VecDeque<u64>>,
    wake: Condvar,
    /// `Stop` came: abandon the running paths.
    stop: AtomicBool,
    /// The batch is over: the threads return.
    closed: AtomicBool,
}

/// One batch on one thread per env: this thread relays `Work` to them and their paths to
/// rank 0; on `Stop` they abandon their paths, and it returns once all are idle.
fn serve_batch_threaded<E: Env + Send, A: Actor>(
    link: &mut Link,
    envs: &mut [E],
    c: &Current<A>,
    poll: Duration,
) -> Result<()> {
    let queue = Queue {
        waiting: Mutex::new(VecDeque::new()),
        wake: Condvar::new(),
        stop: AtomicBool::new(false),
        closed: AtomicBool::new(false),
    };
    let (results, finished) = mpsc::channel::<(u64, Result<Option<Path>>)>();
    std::thread::scope(|scope| {
        for env in envs.iter_mut() {
            let (queue, results) = (&queue, results.clone());
            scope.spawn(move || {
                while let Some(k) = next_path(queue) {
                    let result = rollout_while(
                        env,
                        &c.actor,
                        c.max_path_length,
                        path_seed(c.seed, k),
                        || !queue.stop.load(Ordering::Relaxed),
                    );
                    if results.send((k, result)).is_err() {
                        return;
                    }
                }
            });
        }
        let relayed = relay(link, c, &queue, &finished, poll);
        queue.closed.store(true, Ordering::SeqCst);
        queue.stop.store(true, Ordering::SeqCst);
        queue.wake.notify_all();
        relayed
    })
}

/// The next assigned path, waiting for one; `None` once the batch is over.
fn next_path(queue: &Queue) -> Option<u64> {
    let mut waiting = queue.waiting.lock().expect("a rollout thread panicked");
    loop {
        if queue.closed.load(Ordering::SeqCst) {
            return None;
        }
        if let Some(k) = waiting.pop_front() {
            return Some(k);
        }
        waiting = queue.wake.wait(waiting).expect("a rollout thread panicked");
    }
}

/// The MPI thread's loop during a threaded batch.
fn relay<A>(
    link: &mut Link,
    c: &Current<A>,
    queue: &Queue,
    finished: &mpsc::Receiver<(u64, Result<Option<Path>>)>,
    poll: Duration,
) -> Result<()> {
    let mut outstanding = 0usize;
    let mut stopping = false;
    loop {
        let mut progress = false;
        while let Ok((k, result)) = finished.try_recv() {
            progress = true;
            outstanding -= 1;
            if !stopping {
                send_result(link, c.epoch, k, result);
            }
        }
        if let Some(message) = try_from_root(link)? {
            progress = true;
            match message {
                ToWorker::Work { epoch, k } if epoch == c.epoch && !stopping => {
                    outstanding += 1;
                    queue
                        .waiting
                        .lock()
                        .expect("a rollout thread panicked")
                        .push_back(k);
                    queue.wake.notify_one();
                }
                ToWorker::Stop { epoch } if epoch == c.epoch => {
                    stopping = true;
                    queue.stop.store(true, Ordering::SeqCst);
                    let mut waiting = queue.waiting.lock().expect("a rollout thread panicked");
                    outstanding -= waiting.len();
                    waiting.clear();
                }
                other => return fatal(link, &format!("{other:?} during batch {}", c.epoch)),
            }
        }
        if stopping && outstanding == 0 {
            return Ok(());
        }
        if !progress {
            std::thread::sleep(poll);
        }
    }
}

/// Sends rank 0 the outcome of path `k` (nothing for an abandoned one: its `Stop` is on the
/// way).
fn send_result(link: &mut Link, epoch: u64, k: u64, result: Result<Option<Path>>) {
    match result {
        Ok(Some(path)) => link.send_to_root(&ToRoot::Finished { epoch, k, path }),
        Ok(None) => {}
        Err(e) => link.send_to_root(&ToRoot::Failed {
            epoch,
            k,
            message: e.to_string(),
        }),
    }
}

/// Tells rank 0 why this worker stops, and returns that as the error.
fn fatal(link: &mut Link, why: &str) -> Result<()> {
    let message = format!("rank {}: {why}", link.rank());
    link.send_to_root(&ToRoot::Fatal(message.clone()));
    Err(RlError::Distributed(message))
}
