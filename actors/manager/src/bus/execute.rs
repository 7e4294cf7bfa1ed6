//! Executions: an Execute to the executor and its Executed back, waited for at once or, when
//! executing ahead, settled later (`crate::ahead`).
//!
//! Executing ahead, up to [`crate::ahead::AHEAD_DEPTH`] solutions are unsettled at once, but
//! only the oldest unanswered one is ever at the executor: an Execute goes out once the one
//! before it has passed. The scene actor follows every passed check, so a solution planned
//! from a world whose predecessor was rejected must never reach the executor. The answers are
//! read as they come, also while the manager waits for a solve ([`Executions::poll`]), so the
//! next Execute goes out at once.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

use bus::local::{LocalPublisher, LocalSubscriber};
use scene_actor::wire::{from_wire, sprinkled_from_wire, sprinkled_to_wire, to_wire};
use solver::convert::plan_from_wire;
use world::{Scene, WorldState};

use super::BusEngine;
use crate::goal::EpisodeFacts;

/// The executor's answer: the world and facts after a solution, or why it was rejected.
pub(super) type Answer = Result<(WorldState, EpisodeFacts), String>;

/// One execution started ahead and not settled yet.
struct Ahead {
    job_id: u64,
    /// The world and facts it is predicted to lead to (none for an execution waited for at
    /// once).
    predicted: Option<(WorldState, EpisodeFacts)>,
    /// Its Execute, until it is sent.
    unsent: Option<schema::Execute>,
    /// When it was sent.
    sent: Option<Instant>,
    /// The executor's answer, once read.
    answer: Option<Answer>,
}

/// The manager's side of the executor: its two topics and the executions started ahead.
pub(super) struct Executions<'s> {
    scene: &'s Scene,
    executes: LocalPublisher<schema::Execute>,
    executed: LocalSubscriber<schema::Executed>,
    /// Oldest first. In a cell: answers are read while the Executed topic is attached to the
    /// manager's wait set (which borrows it) during a solve.
    aheads: RefCell<VecDeque<Ahead>>,
}

impl<'s> Executions<'s> {
    /// Wraps the executor's topics.
    pub fn new(
        scene: &'s Scene,
        executes: LocalPublisher<schema::Execute>,
        executed: LocalSubscriber<schema::Executed>,
    ) -> Self {
        Self {
            scene,
            executes,
            executed,
            aheads: RefCell::new(VecDeque::new()),
        }
    }

    /// The Executed topic (to wait on it with the solvers' topics).
    pub fn answers(&self) -> &LocalSubscriber<schema::Executed> {
        &self.executed
    }

    /// Subscribers of the Execute topic.
    pub fn subscribers(&self) -> usize {
        self.executes.subscribers()
    }

    /// Whether an unsettled execution is predicted to lead to `state`.
    pub fn predicts(&self, state: &WorldState) -> bool {
        self.aheads
            .borrow()
            .iter()
            .any(|a| a.predicted.as_ref().is_some_and(|(w, _)| w == state))
    }

    /// Queues an execution ahead; it goes out with [`Self::pump`].
    fn queue(&self, req: schema::Execute, predicted: Option<(WorldState, EpisodeFacts)>) {
        self.aheads.borrow_mut().push_back(Ahead {
            job_id: req.job_id,
            predicted,
            unsent: Some(req),
            sent: None,
            answer: None,
        });
    }

