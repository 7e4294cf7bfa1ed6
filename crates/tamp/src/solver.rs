//! The solve loop: optimistic instantiation, top-k skeletons, refinement, learning.

use std::collections::{BTreeMap, HashSet};
use std::time::Instant;

use pddl::ast::{Domain, StreamFile};
use pddl::{GroundTask, Plan, Task};

use crate::error::TampError;
use crate::learn::{Learned, learn};
use crate::optimistic::{CompiledStream, compile, instantiate};
use crate::problem::{ActionPattern, Problem};
use crate::progress::Progress;
use crate::refine::{Refiner, SkeletonFailure};
use crate::samplers::Samplers;
use crate::share::ShareEvent;
use crate::skeletons::{RoundLimits, next_round};
use crate::{Failure, Settings, Solution, Stats};

/// A solver for one domain and stream file; cheap to reuse across problems.
#[derive(Debug, Clone)]
pub struct Solver {
    domain: Domain,
    streams: Vec<CompiledStream>,
    /// The settings of every solve (seed, budgets).
    pub settings: Settings,
}

impl Solver {
    /// Prepares a solver; checks that every stream has a usable shape.
    pub fn new(
        domain: Domain,
        streams: &StreamFile,
        settings: Settings,
    ) -> Result<Self, TampError> {
        let compiled = compile(streams, &settings.level_free)?;
        Ok(Solver {
            domain,
            streams: compiled,
            settings,
        })
    }

