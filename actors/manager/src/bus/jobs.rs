//! Jobs as portfolios over the solver workers: sending, cancelling, reading their answers and
//! beats, following the workers' liveliness.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use bus::BusError;
use bus::local::Waiter;
use bus::remote::Presence;
use solver::portfolio::{Action, Decision, Portfolio};

use super::{BusEngine, Inbound};

/// How a portfolio run ended.
pub(super) enum Run {
    /// The workers' decision.
    Decided(Decision<schema::Solution, schema::Failure>),
    /// The veto's reason; the job was cancelled.
    Vetoed(String),
}

impl BusEngine<'_> {
    /// Sends the portfolio's actions for job `base`.
    fn apply(&self, base: &schema::Subproblem, actions: Vec<Action>) -> Result<(), BusError> {
        for a in actions {
            match a {
                Action::Send { slot, worker } => {
                    let mut job = base.clone();
                    job.slot = slot;
                    job.assignee = worker;
                    job.sent_unix_ns = solver::process::unix_ns();
                    if let Some(r) = &self.remote_jobs {
                        self.rt.block_on(r.jobs.send(&job))?;
                    }
                    tolerate_dead(self.jobs.send(&job))?;
                    tracing::debug!("job {} slot {slot}: sent", base.job_id);
                }
                Action::Cancel { from_slot } => {
                    self.cancel(base.job_id, from_slot, "a lower slot succeeded".into())?
                }
            }
        }
        Ok(())
    }

    /// Cancels slots `from_slot..` of a job on every worker, local and remote.
    fn cancel(&self, job_id: u64, from_slot: u32, reason: String) -> Result<(), BusError> {
        let c = schema::Cancel {
            job_id,
            reason,
            from_slot,
        };
        if let Some(r) = &self.remote_jobs {
            self.rt.block_on(r.cancels.send(&c))?;
        }
        tolerate_dead(self.cancels.send(&c))?;
        self.cancelled_at
            .borrow_mut()
            .insert(job_id, solver::process::unix_ns());
        Ok(())
    }

    /// Runs one job as a portfolio until its decision. `veto` runs once the job is out (the
    /// workers solve meanwhile); its `Err` cancels the job and is returned as `Vetoed`.
    pub(super) fn portfolio(
        &mut self,
        base: &schema::Subproblem,
        veto: &mut dyn FnMut() -> Result<(), String>,
    ) -> Result<Run, String> {
        // Tokens that came and went between jobs.
        while let Ok(p) = self.presence.try_recv() {
            apply_presence(&mut self.workers, p);
        }
        let split = base.split_slots > 1;
        let (mut p, actions) = if self.opts.slots > 1 && !self.opts.hedge.is_zero() {
            Portfolio::start_hedged(self.opts.slots, &self.workers, split)
        } else if split {
            Portfolio::start_split(self.opts.slots, &self.workers)
        } else {
            Portfolio::start(self.opts.slots, &self.workers)
        };
        self.apply(base, actions).map_err(|e| e.to_string())?;
        let sent = Instant::now();
        // The last solution's check starts now that its successor's job is out.
        self.exec.pump()?;
        if let Err(reason) = veto() {
            self.cancel(base.job_id, 0, format!("withdrawn: {reason}"))
                .map_err(|e| e.to_string())?;
            return Ok(Run::Vetoed(reason));
        }
        let mut first_start = None;
        let mut starved_since = p.starved().then(Instant::now);
        let waiter = Waiter::new().map_err(|e| e.to_string())?;
        let _a = waiter.attach(&self.solutions).map_err(|e| e.to_string())?;
        let _b = waiter.attach(&self.failures).map_err(|e| e.to_string())?;
        let _c = waiter.attach(&self.status).map_err(|e| e.to_string())?;
        let _d = waiter
            .attach(self.exec.answers())
            .map_err(|e| e.to_string())?;
        loop {
            let mut actions = Vec::new();
            let e = |e: BusError| e.to_string();
            // Workers over zenoh: their messages go onto the local bus (and so into the
            // recording) and are read from there like a local worker's.
            if let Some(r) = &self.remote_jobs {
                while let Ok(m) = r.inbox.try_recv() {
                    tolerate_dead(match m {
                        Inbound::Solution(s) => r.mirror_solutions.send(&s),
                        Inbound::Failure(f) => r.mirror_failures.send(&f),
                        Inbound::Status(b) => r.mirror_status.send(&b),
                    })
                    .map_err(e)?;
                }
            }
            // The executor's answers, so the next execution ahead goes out at once.
            self.exec.poll()?;
            self.status.drain_events().map_err(e)?;
            while let Some(b) = self.status.try_recv().map_err(e)? {
                let b = b.view().map_err(e)?;
                // A cancelled slot's beat may come while a later job runs: it carries its
                // own time, so the latency does not include when the manager reads it.
                if b.state() == Some("cancelled")
                    && let Some(t) = self.cancelled_at.borrow().get(&b.job_id())
                {
                    self.cancel_s
                        .push(b.unix_ns().saturating_sub(*t) as f64 * 1e-9);
                }
                if b.job_id() != base.job_id {
                    continue;
                }
                match b.state().unwrap_or_default() {
                    "share-failed" if b.position() > 0 => {
                        actions.extend(p.share_failed(b.slot(), b.position() as usize - 1));
                    }
                    "share-done" => actions.extend(p.share_done(b.slot())),
                    _ if first_start.is_none() => {
                        first_start = Some(sent.elapsed().as_secs_f64());
                    }
                    _ => {}
                }
            }
            self.solutions.drain_events().map_err(e)?;
            while let Some(s) = self.solutions.try_recv().map_err(e)? {
                let s = s.decode().map_err(e)?;
                if s.job_id == base.job_id {
                    let at = s.share_position.checked_sub(1).map(|p| p as usize);
                    actions.extend(p.solved_at(s.slot, at, s));
                }
            }
            self.failures.drain_events().map_err(e)?;
            while let Some(f) = self.failures.try_recv().map_err(e)? {
                let f = f.decode().map_err(e)?;
                if f.job_id == base.job_id {
                    actions.extend(p.failed(f.slot, f));
                }
            }
            while let Ok(pr) = self.presence.try_recv() {
                match apply_presence(&mut self.workers, pr) {
                    Some(Presence::Joined(w)) => actions.extend(p.worker_joined(&w)),
                    Some(Presence::Left(w)) => actions.extend(p.worker_left(&w)),
                    None => {}
                }
            }
            if p.has_held() && (p.release_due() || sent.elapsed() >= self.opts.hedge) {
                actions.extend(p.release());
            }
            self.apply(base, actions).map_err(|e| e.to_string())?;
            // Decide on what was just read, before waiting again: checked at the top of the
            // loop instead, every decision waited one more tick (20 ms a job with a 20 ms tick).
            if let Some(d) = p.decision() {
                if let Some(t) = first_start {
                    self.dispatch_s.push(t);
                }
                return Ok(Run::Decided(d));
            }
            if p.starved() {
                let since = *starved_since.get_or_insert_with(Instant::now);
                if since.elapsed() > self.opts.no_worker_timeout {
                    return Err(format!(
                        "no solver worker alive for {:?}: check the workers' output",
                        self.opts.no_worker_timeout
                    ));
                }
            } else {
                starved_since = None;
            }
            // Presence and zenoh traffic come through channels, not the wait set: the tick
            // bounds how late they are seen (a remote worker's Solution: short). Local messages
            // wake the wait set at once.
            let mut wait = Duration::from_millis(if self.remote_jobs.is_some() { 2 } else { 20 });
            if p.has_held() {
                wait = wait.min(self.opts.hedge.saturating_sub(sent.elapsed()));
            }
            waiter.wait(wait, |_| {}).map_err(|e| e.to_string())?;
        }
    }
}

/// Keeps the set of live workers (actors named `solver*`) up to date; returns worker events.
pub(super) fn apply_presence(workers: &mut BTreeSet<String>, p: Presence) -> Option<Presence> {
    match &p {
        Presence::Joined(w) if w.starts_with("solver") => {
            tracing::info!("worker {w} joined");
            workers.insert(w.clone());
        }
        Presence::Left(w) if w.starts_with("solver") => {
            tracing::warn!("worker {w} left");
            workers.remove(w);
        }
        _ => return None,
    }
    Some(p)
}

pub(super) fn tolerate_dead(r: Result<(), BusError>) -> Result<(), BusError> {
    scene_actor::process::tolerate_dead(r)
}