    /// Sends the oldest unanswered execution if it has not gone out and every older one passed
    /// and led where it was predicted to.
    pub fn pump(&self) -> Result<(), String> {
        for a in self.aheads.borrow_mut().iter_mut() {
            match &a.answer {
                Some(Ok(got)) if a.predicted.as_ref() == Some(got) => continue,
                // A rejected one, or one that led elsewhere, stops the rest: they were planned
                // from a world that does not come, and are discarded when it is settled.
                Some(_) => return Ok(()),
                None => {
                    if let Some(req) = a.unsent.take() {
                        self.executes.send(&req).map_err(|e| e.to_string())?;
                        a.sent = Some(Instant::now());
                    }
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    /// Reads the answers that came (never blocks) and sends the next execution when one passed
    /// (while a job is out: the executor's and the recorder's wake-up then do not delay the
    /// workers' receipt of that job).
    pub fn poll(&self) -> Result<(), String> {
        self.read()?;
        self.pump()
    }

    /// Reads the answers that came; never blocks, sends nothing.
    fn read(&self) -> Result<(), String> {
        self.executed.drain_events().map_err(|e| e.to_string())?;
        while let Some(s) = self.executed.try_recv().map_err(|e| e.to_string())? {
            let d = s.decode().map_err(|e| e.to_string())?;
            self.take_answer(&d);
        }
        Ok(())
    }

    /// Whether the oldest execution's answer is in (after reading what came).
    pub fn oldest_answered(&self) -> bool {
        if let Err(e) = self.read() {
            tracing::warn!("reading the executor's answers: {e}");
        }
        self.aheads
            .borrow()
            .front()
            .is_some_and(|a| a.answer.is_some())
    }

    fn take_answer(&self, done: &schema::Executed) {
        let scene = self.scene;
        if let Some(a) = self
            .aheads
            .borrow_mut()
            .iter_mut()
            .find(|a| a.job_id == done.job_id && a.answer.is_none())
        {
            if let Some(t) = a.sent {
                tracing::debug!(
                    "job {}: executed in {:.1} ms",
                    done.job_id,
                    1e3 * t.elapsed().as_secs_f64()
                );
            }
            a.answer = Some(answer_of(scene, done));
        }
    }

    /// Settles the oldest execution ahead: its answer, waited for if it has not come.
    pub fn settle(&self, timeout: Duration) -> Answer {
        let Some(job_id) = self.aheads.borrow().front().map(|a| a.job_id) else {
            return Err("no execution is pending".into());
        };
        self.pump()?;
        let deadline = Instant::now() + timeout;
        while self
            .aheads
            .borrow()
            .front()
            .is_some_and(|a| a.answer.is_none())
        {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(format!(
                    "the executor did not answer job {job_id} within {timeout:?}"
                ));
            }
            if let Some(s) = self
                .executed
                .recv_timeout(left)
                .map_err(|e| e.to_string())?
            {
                let d = s.decode().map_err(|e| e.to_string())?;
                self.take_answer(&d);
            }
        }
        // The next execution goes out with the next job (`pump`), not before it; none goes
        // out after a rejected one: they were planned from a world that does not come.
        let mut aheads = self.aheads.borrow_mut();
        let answer = aheads
            .pop_front()
            .and_then(|a| a.answer)
            .unwrap_or_else(|| Err("no execution is pending".into()));
        if answer.is_err() {
            aheads.clear();
        }
        answer
    }

    /// Drops every unsettled execution (never sent but the oldest, which was settled).
    pub fn discard(&self) {
        self.aheads.borrow_mut().clear();
    }

    /// Sends `req` and waits for its answer (no execution ahead is unsettled then).
    pub fn run(&self, req: schema::Execute, timeout: Duration) -> Answer {
        let job_id = req.job_id;
        self.queue(req, None);
        self.settle(timeout).inspect_err(|_| {
            // The answer's job id was not seen: drop it so a late one is not taken for another's.
            self.aheads.borrow_mut().retain(|a| a.job_id != job_id);
        })
    }
}

/// The world and facts of an Executed, or the first failed step's message.
fn answer_of(scene: &Scene, done: &schema::Executed) -> Answer {
    if !done.ok {
        let why = done
            .steps
            .iter()
            .find(|s| !s.ok)
            .map(|s| s.message.clone())
            .unwrap_or_else(|| "the executor refused the solution".into());
        return Err(why);
    }
    let facts = EpisodeFacts {
        sprinkled: sprinkled_from_wire(&done.sprinkled),
    };
    let world = from_wire(scene, &done.world).map_err(|e| e.to_string())?;
    Ok((world, facts))
}

impl BusEngine<'_> {
    /// Plays `solution` and waits for the executor's answer.
    pub(super) fn execute_now(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        solution: &schema::Solution,
    ) -> Answer {
        let req = execute_request(self.scene, state, facts, solution);
        let timeout = self.opts.timeout;
        self.exec.run(req, timeout)
    }

    /// Queues `solution` for the executor (sent once the next job is out and every older
    /// execution passed) and predicts, without the executor's dense check, the world and facts
    /// it leads to (`crate::ahead`): the motions applied in order, as the executor applies
    /// them after checking each.
    pub(super) fn start_ahead(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        solution: &schema::Solution,
    ) -> Answer {
        let plan = plan_from_wire(solution).map_err(|e| e.to_string())?;
        let mut next = state.clone();
        for step in &plan.steps {
            motion::apply(self.scene, &mut next, &step.sequence)
                .map_err(|e| format!("{}: {e}", step.text()))?;
        }
        let mut next_facts = facts.clone();
        next_facts
            .sprinkled
            .extend(solver::convert::sprinkles(solution));
        let req = execute_request(self.scene, state, facts, solution);
        self.exec
            .queue(req, Some((next.clone(), next_facts.clone())));
        Ok((next, next_facts))
    }
}

fn execute_request(
    scene: &Scene,
    state: &WorldState,
    facts: &EpisodeFacts,
    solution: &schema::Solution,
) -> schema::Execute {
    schema::Execute {
        job_id: solution.job_id,
        solution: solution.clone(),
        world: to_wire(scene, state),
        sprinkled: sprinkled_to_wire(&facts.sprinkled),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bus::local::{LocalBus, LocalConfig, remove_domain};

    const WAIT: Duration = Duration::from_secs(10);

    fn scene() -> Scene {
        let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
        Scene::load(root.join("scenes/chicken-soup.toml")).expect("the scene loads")
    }

    fn execute(job_id: u64, world: &schema::WorldState) -> schema::Execute {
        schema::Execute {
            job_id,
            world: world.clone(),
            ..schema::Execute::default()
        }
    }

    #[test]
    fn one_execution_at_a_time_reaches_the_executor_and_none_after_a_rejected_one() {
        let config = LocalConfig::unique("exq");
        let scene = scene();
        let state = scene.state("obstacles-dual", None).expect("variant");
        let world = to_wire(&scene, &state);
        {
            let manager = LocalBus::new(&config, "manager").expect("bus");
            let executor = LocalBus::new(&config, "executor").expect("bus");
            let requests = executor.subscriber::<schema::Execute>().expect("sub");
            let answers = executor.publisher::<schema::Executed>().expect("pub");
            let exec = Executions::new(
                &scene,
                manager.publisher().expect("pub"),
                manager.subscriber().expect("sub"),
            );
            let sent = || -> Vec<u64> {
                std::iter::from_fn(|| requests.try_recv().expect("receive"))
                    .map(|s| s.decode().expect("decodes").job_id)
                    .collect()
            };
            let answer = |job_id: u64, ok: bool| {
                let steps = vec![schema::StepCheck {
                    action_index: 0,
                    ok,
                    message: if ok {
                        String::new()
                    } else {
                        "hits the wall".into()
                    },
                }];
                answers
                    .send(&schema::Executed {
                        job_id,
                        ok,
                        world: world.clone(),
                        steps,
                        ..schema::Executed::default()
                    })
                    .expect("send");
            };
            for job in 1..=3 {
                exec.queue(
                    execute(job, &world),
                    Some((state.clone(), EpisodeFacts::default())),
                );
            }
            assert!(exec.predicts(&state));
            exec.pump().expect("pump");
            exec.pump().expect("pump");
            assert_eq!(sent(), vec![1], "only the oldest goes out");
            assert!(!exec.oldest_answered());
            answer(1, true);
            let deadline = Instant::now() + WAIT;
            while !exec.oldest_answered() {
                assert!(Instant::now() < deadline, "the answer never came");
                std::thread::sleep(Duration::from_millis(1));
            }
            assert!(sent().is_empty(), "reading an answer sends nothing");
            exec.poll().expect("poll");
            assert_eq!(sent(), vec![2], "the next goes out once the oldest passed");
            answer(2, false);
            let first = exec.settle(WAIT).expect("job 1 passed");
            assert_eq!(first.0, state);
            let second = exec.settle(WAIT).expect_err("job 2 was rejected");
            assert_eq!(second, "hits the wall");
            exec.poll().expect("poll");
            assert!(sent().is_empty(), "nothing after a rejected execution");
            assert!(!exec.predicts(&state), "the later ones are dropped with it");
            assert!(exec.settle(WAIT).is_err(), "nothing is pending");
        }
        remove_domain(&config).expect("clean up");
    }
}
