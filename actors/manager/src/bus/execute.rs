//! Executions: an Execute to the executor and its Executed back, waited for at once or, when
//! executing ahead, settled later (`crate::ahead`).

use std::time::Instant;

use scene_actor::wire::{from_wire, sprinkled_from_wire, sprinkled_to_wire, to_wire};
use solver::convert::plan_from_wire;
use world::WorldState;

use super::BusEngine;
use crate::goal::EpisodeFacts;

impl BusEngine<'_> {
    /// Sends `solution` to the executor; returns the job id its answer will carry.
    pub(super) fn send_execute(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        solution: &schema::Solution,
    ) -> Result<u64, String> {
        self.flush_execute()?;
        let req = execute_request(self.scene, state, facts, solution);
        self.executes.send(&req).map_err(|e| e.to_string())?;
        self.execute_sent = Some(Instant::now());
        Ok(req.job_id)
    }

    /// Sends the Execute that [`Self::start_ahead`] held back, if any.
    pub(super) fn flush_execute(&mut self) -> Result<(), String> {
        if let Some(req) = self.pending_execute.take() {
            self.executes.send(&req).map_err(|e| e.to_string())?;
            self.execute_sent = Some(Instant::now());
        }
        Ok(())
    }

    /// Waits for the executor's answer to job `job_id`: the world and facts after it, or why it
    /// was rejected.
    pub(super) fn wait_executed(
        &mut self,
        job_id: u64,
    ) -> Result<(WorldState, EpisodeFacts), String> {
        let deadline = Instant::now() + self.opts.timeout;
        let done = loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(format!(
                    "the executor did not answer job {job_id} within {:?}",
                    self.opts.timeout
                ));
            }
            if let Some(s) = self
                .executed
                .recv_timeout(left)
                .map_err(|e| e.to_string())?
            {
                let d = s.decode().map_err(|e| e.to_string())?;
                if d.job_id == job_id {
                    break d;
                }
            }
        };
        if let Some(t) = self.execute_sent.take() {
            tracing::debug!(
                "job {job_id}: executed in {:.1} ms",
                1e3 * t.elapsed().as_secs_f64()
            );
        }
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
        let world = from_wire(self.scene, &done.world).map_err(|e| e.to_string())?;
        Ok((world, facts))
    }

    /// Queues `solution` for the executor (sent with the next job, see `pending_execute`) and
    /// predicts, without the executor's dense check, the world and facts it leads to
    /// (`crate::ahead`): the motions applied in order, as the executor applies them after
    /// checking each.
    pub(super) fn start_ahead(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        solution: &schema::Solution,
    ) -> Result<(WorldState, EpisodeFacts), String> {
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
        self.flush_execute()?;
        let req = execute_request(self.scene, state, facts, solution);
        self.ahead = Some((req.job_id, next.clone()));
        self.pending_execute = Some(req);
        Ok((next, next_facts))
    }
}

fn execute_request(
    scene: &world::Scene,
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
