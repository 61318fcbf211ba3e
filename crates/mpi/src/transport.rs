//! Point-to-point messages over `MPI_COMM_WORLD`, never blocking to wait: every receive is a
//! non-blocking matched probe (`MPI_Improbe`), so a caller can bound its waits and sleep
//! between polls (a blocking `MPI_Recv` busy-waits a whole core in Open MPI, which would
//! slow rank 0's update on a shared machine).

use std::time::{Duration, Instant};

use mpi::Rank;
use mpi::point_to_point::{Destination, MatchedReceiveVec, Source};
use mpi::request::{Request, StaticScope};
use mpi::topology::{Communicator, SimpleCommunicator};

use crate::protocol::{Tag, ToRoot, ToWorker, tag};

/// What went through a [`Link`]: bytes and messages each way, and the seconds spent inside
/// MPI calls (sends, probes, receives; not the sleeps between polls).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Traffic {
    /// Bytes sent.
    pub bytes_sent: u64,
    /// Bytes received.
    pub bytes_received: u64,
    /// Messages sent.
    pub messages_sent: u64,
    /// Messages received.
    pub messages_received: u64,
    /// Seconds inside MPI calls: sends, receives, and polls.
    pub mpi_seconds: f64,
    /// The part of `mpi_seconds` spent in polls that found nothing (the probes rank 0 makes
    /// between its own env steps and while it waits).
    pub poll_seconds: f64,
}

impl Traffic {
    /// What went through between `earlier` and `self`.
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            bytes_sent: self.bytes_sent - earlier.bytes_sent,
            bytes_received: self.bytes_received - earlier.bytes_received,
            messages_sent: self.messages_sent - earlier.messages_sent,
            messages_received: self.messages_received - earlier.messages_received,
            mpi_seconds: self.mpi_seconds - earlier.mpi_seconds,
            poll_seconds: self.poll_seconds - earlier.poll_seconds,
        }
    }
}

/// This process's end of the world communicator. Only the thread that initialised MPI uses
/// it (`MPI_THREAD_FUNNELED`).
pub(crate) struct Link {
    world: SimpleCommunicator,
    pub traffic: Traffic,
}

impl Link {
    pub fn new() -> Self {
        Self {
            world: SimpleCommunicator::world(),
            traffic: Traffic::default(),
        }
    }

    pub fn rank(&self) -> Rank {
        self.world.rank()
    }

    pub fn size(&self) -> Rank {
        self.world.size()
    }

    /// Sends `bytes` with `tag` to rank `to` (`MPI_Send`: returns once the buffer may be
    /// reused; small messages go at once, large ones once the receiver matched them).
    pub fn send(&mut self, to: Rank, tag: Tag, bytes: &[u8]) {
        let start = Instant::now();
        self.world.process_at_rank(to).send_with_tag(bytes, tag);
        self.traffic.mpi_seconds += start.elapsed().as_secs_f64();
        self.traffic.bytes_sent += bytes.len() as u64;
        self.traffic.messages_sent += 1;
    }

    /// Sends `bytes` with `tag` to every rank in `to` at once (`MPI_Isend`), and waits at
    /// most `timeout` for all of them to take it: a large message completes only once its
    /// receiver matched it, which a stopped rank never does.
    ///
    /// # Errors
    /// The first rank that had not taken it in time. The buffer is then leaked, as MPI may
    /// still read it; the caller is expected to end the run.
    pub fn send_to_all(
        &mut self,
        to: impl Iterator<Item = Rank>,
        tag: Tag,
        bytes: Vec<u8>,
        timeout: Duration,
        poll: Duration,
    ) -> Result<(), Rank> {
        let start = Instant::now();
        let len = bytes.len() as u64;
        let buffer: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        let mut pending: Vec<(Rank, Request<'static, [u8]>)> = to
            .map(|r| {
                let request =
                    self.world
                        .process_at_rank(r)
                        .immediate_send_with_tag(StaticScope, buffer, tag);
                (r, request)
            })
            .collect();
        self.traffic.bytes_sent += len * pending.len() as u64;
        self.traffic.messages_sent += pending.len() as u64;
        loop {
            let probe = Instant::now();
            pending = pending
                .into_iter()
                .filter_map(|(r, request)| request.test().err().map(|request| (r, request)))
                .collect();
            self.traffic.mpi_seconds += probe.elapsed().as_secs_f64();
            if pending.is_empty() {
                // SAFETY: the buffer came from `Box::leak` above, and no request uses it now.
                drop(unsafe { Box::from_raw(std::ptr::from_ref(buffer).cast_mut()) });
                return Ok(());
            }
            if start.elapsed() > timeout {
                let late = pending[0].0;
                // A request may not be dropped before it completes; this one never may.
                std::mem::forget(pending);
                return Err(late);
            }
            std::thread::sleep(poll);
        }
    }

    /// Sends `message` to worker `to`.
    pub fn send_to_worker(&mut self, to: Rank, message: &ToWorker) {
        let (tag, bytes) = message.encode();
        self.send(to, tag, &bytes);
    }

    /// Sends `message` to rank 0.
    pub fn send_to_root(&mut self, message: &ToRoot) {
        let (tag, bytes) = message.encode();
        self.send(0, tag, &bytes);
    }

    /// A message that has arrived, from rank `from` or any rank: its source, tag and bytes.
    pub fn try_receive(&mut self, from: Option<Rank>) -> Option<(Rank, Tag, Vec<u8>)> {
        let start = Instant::now();
        let probe = match from {
            Some(rank) => self.world.process_at_rank(rank).immediate_matched_probe(),
            None => self.world.any_process().immediate_matched_probe(),
        };
        let received = probe.map(|matched| {
            let (source, tag) = (matched.1.source_rank(), matched.1.tag());
            let (bytes, _) = matched.matched_receive_vec::<u8>();
            (source, tag, bytes)
        });
        let seconds = start.elapsed().as_secs_f64();
        self.traffic.mpi_seconds += seconds;
        match &received {
            Some((_, _, bytes)) => {
                self.traffic.bytes_received += bytes.len() as u64;
                self.traffic.messages_received += 1;
            }
            None => self.traffic.poll_seconds += seconds,
        }
        received
    }

    /// Whether rank 0 has sent `Stop` (not yet received): a worker asks between env steps.
    pub fn stop_pending(&self) -> bool {
        self.world
            .process_at_rank(0)
            .immediate_probe_with_tag(tag::STOP)
            .is_some()
    }
}
