//! The messages between rank 0 (the root, which runs the algorithm) and the workers, and
//! their MPI tags.
//!
//! One batch ("epoch") goes:
//!
//! 1. root -> every worker: [`ToWorker::Batch`] (the actor's bytes, the seed, the path
//!    length, the env steps training has taken);
//! 2. worker -> root: [`ToRoot::Ready`] with its number of threads ("slots"); root ->
//!    worker: one [`ToWorker::Work`] per slot, each with the next unclaimed path index `k`;
//!    worker -> root: [`ToRoot::Finished`] (or [`ToRoot::Failed`]) per path, each answered by
//!    the next `Work`, and so on;
//! 3. once the root holds the batch's prefix, it sends [`ToWorker::Stop`] to every worker
//!    (a busy one abandons its paths at their next step); when no more paths may be claimed
//!    (a path failed), it sends `Stop` to each worker as its last path comes in; each worker
//!    answers `Stop` with
//!    [`ToRoot::Done`], after which it sends nothing more in this epoch (MPI keeps the
//!    order of messages between two ranks), so the next epoch starts clean.
//!
//! [`ToWorker::Shutdown`] ends a worker. At start each worker sends [`ToRoot::Hello`] with
//! its [`Fingerprint`](crate::Fingerprint), answered by [`ToWorker::Welcome`].

use crate::codec::{DecodeError, Reader, Writer};
use rl_core::Path;

/// An MPI tag.
pub type Tag = i32;

/// Root -> worker.
#[derive(Debug, Clone, PartialEq)]
pub enum ToWorker {
    /// The fingerprints agree: serve batches.
    Welcome,
    /// A new batch: the policy snapshot and how to roll out.
    Batch {
        /// The batch's number (from 1).
        epoch: u64,
        /// The sampler's seed (path `k` uses `path_seed(seed, k)`).
        seed: u64,
        /// The longest path.
        max_path_length: u64,
        /// The env steps training had taken before this batch
        /// (`rl_core::Env::set_training_env_steps`).
        training_env_steps: u64,
        /// `std::any::type_name` of the actor, checked by the worker.
        actor_type: String,
        /// The actor, serialised (JSON).
        actor: Vec<u8>,
    },
    /// Roll out path `k`.
    Work {
        /// The batch.
        epoch: u64,
        /// The path index.
        k: u64,
    },
    /// The batch needs nothing more from this worker: abandon the current path, answer
    /// [`ToRoot::Done`].
    Stop {
        /// The batch.
        epoch: u64,
    },
    /// The run is over: exit.
    Shutdown,
}

/// Worker -> root.
#[derive(Debug, Clone, PartialEq)]
pub enum ToRoot {
    /// The worker's fingerprint (JSON), once at start.
    Hello(Vec<u8>),
    /// Ready for the first paths of a batch.
    Ready {
        /// The batch.
        epoch: u64,
        /// How many paths the worker rolls out at once (its threads).
        slots: u64,
    },
    /// Path `k`, rolled out.
    Finished {
        /// The batch.
        epoch: u64,
        /// The path index.
        k: u64,
        /// The path.
        path: Path,
    },
    /// The env failed on path `k`.
    Failed {
        /// The batch.
        epoch: u64,
        /// The path index.
        k: u64,
        /// The env's error.
        message: String,
    },
    /// The answer to [`ToWorker::Stop`]: nothing more comes in this batch.
    Done {
        /// The batch.
        epoch: u64,
    },
    /// The worker cannot go on (e.g. it cannot decode the actor); the run must end.
    Fatal(String),
}