    /// The domain the solver plans in.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// Solves `problem` from the geometric state `initial`.
    ///
    /// `Err` is a problem with the input (unknown objects, a goal that does not parse);
    /// `Ok(Err(failure))` is a planning failure with its reason and the objects in the way.
    pub fn solve<S: Samplers>(
        &self,
        problem: &Problem<S::Value>,
        samplers: &mut S,
        initial: S::State,
    ) -> Result<Result<Solution<S::Value>, Failure>, TampError> {
        let started = Instant::now();
        let deadline = self.settings.time_limit.map(|t| started + t);
        let mut stats = Stats::default();
        let value_names: Vec<String> = problem.values.iter().map(|(n, _)| n.clone()).collect();
        let opt = instantiate(
            &self.streams,
            &problem.objects,
            &value_names,
            &problem.init,
            self.settings.max_level,
            self.settings.max_instances,
        )?;
        stats.instances = opt.instances.len();
        let mut task = Task::new(self.domain.clone());
        for name in &opt.names {
            task.add_object(name, "object");
        }
        for (pred, tuples) in &opt.facts {
            for args in tuples {
                let names: Vec<&str> = args
                    .iter()
                    .map(|&a| opt.names[a as usize].as_str())
                    .collect();
                task.add_fact(pred, &names);
            }
        }
        task.set_goal_str(&problem.goal)?;
        let planning = Instant::now();
        let mut ground = task.ground()?;
        stats.planning_s += planning.elapsed().as_secs_f64();
        if let Some(patterns) = &problem.only_actions {
            restrict(&mut ground, patterns, &self.settings.motion_actions);
        }
        stats.operators = ground.ops.len();
        let fail =
            |reason: String, stats: Stats, collided: BTreeMap<String, u32>, aborted: bool| {
                Ok(Err(Failure {
                    reason,
                    collided,
                    aborted,
                    stats,
                }))
            };
        if ground.goal_unreachable {
            stats.wall_s = started.elapsed().as_secs_f64();
            return fail(
                format!(
                    "the goal {} cannot be reached even when every sampler succeeds: an object, a \
                     placement target or a joint it needs is missing from the planning objects",
                    problem.goal
                ),
                stats,
                BTreeMap::new(),
                false,
            );
        }
        let values: Vec<S::Value> = problem.values.iter().map(|(_, v)| v.clone()).collect();
        let mut refiner = Refiner::new(
            samplers,
            &self.streams,
            &opt,
            &self.domain,
            &self.settings,
            values,
            initial,
            &ground,
            deadline,
        );
        let wildcards: HashSet<String> = problem
            .init
            .iter()
            .filter(|f| f.args.len() == 1)
            .filter(|f| {
                self.settings
                    .blocker_wildcards
                    .iter()
                    .any(|w| w.eq_ignore_ascii_case(&f.pred))
            })
            .map(|f| f.args[0].clone())
            .collect();
        let mut tried: HashSet<Vec<String>> = HashSet::new();
        let mut best: Option<SkeletonFailure> = None;
        let mut no_skeleton_reason = String::new();
        let mut progress = Progress::new(started);
        // How many skeletons failed at each discrete action: when clearing other things out
        // of its way (what the failures taught) does not help it, more skeletons will not.
        let mut stuck: BTreeMap<String, usize> = BTreeMap::new();
        let mut hopeless: Option<String> = None;
        'rounds: while stats.skeletons < self.settings.max_skeletons {
            let remaining = deadline.map(|d| d.saturating_duration_since(Instant::now()));
            if remaining.is_some_and(|r| r.is_zero()) {
                break;
            }
            stats.rounds += 1;
            let planning = Instant::now();
            let round = next_round(
                &ground,
                &tried,
                &RoundLimits {
                    k: self.settings.max_skeletons - stats.skeletons,
                    remaining,
                    exact_expansions: self.settings.skeleton_expansions,
                    greedy_expansions: self.settings.greedy_expansions,
                    cancel: self.settings.cancel.clone(),
                },
            );
            let satisficing = round.satisficing;
            stats.expansions += round.expanded;
            stats.planning_s += planning.elapsed().as_secs_f64();
            let fresh = round.plans;
            // Split mode: the first round is shared with the other workers of the job.
            let share = self.settings.share.as_ref().filter(|_| stats.rounds == 1);
            let first_round = fresh.len();
            if fresh.is_empty() {
                if let Some(sh) = share {
                    sh.report(ShareEvent::Done { first_round });
                }
                no_skeleton_reason = round.why_none;
                break;
            }
            // Skeletons of one length are tried briefly in turn before any gets its full
            // budget (PDDLStream's adaptive idea): among equal-length skeletons that differ in
            // which arm does what, the one whose arm reaches is found without first spending a
            // full budget on the one whose arm barely does. A paused skeleton resumes where it
            // stopped: its samples are cached.
            let plans: Vec<(usize, Plan)> = fresh.into_iter().enumerate().collect();
            let full = self.settings.max_samples_per_skeleton;
            let mut g = 0;
            while g < plans.len() {
                let len = plans[g].1.ops.len();
                let end = plans[g..]
                    .iter()
                    .position(|(_, p)| p.ops.len() != len)
                    .map_or(plans.len(), |e| g + e);
                // Not in a shared round: its failures are reported in position order, and the
                // manager takes the lowest position's solution.
                let probe = if share.is_some() {
                    0
                } else {
                    self.settings.probe_samples
                };
                // Only skeletons with an arm variant in the group are probed: the others are
                // refined in full, in order, as before.
                let signatures: Vec<Vec<String>> = plans[g..end]
                    .iter()
                    .map(|(_, p)| arms_erased(&p.steps(&ground), &wildcards))
                    .collect();
                let mut jobs: Vec<(usize, u64, bool)> = (g..end)
                    .map(|i| {
                        let sig = &signatures[i - g];
                        let variants = signatures.iter().filter(|s| *s == sig).count();
                        let budget = if variants > 1 && probe > 0 && probe < full {
                            probe
                        } else {
                            full
                        };
                        (i, budget, false)
                    })
                    .collect();
                g = end;
                // A paused skeleton resumes right after the group's last probe, before the
                // group's later skeletons get their full budgets: what its failure teaches
                // (a blocker) may spare them.
                let mut resume_at = jobs
                    .iter()
                    .rposition(|&(_, b, _)| b < full)
                    .map_or(jobs.len(), |p| p + 1);
                let mut j = 0;
                while j < jobs.len() {
                    let (i, budget, resumed) = jobs[j];
                    j += 1;
                    let (position, plan) = &plans[i];
                    let position = *position;
                    if !resumed {
                        // Paused skeletons of this group still resume.
                        if stats.skeletons >= self.settings.max_skeletons {
                            continue;
                        }
                        // Another share's: not tried here, so a later round may list it again.
                        if share.is_some_and(|sh| !sh.owns(position)) {
                            continue;
                        }
                    }
                    // Learned constraints may have made a later skeleton of this batch invalid.
                    let Ok(states) = ground.replay(&plan.ops) else {
                        if let Some(sh) = share {
                            sh.report(ShareEvent::Failed { position });
                        }
                        continue;
                    };
                    if !resumed {
                        tried.insert(plan.steps(&ground));
                        stats.skeletons += 1;
                    }
                    let f = match refiner.refine(
                        &ground,
                        &plan.ops,
                        &states,
                        budget,
                        !resumed && budget < full,
                    ) {
                        Ok(steps) => {
                            stats.share_position = share.map(|_| position);
                            stats.refine = refiner.stats;
                            stats.wall_s = started.elapsed().as_secs_f64();
                            return Ok(Ok(Solution {
                                steps,
                                stats,
                                collided: refiner.collided.clone(),
                            }));
                        }
                        Err(f) if f.paused => {
                            tracing::debug!(
                                skeleton = ?plan.steps(&ground),
                                samples = f.samples,
                                "skeleton paused"
                            );
                            let at = resume_at.max(j);
                            jobs.insert(at, (i, full.saturating_sub(f.samples), true));
                            resume_at = at + 1;
                            continue;
                        }
                        Err(f) => f,
                    };
                    if let Some(sh) = share {
                        sh.report(ShareEvent::Failed { position });
                    }
                    tracing::debug!(
                        skeleton = stats.skeletons,
                        steps = ?plan.steps(&ground),
                        step = f.step,
                        stream = %f.stream,
                        reason = %f.reason,
                        collided = ?f.collided,
                        "skeleton failed"
                    );
                    let aborted = f.aborted;
                    progress.tick(|| {
                        format!(
                            "skeleton {} ({} steps{}) failed at step {}; {} samples drawn",
                            stats.skeletons,
                            plan.ops.len(),
                            if satisficing { ", satisficing" } else { "" },
                            f.step + 1,
                            refiner.stats.samples
                        )
                    });
                    if !aborted {
                        match learn(
                            &mut ground,
                            &plan.ops,
                            &states,
                            &f,
                            &self.settings.blocker_fluents,
                            &self.settings.hand_fluents,
                            &self.settings.motion_actions,
                            &wildcards,
                            &mut |names, swaps| {
                                if swaps.is_empty() {
                                    refiner.confirm(&f, names)
                                } else {
                                    refiner.confirm_swapped(&f, swaps, names)
                                }
                            },
                        ) {
                            Learned::Blockers(n) => stats.learned += n,
                            Learned::Disabled => stats.disabled += 1,
                            Learned::Nothing => {}
                        }
                    }
                    let deeper = best.as_ref().is_none_or(|b| f.step >= b.step);
                    let skeleton = plan.steps(&ground);
                    let at = skeleton
                        .get(f.step)
                        .map(|s| discrete(s))
                        .unwrap_or_default();
                    let n = stuck.entry(at.clone()).or_insert(0);
                    if !aborted && !at.is_empty() {
                        *n += 1;
                    }
                    if self.settings.max_stuck > 0 && *n >= self.settings.max_stuck {
                        hopeless = Some(format!(
                            "{at} failed in {n} skeletons, whatever came before it: {}",
                            f.reason
                        ));
                    }
                    if deeper {
                        let mut f = f;
                        if let Some(step) = skeleton.get(f.step) {
                            f.reason = format!("{step}: {}", f.reason);
                        }
                        best = Some(f);
                    }
                    if aborted || hopeless.is_some() {
                        break 'rounds;
                    }
                }
            }
            if let Some(sh) = share {
                sh.report(ShareEvent::Done { first_round });
                if !sh.alone_after {
                    break;
                }
            }
        }
        stats.refine = refiner.stats;
        stats.wall_s = started.elapsed().as_secs_f64();
        let collided = refiner.collided.clone();
        let timed_out = deadline.is_some_and(|d| Instant::now() >= d);
        let aborted = best.as_ref().is_some_and(|b| b.aborted)
            || timed_out
            || self
                .settings
                .cancel
                .as_ref()
                .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
        let reason = match best {
            _ if hopeless.is_some() => format!(
                "gave up after {} skeletons: {}",
                stats.skeletons,
                hopeless.unwrap_or_default()
            ),
            Some(b) => format!(
                "no skeleton of {} could be refined; deepest failure at step {}: {}",
                stats.skeletons,
                b.step + 1,
                b.reason
            ),
            None if stats.skeletons == 0 => format!(
                "no plan skeleton reaches {}: {no_skeleton_reason}",
                problem.goal
            ),
            None => no_skeleton_reason,
        };
        let reason = match self.settings.time_limit {
            Some(t) if timed_out => format!(
                "stopped by the {:.0} s time limit (a safety net: the work budgets were not \
                 spent) after {} skeletons and {} samples; {reason}",
                t.as_secs_f64(),
                stats.skeletons,
                stats.refine.samples
            ),
            _ => reason,
        };
        fail(reason, stats, collided, aborted)
    }
}

