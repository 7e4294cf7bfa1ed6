//! A worker's side of the portfolio as plain logic: the slots assigned to it wait in a queue
//! and run one at a time; a Cancel drops queued slots and flags the running one, whose solver
//! checks the flag (`tamp::Settings::cancel`) and stops within milliseconds.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The slot a worker is solving.
#[derive(Debug, Clone)]
pub struct Running {
    /// Job id.
    pub job_id: u64,
    /// Slot.
    pub slot: u32,
    /// Set by a Cancel; the solver polls it.
    pub cancel: Arc<AtomicBool>,
}

/// The queue of one worker.
#[derive(Debug, Default)]
pub struct Queue {
    pending: VecDeque<schema::Subproblem>,
    running: Option<Running>,
    /// The latest cancels (job, lowest slot): jobs and cancels come on two topics, so a job
    /// withdrawn right after it was sent may be read after its cancel and must not start.
    cancelled: VecDeque<(u64, u32)>,
}

/// How many cancels a queue remembers (far more than can overtake their jobs).
const REMEMBERED_CANCELS: usize = 64;

impl Queue {
    /// An empty queue.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes a slot assigned to `me`; slots for other workers are ignored. Returns whether it
    /// was queued.
    pub fn offer(&mut self, me: &str, job: schema::Subproblem) -> bool {
        if job.assignee != me {
            return false;
        }
        let dup = |j: &schema::Subproblem| j.job_id == job.job_id && j.slot == job.slot;
        let running = self
            .running
            .as_ref()
            .is_some_and(|r| r.job_id == job.job_id && r.slot == job.slot);
        let withdrawn = self
            .cancelled
            .iter()
            .any(|&(id, from)| id == job.job_id && job.slot >= from);
        if running || withdrawn || self.pending.iter().any(dup) {
            return false;
        }
        self.pending.push_back(job);
        true
    }

    /// Applies a Cancel: drops matching queued slots (returned, so the worker can report them)
    /// and flags the running slot if it matches.
    pub fn cancel(&mut self, c: &schema::Cancel) -> Vec<schema::Subproblem> {
        if self.cancelled.len() == REMEMBERED_CANCELS {
            self.cancelled.pop_front();
        }
        self.cancelled.push_back((c.job_id, c.from_slot));
        let hit = |job_id: u64, slot: u32| job_id == c.job_id && slot >= c.from_slot;
        let (dropped, kept): (Vec<_>, Vec<_>) =
            self.pending.drain(..).partition(|j| hit(j.job_id, j.slot));
        self.pending = kept.into();
        if let Some(r) = &self.running
            && hit(r.job_id, r.slot)
        {
            r.cancel.store(true, Ordering::Relaxed);
        }
        dropped
    }

    /// Starts the next queued slot if none runs.
    pub fn start_next(&mut self) -> Option<(schema::Subproblem, Arc<AtomicBool>)> {
        if self.running.is_some() {
            return None;
        }
        let job = self.pending.pop_front()?;
        let cancel = Arc::new(AtomicBool::new(false));
        self.running = Some(Running {
            job_id: job.job_id,
            slot: job.slot,
            cancel: cancel.clone(),
        });
        Some((job, cancel))
    }

    /// The running slot finished.
    pub fn finish(&mut self) {
        self.running = None;
    }

    /// The running slot.
    pub fn running(&self) -> Option<&Running> {
        self.running.as_ref()
    }

    /// Queued slots.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(id: u64, slot: u32, to: &str) -> schema::Subproblem {
        schema::Subproblem {
            job_id: id,
            slot,
            assignee: to.into(),
            ..Default::default()
        }
    }

    #[test]
    fn only_own_slots_are_taken_once() {
        let mut q = Queue::new();
        assert!(!q.offer("a", job(1, 0, "b")));
        assert!(q.offer("a", job(1, 0, "a")));
        assert!(
            !q.offer("a", job(1, 0, "a")),
            "a re-sent slot is not queued twice"
        );
        assert_eq!(q.pending(), 1);
    }

    #[test]
    fn cancel_flags_the_running_slot_and_drops_queued_ones() {
        let mut q = Queue::new();
        q.offer("a", job(1, 1, "a"));
        q.offer("a", job(1, 2, "a"));
        q.offer("a", job(2, 0, "a"));
        let (j, flag) = q.start_next().expect("starts");
        assert_eq!((j.job_id, j.slot), (1, 1));
        assert!(q.start_next().is_none(), "one at a time");
        let dropped = q.cancel(&schema::Cancel {
            job_id: 1,
            from_slot: 1,
            ..Default::default()
        });
        assert!(flag.load(Ordering::Relaxed));
        assert_eq!(dropped.len(), 1);
        q.finish();
        let (j, flag) = q.start_next().expect("next job");
        assert_eq!(j.job_id, 2);
        q.cancel(&schema::Cancel {
            job_id: 2,
            from_slot: 1,
            ..Default::default()
        });
        assert!(
            !flag.load(Ordering::Relaxed),
            "slot 0 is below the cancelled range"
        );
    }

    #[test]
    fn a_slot_cancelled_before_it_arrives_is_not_queued() {
        let mut q = Queue::new();
        q.cancel(&schema::Cancel {
            job_id: 3,
            from_slot: 1,
            ..Default::default()
        });
        assert!(!q.offer("a", job(3, 1, "a")), "withdrawn before it came");
        assert!(q.offer("a", job(3, 0, "a")), "below the cancelled range");
        assert!(q.offer("a", job(4, 1, "a")), "another job");
        for id in 10..10 + REMEMBERED_CANCELS as u64 {
            q.cancel(&schema::Cancel {
                job_id: id,
                ..Default::default()
            });
        }
        assert!(q.offer("a", job(3, 2, "a")), "an old cancel is forgotten");
    }
}
