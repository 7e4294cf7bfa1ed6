//! The solver's boundary: `tamp::kitchen::KitchenPlan` <-> `schema::Solution`, and the
//! subproblem a worker reads. One module, tested by round trips, so the executor replays
//! exactly the motion the worker planned: every trajectory with its joint names, configuration
//! indices, waypoints, times, held objects and driven joint, and the attach and detach events
//! between trajectories, in order.

use std::collections::{BTreeMap, BTreeSet};

use motion::{Attachment, DrivenJoint, Sequence, Step, Trajectory, TrajectoryKind};
use scene_actor::wire::{pose_from_wire, pose_to_wire};
use schema::{MotionEvent, MotionEventKind};
use tamp::ActionPattern;
use tamp::kitchen::{KitchenPlan, PlanStep};

/// Why a received solution cannot be played.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("solution of job {job}: {what}")]
pub struct ConvertError {
    /// The job id.
    pub job: u64,
    /// What is inconsistent.
    pub what: String,
}

fn kind_name(k: TrajectoryKind) -> &'static str {
    match k {
        TrajectoryKind::Arm => "arm",
        TrajectoryKind::Base => "base",
        TrajectoryKind::BaseArm => "base-arm",
    }
}

fn kind_of(name: &str) -> Option<TrajectoryKind> {
    match name {
        "arm" => Some(TrajectoryKind::Arm),
        "base" => Some(TrajectoryKind::Base),
        "base-arm" => Some(TrajectoryKind::BaseArm),
        _ => None,
    }
}

fn trajectory_to_wire(action_index: u32, t: &Trajectory) -> schema::Trajectory {
    schema::Trajectory {
        action_index,
        joint_names: t.joints.clone(),
        waypoints: t.waypoints.iter().flatten().copied().collect(),
        times: t.times.clone(),
        kind: kind_name(t.kind).to_string(),
        dofs: t.dofs.iter().map(|&d| d as u32).collect(),
        attached: t
            .attached
            .iter()
            .map(|a| schema::Held {
                arm: a.arm.clone(),
                object: a.object.clone(),
                hand_from_object: pose_to_wire(&a.hand_from_object),
                // Riders are part of the world state, not of a trajectory's attachment.
                riders: Vec::new(),
            })
            .collect(),
        driven_object: t
            .driven
            .as_ref()
            .map(|d| d.object.clone())
            .unwrap_or_default(),
        driven_values: t
            .driven
            .as_ref()
            .map(|d| d.values.clone())
            .unwrap_or_default(),
    }
}

fn trajectory_from_wire(job: u64, t: &schema::Trajectory) -> Result<Trajectory, ConvertError> {
    let err = |what: String| ConvertError { job, what };
    let kind =
        kind_of(&t.kind).ok_or_else(|| err(format!("unknown trajectory kind `{}`", t.kind)))?;
    let n = t.joint_names.len();
    if t.dofs.len() != n {
        return Err(err(format!("{} dofs for {n} joints", t.dofs.len())));
    }
    let waypoints: Vec<Vec<f64>> = if n == 0 {
        vec![Vec::new(); t.times.len()]
    } else {
        t.waypoints.chunks(n).map(<[f64]>::to_vec).collect()
    };
    if waypoints.len() != t.times.len() {
        return Err(err(format!(
            "{} waypoint rows for {} times",
            waypoints.len(),
            t.times.len()
        )));
    }
    let driven = if t.driven_object.is_empty() {
        None
    } else {
        Some(DrivenJoint {
            object: t.driven_object.clone(),
            values: t.driven_values.clone(),
        })
    };
    Ok(Trajectory {
        kind,
        joints: t.joint_names.clone(),
        dofs: t.dofs.iter().map(|&d| d as usize).collect(),
        waypoints,
        times: t.times.clone(),
        attached: t
            .attached
            .iter()
            .map(|h| Attachment {
                arm: h.arm.clone(),
                object: h.object.clone(),
                hand_from_object: pose_from_wire(&h.hand_from_object),
            })
            .collect(),
        driven,
    })
}

