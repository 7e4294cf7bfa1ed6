//! Messages between manager, solver workers and executor.

use flatbuffers::{Allocator, FlatBufferBuilder, WIPOffset};

use crate::fb::vlm_tamp as fb;
use crate::types::{
    CollisionCount, Sprinkled, Timings, read_collided, read_sprinkled, write_collided,
    write_sprinkled,
};
use crate::wire::{message_meta, read_str, read_strings, read_tables, strings, tables};
use crate::{DecodeError, Message, SCHEMA_VERSION, Solution, WorldState};

/// An action schema with some arguments fixed (action-refinement mode).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ActionPattern {
    /// The action schema.
    pub schema: String,
    /// One per parameter: the required value, or `None` when free.
    pub args: Vec<Option<String>>,
}

/// Limits on one solve attempt.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Budget {
    /// Wall-clock limit in seconds.
    pub timeout_s: f64,
    /// Plan skeletons to try (the paper: up to 12).
    pub max_skeletons: u32,
    /// Stream samples per skeleton.
    pub max_samples: u32,
}

/// One TAMP job.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Subproblem {
    /// Unique per subproblem attempt; echoed by Solution, Failure, Cancel.
    pub job_id: u64,
    /// Attempt number a = 1..N_TAMP.
    pub attempt: u32,
    /// The worker's seed.
    pub seed: u64,
    /// The state to plan from.
    pub world: WorldState,
    /// Planning objects O'.
    pub objects: Vec<String>,
    /// Goal literals as PDDL text.
    pub goals: Vec<String>,
    /// Action-refinement mode: the action to refine; `None` in subgoal mode.
    pub action: Option<String>,
    /// Limits.
    pub budget: Budget,
    /// Portfolio slot: the worker's seed is derived from `seed` and this (slot 0 = `seed`).
    pub slot: u32,
    /// The worker that must solve this slot.
    pub assignee: String,
    /// SprinkledTo facts achieved so far.
    pub sprinkled: Vec<Sprinkled>,
    /// Action mode: the only actions allowed besides base motions; `None` in subgoal mode.
    pub only: Option<Vec<ActionPattern>>,
    /// The VLM item refined, for logs.
    pub item: String,
    /// When the manager published it (ns since the Unix epoch).
    pub sent_unix_ns: u64,
    /// Split mode: the first round of skeletons is shared among this many slots (0, 1: not).
    pub split_slots: u32,
}

