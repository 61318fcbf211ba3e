//! The batch rule of [`rl_core::Sampler`], for paths that finish in any order on any rank:
//! claim indices `k0, k0 + 1, ...`, file finished paths by `k`, and the batch is the shortest
//! gap-free prefix holding `batch_size` steps.

use std::sync::atomic::{AtomicU64, Ordering};

use rl_core::{Path, RlError};

/// One batch's bookkeeping, shared (behind a mutex) by the root's local threads and its
/// message loop.
#[derive(Debug)]
pub(crate) struct Prefix {
    first: u64,
    target: usize,
    next: u64,
    /// Finished paths by `k - first`, `None` while running.
    finished: Vec<Option<Path>>,
    prefix_paths: usize,
    prefix_steps: usize,
    /// The first failure by path index: the one a serial sampler would have returned.
    failure: Option<(u64, RlError)>,
}

/// Where the batch ends: `u64::MAX` until the prefix is complete. Read without the lock by
/// every rollout, at every step.
#[derive(Debug)]
pub(crate) struct End(AtomicU64);

impl End {
    pub fn new() -> Self {
        Self(AtomicU64::new(u64::MAX))
    }

    /// The first path index the batch does not need (`u64::MAX`: not known yet).
    pub fn get(&self) -> u64 {
        self.0.load(Ordering::SeqCst)
    }

    /// Whether path `k` may still be part of the batch.
    pub fn needs(&self, k: u64) -> bool {
        k < self.0.load(Ordering::Relaxed)
    }

    pub fn is_known(&self) -> bool {
        self.get() != u64::MAX
    }

    /// Stops every rollout at its next step (the batch is abandoned).
    pub fn halt(&self) {
        self.0.store(0, Ordering::SeqCst);
    }
}

impl Prefix {
    /// A batch starting at path `first`, of at least `target` steps (at least one).
    pub fn new(first: u64, target: usize) -> Self {
        Self {
            first,
            target: target.max(1),
            next: first,
            finished: Vec::new(),
            prefix_paths: 0,
            prefix_steps: 0,
            failure: None,
        }
    }

    /// The next path index to roll out; `None` once the batch is complete or a path failed.
    pub fn claim(&mut self, end: &End) -> Option<u64> {
        if self.failure.is_some() || end.is_known() {
            return None;
        }
        self.next += 1;
        Some(self.next - 1)
    }

    /// Files finished path `k`; completes the batch in `end` once the prefix holds enough
    /// steps. A path at or past a known end is dropped.
    pub fn file(&mut self, k: u64, path: Path, end: &End) {
        if k < self.first || k >= self.next || !end.needs(k) {
            return;
        }
        let i = (k - self.first) as usize;
        if self.finished.len() <= i {
            self.finished.resize_with(i + 1, || None);
        }
        self.finished[i] = Some(path);
        while !end.is_known() {
            let Some(steps) = self
                .finished
                .get(self.prefix_paths)
                .and_then(|q| q.as_ref().map(Path::len))
            else {
                break;
            };
            self.prefix_paths += 1;
            self.prefix_steps += steps;
            if self.prefix_steps >= self.target {
                end.0
                    .store(self.first + self.prefix_paths as u64, Ordering::SeqCst);
            }
        }
    }

    /// Records that path `k` failed; the earliest failure is kept.
    pub fn fail(&mut self, k: u64, error: RlError) {
        if self.failure.as_ref().is_none_or(|(j, _)| k < *j) {
            self.failure = Some((k, error));
        }
    }

    /// Whether a path failed (then no more paths are claimed).
    pub fn has_failed(&self) -> bool {
        self.failure.is_some()
    }

    /// The batch's paths in order, or the failure a serial sampler would have met; and the
    /// index of the next batch's first path.
    ///
    /// # Errors
    /// The earliest failure inside the batch (or any failure if the batch is incomplete).
    pub fn into_paths(self, end: &End) -> Result<(Vec<Path>, u64), RlError> {
        let needed = end.get();
        if let Some((k, error)) = self.failure
            && k < needed
        {
            return Err(error);
        }
        if needed == u64::MAX || needed < self.first {
            return Err(RlError::Distributed(
                "the batch ended before its paths were complete".into(),
            ));
        }
        let count = (needed - self.first) as usize;
        let paths = self
            .finished
            .into_iter()
            .take(count)
            .map(|p| p.expect("the prefix is complete"))
            .collect();
        Ok((paths, needed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(len: usize, tag: f32) -> Path {
        Path {
            observations: vec![tag; len],
            actions: vec![tag; len],
            rewards: vec![1.0; len],
            final_observation: vec![tag],
            terminated: false,
            truncated: true,
        }
    }

    #[test]
    fn the_prefix_is_the_same_whatever_order_paths_finish_in() {
        let lengths = [3usize, 1, 4, 1, 5, 9, 2, 6];
        // Serially: 3 + 1 + 4 + 1 = 9 >= 9, so paths 10..14 from first = 10.
        for order in [
            vec![0, 1, 2, 3, 4, 5],
            vec![5, 4, 3, 2, 1, 0],
            vec![2, 0, 5, 3, 1, 4],
        ] {
            let (mut prefix, end) = (Prefix::new(10, 9), End::new());
            let claimed: Vec<u64> = (0..6).map(|_| prefix.claim(&end).unwrap()).collect();
            assert_eq!(claimed, (10..16).collect::<Vec<_>>());
            for &i in &order {
                prefix.file(10 + i as u64, path(lengths[i], i as f32), &end);
            }
            assert_eq!(end.get(), 14, "order {order:?}");
            assert_eq!(prefix.claim(&end), None, "no claims after the end");
            let (paths, next) = prefix.into_paths(&end).unwrap();
            assert_eq!(next, 14);
            let tags: Vec<f32> = paths.iter().map(|p| p.final_observation[0]).collect();
            assert_eq!(tags, vec![0.0, 1.0, 2.0, 3.0]);
        }
    }

    #[test]
    fn failures_inside_the_batch_win_and_past_it_are_ignored() {
        let (mut prefix, end) = (Prefix::new(0, 2), End::new());
        for _ in 0..3 {
            prefix.claim(&end);
        }
        prefix.fail(2, RlError::InvalidConfig("late".into()));
        prefix.file(0, path(1, 0.0), &end);
        prefix.file(1, path(1, 1.0), &end);
        assert_eq!(prefix.into_paths(&end).unwrap().0.len(), 2);

        let (mut prefix, end) = (Prefix::new(0, 5), End::new());
        for _ in 0..3 {
            prefix.claim(&end);
        }
        assert!(!prefix.has_failed());
        prefix.fail(2, RlError::InvalidConfig("second".into()));
        prefix.fail(1, RlError::InvalidConfig("first".into()));
        assert!(prefix.has_failed());
        assert_eq!(prefix.claim(&end), None, "no claims after a failure");
        prefix.file(0, path(1, 0.0), &end);
        let err = prefix.into_paths(&end).unwrap_err().to_string();
        assert!(err.contains("first"), "{err}");
    }

    #[test]
    fn a_halted_batch_needs_no_path_and_claims_none() {
        let (mut prefix, end) = (Prefix::new(5, 100), End::new());
        assert_eq!(prefix.claim(&end), Some(5));
        assert!(end.needs(5) && !end.is_known());
        end.halt();
        assert!(!end.needs(5) && end.is_known());
        assert_eq!(prefix.claim(&end), None);
        prefix.file(5, path(200, 0.0), &end);
        assert!(prefix.into_paths(&end).is_err(), "nothing completed");
    }
}