/// A kitchen plan as the Solution message of `job_id`, found by `worker` in portfolio `slot`.
pub fn plan_to_wire(plan: &KitchenPlan, job_id: u64, worker: &str, slot: u32) -> schema::Solution {
    let mut actions = Vec::with_capacity(plan.steps.len());
    let mut trajectories = Vec::new();
    let mut events = Vec::new();
    for (i, step) in plan.steps.iter().enumerate() {
        let i = i as u32;
        actions.push(schema::GroundedAction {
            name: step.action.clone(),
            args: step.args.clone(),
            values: Vec::new(),
        });
        for s in &step.sequence.steps {
            events.push(match s {
                Step::Move(t) => {
                    trajectories.push(trajectory_to_wire(i, t));
                    MotionEvent {
                        action_index: i,
                        kind: MotionEventKind::Move,
                        trajectory: (trajectories.len() - 1) as u32,
                        ..MotionEvent::default()
                    }
                }
                Step::Attach(a) => MotionEvent {
                    action_index: i,
                    kind: MotionEventKind::Attach,
                    arm: a.arm.clone(),
                    object: a.object.clone(),
                    hand_from_object: pose_to_wire(&a.hand_from_object),
                    ..MotionEvent::default()
                },
                Step::Detach { arm, object } => MotionEvent {
                    action_index: i,
                    kind: MotionEventKind::Detach,
                    arm: arm.clone(),
                    object: object.clone(),
                    ..MotionEvent::default()
                },
            });
        }
    }
    schema::Solution {
        job_id,
        worker: worker.to_string(),
        actions,
        trajectories,
        inserted: 0,
        timings: schema::Timings {
            total_s: plan.stats.wall_s,
            search_s: plan.stats.planning_s,
            ..schema::Timings::default()
        },
        events,
        slot,
        skeletons: plan.stats.skeletons as u32,
        collided: collided_to_wire(&plan.collided),
        share_position: plan.stats.share_position.map_or(0, |p| p as u32 + 1),
    }
}

/// A received Solution as the kitchen plan the executor plays.
pub fn plan_from_wire(s: &schema::Solution) -> Result<KitchenPlan, ConvertError> {
    let err = |what: String| ConvertError {
        job: s.job_id,
        what,
    };
    let mut steps: Vec<PlanStep> = s
        .actions
        .iter()
        .map(|a| PlanStep {
            action: a.name.clone(),
            args: a.args.clone(),
            sequence: Sequence::default(),
        })
        .collect();
    let mut last = 0u32;
    for e in &s.events {
        if e.action_index < last {
            return Err(err("motion events are out of action order".into()));
        }
        last = e.action_index;
        let step = steps
            .get_mut(e.action_index as usize)
            .ok_or_else(|| err(format!("an event names action {}", e.action_index)))?;
        step.sequence.steps.push(match e.kind {
            MotionEventKind::Move => {
                let t = s
                    .trajectories
                    .get(e.trajectory as usize)
                    .ok_or_else(|| err(format!("a move names trajectory {}", e.trajectory)))?;
                Step::Move(trajectory_from_wire(s.job_id, t)?)
            }
            MotionEventKind::Attach => Step::Attach(Attachment {
                arm: e.arm.clone(),
                object: e.object.clone(),
                hand_from_object: pose_from_wire(&e.hand_from_object),
            }),
            MotionEventKind::Detach => Step::Detach {
                arm: e.arm.clone(),
                object: e.object.clone(),
            },
        });
    }
    Ok(KitchenPlan {
        steps,
        collided: collided_from_wire(&s.collided),
        stats: tamp::Stats {
            skeletons: s.skeletons as usize,
            planning_s: s.timings.search_s,
            wall_s: s.timings.total_s,
            share_position: s.share_position.checked_sub(1).map(|p| p as usize),
            ..tamp::Stats::default()
        },
    })
}

/// Collision counts as messages (sorted by object, as the map is).
pub fn collided_to_wire(c: &BTreeMap<String, u32>) -> Vec<schema::CollisionCount> {
    c.iter()
        .map(|(object, &count)| schema::CollisionCount {
            object: object.clone(),
            count,
        })
        .collect()
}

/// Collision counts from messages (repeated objects add up).
pub fn collided_from_wire(c: &[schema::CollisionCount]) -> BTreeMap<String, u32> {
    let mut m = BTreeMap::new();
    for x in c {
        *m.entry(x.object.clone()).or_insert(0) += x.count;
    }
    m
}

/// Action patterns as messages.
pub fn patterns_to_wire(only: &Option<Vec<ActionPattern>>) -> Option<Vec<schema::ActionPattern>> {
    only.as_ref().map(|v| {
        v.iter()
            .map(|p| schema::ActionPattern {
                schema: p.schema.clone(),
                args: p.args.clone(),
            })
            .collect()
    })
}

/// Action patterns from messages.
pub fn patterns_from_wire(only: &Option<Vec<schema::ActionPattern>>) -> Option<Vec<ActionPattern>> {
    only.as_ref().map(|v| {
        v.iter()
            .map(|p| ActionPattern {
                schema: p.schema.clone(),
                args: p.args.clone(),
            })
            .collect()
    })
}

/// The actions of a solution as the manager logs them: `(pick left chicken-leg)`.
pub fn action_texts(s: &schema::Solution) -> Vec<String> {
    s.actions
        .iter()
        .map(|a| format!("({} {})", a.name, a.args.join(" ")))
        .collect()
}