impl Message for Subproblem {
    message_meta!(Subproblem, "subproblem", "subproblem.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let world = self.world.build(fbb);
        let objects = strings(fbb, &self.objects);
        let goals = strings(fbb, &self.goals);
        let action = self.action.as_deref().map(|a| fbb.create_string(a));
        let budget = fb::Budget::create(
            fbb,
            &fb::BudgetArgs {
                timeout_s: self.budget.timeout_s,
                max_skeletons: self.budget.max_skeletons,
                max_samples: self.budget.max_samples,
            },
        );
        let assignee = fbb.create_string(&self.assignee);
        let sprinkled = write_sprinkled(fbb, &self.sprinkled);
        let only = self.only.as_ref().map(|only| {
            tables(fbb, only, |p, fbb| {
                let schema = fbb.create_string(&p.schema);
                let values: Vec<String> = p
                    .args
                    .iter()
                    .map(|a| a.clone().unwrap_or_default())
                    .collect();
                let args = strings(fbb, &values);
                let bound: Vec<bool> = p.args.iter().map(Option::is_some).collect();
                let bound = fbb.create_vector(&bound);
                fb::ActionPattern::create(
                    fbb,
                    &fb::ActionPatternArgs {
                        schema: Some(schema),
                        args: Some(args),
                        bound: Some(bound),
                    },
                )
            })
        });
        let item = fbb.create_string(&self.item);
        fb::Subproblem::create(
            fbb,
            &fb::SubproblemArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                attempt: self.attempt,
                seed: self.seed,
                world: Some(world),
                objects: Some(objects),
                goals: Some(goals),
                action,
                budget: Some(budget),
                slot: self.slot,
                assignee: Some(assignee),
                sprinkled: Some(sprinkled),
                only,
                item: Some(item),
                sent_unix_ns: self.sent_unix_ns,
                split_slots: self.split_slots,
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let world = r.world().ok_or(DecodeError::MissingField {
            message: Self::NAME,
            field: "world",
        })?;
        let only = match r.only() {
            None => None,
            Some(v) => Some(
                v.iter()
                    .map(|p| {
                        let args = read_strings(p.args());
                        let bound: Vec<bool> =
                            p.bound().map(|b| b.iter().collect()).unwrap_or_default();
                        if bound.len() != args.len() {
                            return Err(DecodeError::BadShape {
                                message: "vlm_tamp.ActionPattern",
                                what: format!(
                                    "{} args and {} bound flags",
                                    args.len(),
                                    bound.len()
                                ),
                            });
                        }
                        Ok(ActionPattern {
                            schema: read_str(p.schema()),
                            args: args
                                .into_iter()
                                .zip(bound)
                                .map(|(a, b)| b.then_some(a))
                                .collect(),
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
        };
        Ok(Subproblem {
            slot: r.slot(),
            assignee: read_str(r.assignee()),
            sprinkled: read_sprinkled(r.sprinkled()),
            only,
            item: read_str(r.item()),
            sent_unix_ns: r.sent_unix_ns(),
            split_slots: r.split_slots(),
            job_id: r.job_id(),
            attempt: r.attempt(),
            seed: r.seed(),
            world: WorldState::from_root(world)?,
            objects: read_strings(r.objects()),
            goals: read_strings(r.goals()),
            action: r.action().filter(|a| !a.is_empty()).map(str::to_owned),
            budget: r
                .budget()
                .map(|b| Budget {
                    timeout_s: b.timeout_s(),
                    max_skeletons: b.max_skeletons(),
                    max_samples: b.max_samples(),
                })
                .unwrap_or_default(),
        })
    }
}

/// A subproblem a worker could not solve.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Failure {
    /// The Subproblem's job id.
    pub job_id: u64,
    /// Worker that gave up.
    pub worker: String,
    /// Why, as text.
    pub reason: String,
    /// Collided objects O_c with counts.
    pub collided: Vec<CollisionCount>,
    /// Time spent.
    pub timings: Timings,
    /// The portfolio slot that failed.
    pub slot: u32,
    /// Stopped by a Cancel rather than failing.
    pub cancelled: bool,
}

impl Message for Failure {
    message_meta!(Failure, "failure", "failure.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let worker = fbb.create_string(&self.worker);
        let reason = fbb.create_string(&self.reason);
        let collided = write_collided(fbb, &self.collided);
        let timings = self.timings.write(fbb);
        fb::Failure::create(
            fbb,
            &fb::FailureArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                worker: Some(worker),
                reason: Some(reason),
                collided: Some(collided),
                timings: Some(timings),
                slot: self.slot,
                cancelled: self.cancelled,
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let collided = read_collided(r.collided());
        Ok(Failure {
            slot: r.slot(),
            cancelled: r.cancelled(),
            job_id: r.job_id(),
            worker: read_str(r.worker()),
            reason: read_str(r.reason()),
            collided,
            timings: Timings::read(r.timings()),
        })
    }
}

/// Stops work on a job.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cancel {
    /// The job to stop.
    pub job_id: u64,
    /// Why ("solved by solver-1", "episode ended").
    pub reason: String,
    /// Only slots >= this are cancelled (0 = the whole job).
    pub from_slot: u32,
}

impl Message for Cancel {
    message_meta!(Cancel, "cancel", "cancel.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let reason = fbb.create_string(&self.reason);
        fb::Cancel::create(
            fbb,
            &fb::CancelArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                reason: Some(reason),
                from_slot: self.from_slot,
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        Ok(Cancel {
            from_slot: r.from_slot(),
            job_id: r.job_id(),
            reason: read_str(r.reason()),
        })
    }
}

/// Asks the executor to play a solution.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Execute {
    /// The job whose solution this is.
    pub job_id: u64,
    /// What to play.
    pub solution: Solution,
    /// The state to play it from.
    pub world: WorldState,
    /// SprinkledTo facts before it.
    pub sprinkled: Vec<Sprinkled>,
}

impl Message for Execute {
    message_meta!(Execute, "execute", "execute.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let solution = self.solution.build(fbb);
        let world = self.world.build(fbb);
        let sprinkled = write_sprinkled(fbb, &self.sprinkled);
        fb::Execute::create(
            fbb,
            &fb::ExecuteArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                solution: Some(solution),
                world: Some(world),
                sprinkled: Some(sprinkled),
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let solution = r.solution().ok_or(DecodeError::MissingField {
            message: Self::NAME,
            field: "solution",
        })?;
        let world = r.world().ok_or(DecodeError::MissingField {
            message: Self::NAME,
            field: "world",
        })?;
        Ok(Execute {
            job_id: r.job_id(),
            solution: Solution::from_root(solution)?,
            world: WorldState::from_root(world)?,
            sprinkled: read_sprinkled(r.sprinkled()),
        })
    }
}

/// The executor's verdict on one action.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepCheck {
    /// Index into the solution's actions.
    pub action_index: u32,
    /// The step ran without collision and within joint limits.
    pub ok: bool,
    /// What failed; empty when ok.
    pub message: String,
}

/// The result of an Execute.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Executed {
    /// The job executed.
    pub job_id: u64,
    /// Every step passed.
    pub ok: bool,
    /// The state after execution.
    pub world: WorldState,
    /// One check per action.
    pub steps: Vec<StepCheck>,
    /// SprinkledTo facts after it.
    pub sprinkled: Vec<Sprinkled>,
}

impl Message for Executed {
    message_meta!(Executed, "executed", "executed.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let world = self.world.build(fbb);
        let steps = tables(fbb, &self.steps, |s, fbb| {
            let message = fbb.create_string(&s.message);
            fb::StepCheck::create(
                fbb,
                &fb::StepCheckArgs {
                    action_index: s.action_index,
                    ok: s.ok,
                    message: Some(message),
                },
            )
        });
        let sprinkled = write_sprinkled(fbb, &self.sprinkled);
        fb::Executed::create(
            fbb,
            &fb::ExecutedArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                ok: self.ok,
                world: Some(world),
                steps: Some(steps),
                sprinkled: Some(sprinkled),
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let world = r.world().ok_or(DecodeError::MissingField {
            message: Self::NAME,
            field: "world",
        })?;
        let steps = read_tables(r.steps(), |s| {
            Ok::<_, DecodeError>(StepCheck {
                action_index: s.action_index(),
                ok: s.ok(),
                message: read_str(s.message()),
            })
        })?;
        Ok(Executed {
            job_id: r.job_id(),
            ok: r.ok(),
            world: WorldState::from_root(world)?,
            steps,
            sprinkled: read_sprinkled(r.sprinkled()),
        })
    }
}