/// `(pull right faucet-handle x-faucet-handle #x3 #g1 ...)` without its sampled values:
/// `(pull right faucet-handle x-faucet-handle)`.
fn discrete(step: &str) -> String {
    let inner = step.trim_start_matches('(').trim_end_matches(')');
    let kept: Vec<&str> = inner
        .split_whitespace()
        .filter(|w| !w.starts_with('#'))
        .collect();
    format!("({})", kept.join(" "))
}

/// A skeleton's discrete steps with the wildcard objects (the arms) blanked out: skeletons that
/// differ only in which arm does what have the same.
fn arms_erased(steps: &[String], wildcards: &HashSet<String>) -> Vec<String> {
    steps
        .iter()
        .map(|s| {
            discrete(s)
                .split(' ')
                .map(|w| {
                    let bare = w.trim_start_matches('(').trim_end_matches(')');
                    if wildcards.contains(bare) {
                        w.replace(bare, "*")
                    } else {
                        w.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect()
}

/// Action-refinement mode: only motion actions and operators matching a pattern remain.
fn restrict(ground: &mut GroundTask, patterns: &[ActionPattern], motion: &[String]) {
    for i in 0..ground.ops.len() {
        let op = &ground.ops[i];
        let schema = &ground.schema_names[op.schema as usize];
        if motion.iter().any(|m| m.eq_ignore_ascii_case(schema)) {
            continue;
        }
        let allowed = patterns.iter().any(|p| {
            p.schema.eq_ignore_ascii_case(schema)
                && p.args.iter().enumerate().all(|(k, want)| {
                    want.as_ref().is_none_or(|w| {
                        op.args
                            .get(k)
                            .is_some_and(|&g| ground.objects[g as usize].eq_ignore_ascii_case(w))
                    })
                })
        });
        if !allowed {
            crate::learn::disable(&mut ground.ops[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arm_variants_share_a_signature_and_other_skeletons_do_not() {
        let arms: HashSet<String> = ["left", "right"].map(String::from).into_iter().collect();
        let steps = |s: &[&str]| -> Vec<String> { s.iter().map(|x| x.to_string()).collect() };
        let a = arms_erased(
            &steps(&[
                "(move_base q-now #q1 #t1)",
                "(pick left chicken-leg p0 #g1 #q1 #t2)",
            ]),
            &arms,
        );
        let b = arms_erased(
            &steps(&[
                "(move_base q-now #q7 #t3)",
                "(pick right chicken-leg p0 #g1 #q7 #t4)",
            ]),
            &arms,
        );
        let c = arms_erased(
            &steps(&[
                "(move_base q-now #q7 #t3)",
                "(pick right pot-lid p1 #g2 #q7 #t4)",
            ]),
            &arms,
        );
        assert_eq!(a, b);
        assert_eq!(a[1], "(pick * chicken-leg p0)");
        assert_ne!(a, c);
    }
}