/// SprinkledTo facts a solution adds (its `sprinkle` actions: shaker and region arguments).
pub fn sprinkles(s: &schema::Solution) -> BTreeSet<(String, String)> {
    s.actions
        .iter()
        .filter(|a| a.name == "sprinkle")
        .filter_map(|a| match a.args.as_slice() {
            [_, shaker, region, ..] => Some((shaker.clone(), region.clone())),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::Pose;

    fn traj(kind: TrajectoryKind, n: usize, rows: usize) -> Trajectory {
        Trajectory {
            kind,
            joints: (0..n).map(|j| format!("joint_{j}")).collect(),
            dofs: (0..n).map(|j| 3 + 2 * j).collect(),
            waypoints: (0..rows)
                .map(|r| {
                    (0..n)
                        .map(|j| (r * 10 + j) as f64 * 0.123_456_789)
                        .collect()
                })
                .collect(),
            times: (0..rows).map(|r| r as f64 * 0.25 + 1e-9).collect(),
            attached: vec![],
            driven: None,
        }
    }

    fn plan() -> KitchenPlan {
        let grasp = Pose::from_parts(
            nalgebra::Translation3::new(0.01, 0.02, 0.1),
            nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
        );
        let mut carry = traj(TrajectoryKind::Arm, 8, 5);
        carry.attached.push(Attachment {
            arm: "left".into(),
            object: "chicken-leg".into(),
            hand_from_object: grasp,
        });
        let mut pull = traj(TrajectoryKind::BaseArm, 10, 4);
        pull.driven = Some(DrivenJoint {
            object: "fridge-door".into(),
            values: vec![0.0, 0.3, 0.6, 0.9],
        });
        let mut collided = BTreeMap::new();
        collided.insert("salt-shaker".to_string(), 3);
        KitchenPlan {
            steps: vec![
                PlanStep {
                    action: "move_base".into(),
                    args: vec![],
                    sequence: Sequence {
                        steps: vec![Step::Move(traj(TrajectoryKind::Base, 3, 7))],
                    },
                },
                PlanStep {
                    action: "pick".into(),
                    args: vec!["left".into(), "chicken-leg".into()],
                    sequence: Sequence {
                        steps: vec![
                            Step::Move(traj(TrajectoryKind::Arm, 8, 3)),
                            Step::Attach(Attachment {
                                arm: "left".into(),
                                object: "chicken-leg".into(),
                                hand_from_object: grasp,
                            }),
                            Step::Move(carry),
                        ],
                    },
                },
                PlanStep {
                    action: "place".into(),
                    args: vec!["left".into(), "chicken-leg".into(), "pot-bottom".into()],
                    sequence: Sequence {
                        steps: vec![Step::Detach {
                            arm: "left".into(),
                            object: "chicken-leg".into(),
                        }],
                    },
                },
                PlanStep {
                    action: "pull".into(),
                    args: vec!["right".into(), "fridge-door".into()],
                    sequence: Sequence {
                        steps: vec![Step::Move(pull)],
                    },
                },
                PlanStep {
                    action: "noop".into(),
                    args: vec![],
                    sequence: Sequence::default(),
                },
            ],
            collided,
            stats: tamp::Stats {
                skeletons: 4,
                planning_s: 0.5,
                wall_s: 2.0,
                ..tamp::Stats::default()
            },
        }
    }

    #[test]
    fn a_plan_round_trips_through_the_message_bytes() {
        let p = plan();
        let wire = plan_to_wire(&p, 7, "solver-1", 2);
        let bytes = schema::Message::encode(&wire);
        let back: schema::Solution = schema::Message::decode(&bytes).expect("decodes");
        assert_eq!(back, wire);
        let p2 = plan_from_wire(&back).expect("converts");
        assert_eq!(p2.steps, p.steps);
        assert_eq!(p2.collided, p.collided);
        assert_eq!(p2.stats.skeletons, 4);
        assert_eq!(action_texts(&back)[1], "(pick left chicken-leg)");
    }

    #[test]
    fn inconsistent_solutions_are_refused() {
        let mut wire = plan_to_wire(&plan(), 7, "w", 0);
        wire.events[0].action_index = 99;
        assert!(plan_from_wire(&wire).is_err());
        let mut wire = plan_to_wire(&plan(), 7, "w", 0);
        wire.trajectories[0].kind = "fly".into();
        let e = plan_from_wire(&wire).expect_err("unknown kind");
        assert!(e.to_string().contains("fly"), "{e}");
    }

    #[test]
    fn patterns_and_counts_round_trip() {
        let only = Some(vec![ActionPattern {
            schema: "pick".into(),
            args: vec![None, Some("salt-shaker".into())],
        }]);
        assert_eq!(patterns_from_wire(&patterns_to_wire(&only)), only);
        assert_eq!(patterns_from_wire(&patterns_to_wire(&None)), None);
        let mut c = BTreeMap::new();
        c.insert("pot".to_string(), 2);
        assert_eq!(collided_from_wire(&collided_to_wire(&c)), c);
    }
}