/// The tag of each message kind (distinct, so a worker can probe for `Stop` alone).
pub mod tag {
    use super::Tag;
    /// [`ToWorker::Welcome`](super::ToWorker::Welcome).
    pub const WELCOME: Tag = 1;
    /// [`ToWorker::Batch`](super::ToWorker::Batch).
    pub const BATCH: Tag = 2;
    /// [`ToWorker::Work`](super::ToWorker::Work).
    pub const WORK: Tag = 3;
    /// [`ToWorker::Stop`](super::ToWorker::Stop).
    pub const STOP: Tag = 4;
    /// [`ToWorker::Shutdown`](super::ToWorker::Shutdown).
    pub const SHUTDOWN: Tag = 5;
    /// [`ToRoot::Hello`](super::ToRoot::Hello).
    pub const HELLO: Tag = 11;
    /// [`ToRoot::Ready`](super::ToRoot::Ready).
    pub const READY: Tag = 12;
    /// [`ToRoot::Finished`](super::ToRoot::Finished).
    pub const FINISHED: Tag = 13;
    /// [`ToRoot::Failed`](super::ToRoot::Failed).
    pub const FAILED: Tag = 14;
    /// [`ToRoot::Done`](super::ToRoot::Done).
    pub const DONE: Tag = 15;
    /// [`ToRoot::Fatal`](super::ToRoot::Fatal).
    pub const FATAL: Tag = 16;
}

impl ToWorker {
    /// The message's tag and bytes.
    ///
    /// ```
    /// use rl_mpi::protocol::ToWorker;
    /// let m = ToWorker::Work { epoch: 3, k: 17 };
    /// let (tag, bytes) = m.encode();
    /// assert_eq!(ToWorker::decode(tag, &bytes).unwrap(), m);
    /// ```
    pub fn encode(&self) -> (Tag, Vec<u8>) {
        let mut w = Writer::default();
        let t = match self {
            Self::Welcome => tag::WELCOME,
            Self::Batch {
                epoch,
                seed,
                max_path_length,
                training_env_steps,
                actor_type,
                actor,
            } => {
                w.u64(*epoch)
                    .u64(*seed)
                    .u64(*max_path_length)
                    .u64(*training_env_steps)
                    .bytes(actor_type.as_bytes())
                    .bytes(actor);
                tag::BATCH
            }
            Self::Work { epoch, k } => {
                w.u64(*epoch).u64(*k);
                tag::WORK
            }
            Self::Stop { epoch } => {
                w.u64(*epoch);
                tag::STOP
            }
            Self::Shutdown => tag::SHUTDOWN,
        };
        (t, w.0)
    }

    /// The message of `tag` encoded in `bytes`.
    ///
    /// # Errors
    /// On an unknown tag or malformed bytes.
    pub fn decode(tag: Tag, bytes: &[u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(bytes);
        let m = match tag {
            tag::WELCOME => Self::Welcome,
            tag::BATCH => Self::Batch {
                epoch: r.u64()?,
                seed: r.u64()?,
                max_path_length: r.u64()?,
                training_env_steps: r.u64()?,
                actor_type: String::from_utf8(r.bytes()?)
                    .map_err(|_| DecodeError("the actor type is not UTF-8".into()))?,
                actor: r.bytes()?,
            },
            tag::WORK => Self::Work {
                epoch: r.u64()?,
                k: r.u64()?,
            },
            tag::STOP => Self::Stop { epoch: r.u64()? },
            tag::SHUTDOWN => Self::Shutdown,
            t => return Err(DecodeError(format!("tag {t} is not a message to a worker"))),
        };
        r.finish()?;
        Ok(m)
    }
}

impl ToRoot {
    /// The message's tag and bytes.
    ///
    /// ```
    /// use rl_mpi::protocol::ToRoot;
    /// let m = ToRoot::Failed { epoch: 1, k: 4, message: "NaN action".into() };
    /// let (tag, bytes) = m.encode();
    /// assert_eq!(ToRoot::decode(tag, &bytes).unwrap(), m);
    /// ```
    pub fn encode(&self) -> (Tag, Vec<u8>) {
        let mut w = Writer::default();
        let t = match self {
            Self::Hello(json) => {
                w.bytes(json);
                tag::HELLO
            }
            Self::Ready { epoch, slots } => {
                w.u64(*epoch).u64(*slots);
                tag::READY
            }
            Self::Finished { epoch, k, path } => {
                w.u64(*epoch).u64(*k).path(path);
                tag::FINISHED
            }
            Self::Failed { epoch, k, message } => {
                w.u64(*epoch).u64(*k).bytes(message.as_bytes());
                tag::FAILED
            }
            Self::Done { epoch } => {
                w.u64(*epoch);
                tag::DONE
            }
            Self::Fatal(message) => {
                w.bytes(message.as_bytes());
                tag::FATAL
            }
        };
        (t, w.0)
    }

