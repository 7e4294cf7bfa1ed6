//! The worker's step: one subproblem slot in, a Solution or a Failure out.

use std::borrow::Cow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use tamp::Settings;
use tamp::kitchen::Kitchen;
use world::Scene;

use crate::convert::{collided_to_wire, patterns_from_wire, plan_to_wire};
use crate::portfolio::slot_seed;

/// The PDDL goal of a subproblem: its one literal, or their conjunction.
pub fn goal_of(job: &schema::Subproblem) -> String {
    match job.goals.as_slice() {
        [one] => one.clone(),
        many => format!("(and {})", many.join(" ")),
    }
}

/// Applies a Subproblem's budget over the solver's settings; a zero field keeps the setting
/// (the manager's subgoal jobs send none), `max_samples = u32::MAX` lifts the sampler cap
/// (the pure-TAMP baseline's one call).
pub fn apply_budget(settings: &mut Settings, budget: &schema::Budget) {
    if let Ok(limit) = Duration::try_from_secs_f64(budget.timeout_s)
        && !limit.is_zero()
    {
        settings.time_limit = Some(limit);
    }
    match budget.max_samples {
        0 => {}
        u32::MAX => settings.max_samples = u64::MAX,
        n => settings.max_samples = u64::from(n),
    }
    if budget.max_skeletons > 0 {
        settings.max_skeletons = budget.max_skeletons as usize;
    }
}

/// Solves slot `job.slot` of a job with the slot's seed; `cancel` stops it early. A split job
/// (`split_slots` > 1) refines the slot's share of the first round first and reports its
/// progress to `share`.
pub fn solve(
    scene: &Scene,
    kitchen: &Kitchen,
    worker: &str,
    job: &schema::Subproblem,
    cancel: Arc<AtomicBool>,
    share: Option<tamp::ShareSink>,
) -> Result<schema::Solution, schema::Failure> {
    let started = Instant::now();
    let fail = |reason: String, collided, cancelled| schema::Failure {
        job_id: job.job_id,
        worker: worker.to_string(),
        reason,
        collided,
        timings: schema::Timings {
            total_s: started.elapsed().as_secs_f64(),
            ..schema::Timings::default()
        },
        slot: job.slot,
        cancelled,
    };
    let solving = Instant::now();
    let r = solve_plan(scene, kitchen, job, Some(cancel.clone()), share);
    let solve_time = solving.elapsed();
    let cancelled = cancel.load(Ordering::Relaxed);
    match r {
        Ok(Ok(plan)) => {
            let mut s = plan_to_wire(&plan, job.job_id, worker, job.slot);
            s.timings.total_s = started.elapsed().as_secs_f64();
            // Where a worker's step goes besides solving (the pipeline's per-job overhead);
            // reading the job's world is part of the solve (well under a millisecond).
            tracing::info!(
                "{worker}: job {} slot {}: solve {:.1} ms, plan out {:.1} ms",
                job.job_id,
                job.slot,
                1e3 * solve_time.as_secs_f64(),
                1e3 * (s.timings.total_s - solve_time.as_secs_f64())
            );
            Ok(s)
        }
        Ok(Err(f)) => Err(fail(f.reason, collided_to_wire(&f.collided), cancelled)),
        Err(e) => Err(fail(e, Vec::new(), cancelled)),
    }
}

/// The TAMP call of slot `job.slot` of a job, as a worker makes it (the job's world, objects,
/// goal, budget and split, the slot's seed), with the solver's own result; `Err` when the job
/// cannot be posed (a world the scene does not match, a goal the domain rejects).
pub fn solve_plan(
    scene: &Scene,
    kitchen: &Kitchen,
    job: &schema::Subproblem,
    cancel: Option<Arc<AtomicBool>>,
    share: Option<tamp::ShareSink>,
) -> Result<Result<tamp::kitchen::KitchenPlan, tamp::Failure>, String> {
    let state = scene_actor::wire::from_wire(scene, &job.world).map_err(|e| e.to_string())?;
    let sprinkled = scene_actor::wire::sprinkled_from_wire(&job.sprinkled);
    let split = job.split_slots > 1;
    let kitchen = if job.budget == schema::Budget::default() && !split {
        Cow::Borrowed(kitchen)
    } else {
        let mut k = kitchen.clone();
        apply_budget(k.settings_mut(), &job.budget);
        if split {
            k.settings_mut().share = Some(tamp::Share {
                index: job.slot as usize,
                of: job.split_slots as usize,
                sink: share,
                // Slot 0 tries every skeleton after its share; the other slots only their
                // share, so a failure does not wait for them to go through all of them too.
                alone_after: job.slot == 0,
            });
        }
        Cow::Owned(k)
    };
    kitchen
        .solve(
            scene,
            &state,
            &sprinkled,
            &job.objects,
            &goal_of(job),
            patterns_from_wire(&job.only),
            slot_seed(job.seed, job.slot),
            cancel,
        )
        .map_err(|e| e.to_string())
}
