//! Messages between manager, solver workers and executor.

use flatbuffers::{Allocator, FlatBufferBuilder, WIPOffset};

use crate::fb::vlm_tamp as fb;
use crate::types::Timings;
use crate::wire::{message_meta, read_str, read_strings, read_tables, strings, tables};
use crate::{DecodeError, Message, SCHEMA_VERSION, Solution, WorldState};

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
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let world = r.world().ok_or(DecodeError::MissingField {
            message: Self::NAME,
            field: "world",
        })?;
        Ok(Subproblem {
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

/// How often an object got in the way.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CollisionCount {
    /// Object name.
    pub object: String,
    /// Collisions counted while sampling, IK and motion planning.
    pub count: u32,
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
}

impl Message for Failure {
    message_meta!(Failure, "failure", "failure.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let worker = fbb.create_string(&self.worker);
        let reason = fbb.create_string(&self.reason);
        let collided = tables(fbb, &self.collided, |c, fbb| {
            let object = fbb.create_string(&c.object);
            fb::CollisionCount::create(
                fbb,
                &fb::CollisionCountArgs {
                    object: Some(object),
                    count: c.count,
                },
            )
        });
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
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let collided = read_tables(r.collided(), |c| {
            Ok::<_, DecodeError>(CollisionCount {
                object: read_str(c.object()),
                count: c.count(),
            })
        })?;
        Ok(Failure {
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
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        Ok(Cancel {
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
}

impl Message for Execute {
    message_meta!(Execute, "execute", "execute.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let solution = self.solution.build(fbb);
        fb::Execute::create(
            fbb,
            &fb::ExecuteArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                solution: Some(solution),
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let solution = r.solution().ok_or(DecodeError::MissingField {
            message: Self::NAME,
            field: "solution",
        })?;
        Ok(Execute {
            job_id: r.job_id(),
            solution: Solution::from_root(solution)?,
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
        fb::Executed::create(
            fbb,
            &fb::ExecutedArgs {
                version: SCHEMA_VERSION,
                job_id: self.job_id,
                ok: self.ok,
                world: Some(world),
                steps: Some(steps),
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
        })
    }
}