    /// The message of `tag` encoded in `bytes`.
    ///
    /// # Errors
    /// On an unknown tag or malformed bytes.
    pub fn decode(tag: Tag, bytes: &[u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(bytes);
        let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
        let m = match tag {
            tag::HELLO => Self::Hello(r.bytes()?),
            tag::READY => Self::Ready {
                epoch: r.u64()?,
                slots: r.u64()?,
            },
            tag::FINISHED => Self::Finished {
                epoch: r.u64()?,
                k: r.u64()?,
                path: r.path()?,
            },
            tag::FAILED => Self::Failed {
                epoch: r.u64()?,
                k: r.u64()?,
                message: text(r.bytes()?),
            },
            tag::DONE => Self::Done { epoch: r.u64()? },
            tag::FATAL => Self::Fatal(text(r.bytes()?)),
            t => return Err(DecodeError(format!("tag {t} is not a message to rank 0"))),
        };
        r.finish()?;
        Ok(m)
    }

    /// The epoch the message belongs to (`None` for `Hello` and `Fatal`).
    pub fn epoch(&self) -> Option<u64> {
        match self {
            Self::Ready { epoch, .. }
            | Self::Finished { epoch, .. }
            | Self::Failed { epoch, .. }
            | Self::Done { epoch } => Some(*epoch),
            Self::Hello(_) | Self::Fatal(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_message_round_trips_and_tags_are_distinct() {
        let to_worker = [
            ToWorker::Welcome,
            ToWorker::Batch {
                epoch: 2,
                seed: u64::MAX,
                max_path_length: 1000,
                training_env_steps: 1_500_000,
                actor_type: "rl_core::GaussianMlpActor".into(),
                actor: b"{\"x\":1}".to_vec(),
            },
            ToWorker::Work { epoch: 2, k: 99 },
            ToWorker::Stop { epoch: 2 },
            ToWorker::Shutdown,
        ];
        let path = Path {
            observations: vec![1.0, 2.0],
            actions: vec![0.5],
            rewards: vec![-1.0],
            final_observation: vec![3.0, 4.0],
            terminated: true,
            truncated: false,
        };
        let to_root = [
            ToRoot::Hello(b"{}".to_vec()),
            ToRoot::Ready { epoch: 1, slots: 4 },
            ToRoot::Finished {
                epoch: 1,
                k: 5,
                path,
            },
            ToRoot::Failed {
                epoch: 1,
                k: 6,
                message: "bad".into(),
            },
            ToRoot::Done { epoch: 1 },
            ToRoot::Fatal("oops".into()),
        ];
        let mut tags = Vec::new();
        for m in &to_worker {
            let (t, b) = m.encode();
            assert_eq!(&ToWorker::decode(t, &b).unwrap(), m);
            assert!(
                ToRoot::decode(t, &b).is_err(),
                "{m:?} read as a message to rank 0"
            );
            tags.push(t);
        }
        for m in &to_root {
            let (t, b) = m.encode();
            assert_eq!(&ToRoot::decode(t, &b).unwrap(), m);
            assert!(ToWorker::decode(t, &b).is_err());
            tags.push(t);
        }
        let n = tags.len();
        tags.sort_unstable();
        tags.dedup();
        assert_eq!(tags.len(), n, "two kinds share a tag");
    }
}
