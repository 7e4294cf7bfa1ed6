//! The executor actor: an Execute in (a solution and the state to play it from), an Executed
//! out (the state after it, one check per action). Every trajectory is re-checked densely for
//! collisions and joint limits by `tamp::kitchen::execute` (motion's validator), so a solution
//! that went wrong on the wire or in a worker never reaches the world.
//!
//! [`step`] is the logic; [`run`] the process wrapper (iceoryx2 pub/sub).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use bus::local::{LocalBus, LocalConfig};
use scene_actor::wire::{from_wire, sprinkled_from_wire, sprinkled_to_wire, with_relations};
use world::Scene;

/// Plays `req` on the world model.
pub fn step(scene: &Scene, req: &schema::Execute) -> schema::Executed {
    let reject = |message: String| schema::Executed {
        job_id: req.job_id,
        ok: false,
        world: req.world.clone(),
        steps: vec![schema::StepCheck {
            action_index: 0,
            ok: false,
            message,
        }],
        sprinkled: req.sprinkled.clone(),
    };
    let state = match from_wire(scene, &req.world) {
        Ok(s) => s,
        Err(e) => return reject(e.to_string()),
    };
    let plan = match solver::convert::plan_from_wire(&req.solution) {
        Ok(p) => p,
        Err(e) => return reject(e.to_string()),
    };
    match tamp::kitchen::execute(scene, &state, &plan) {
        Ok(next) => {
            let mut sprinkled = sprinkled_from_wire(&req.sprinkled);
            sprinkled.extend(solver::convert::sprinkles(&req.solution));
            schema::Executed {
                job_id: req.job_id,
                ok: true,
                world: with_relations(scene, &next),
                steps: (0..plan.steps.len() as u32)
                    .map(|i| schema::StepCheck {
                        action_index: i,
                        ok: true,
                        message: String::new(),
                    })
                    .collect(),
                sprinkled: sprinkled_to_wire(&sprinkled),
            }
        }
        Err(e) => {
            let failed = e.step.saturating_sub(1) as u32;
            schema::Executed {
                job_id: req.job_id,
                ok: false,
                world: req.world.clone(),
                steps: (0..=failed)
                    .map(|i| schema::StepCheck {
                        action_index: i,
                        ok: i < failed,
                        message: if i == failed {
                            e.to_string()
                        } else {
                            String::new()
                        },
                    })
                    .collect(),
                sprinkled: req.sprinkled.clone(),
            }
        }
    }
}

/// Answers every Execute with an Executed (both pub/sub, so the recorder and the scene see
/// them) until `stop` is set; `ready` is called once the ports exist.
pub fn run(
    scene: &Scene,
    config: &LocalConfig,
    stop: &AtomicBool,
    ready: &mut dyn FnMut(),
) -> Result<(), bus::BusError> {
    let bus = LocalBus::new(config, "executor")?;
    let requests = bus.subscriber::<schema::Execute>()?;
    let executed = bus.publisher::<schema::Executed>()?;
    ready();
    while !stop.load(Ordering::Relaxed) {
        let Some(req) = requests.recv_timeout(Duration::from_millis(200))? else {
            continue;
        };
        let started = std::time::Instant::now();
        let e = req.decode()?;
        let decoded = started.elapsed();
        let out = step(scene, &e);
        let stepped = started.elapsed();
        match executed.send(&out) {
            Err(err @ bus::BusError::NotDelivered { .. }) => tracing::warn!("{err}"),
            other => other?,
        }
        tracing::info!(
            "execute job {}: ok = {} (decode {:.1} ms, check and apply {:.1} ms, send {:.1} ms)",
            e.job_id,
            out.ok,
            1e3 * decoded.as_secs_f64(),
            1e3 * (stepped - decoded).as_secs_f64(),
            1e3 * (started.elapsed() - stepped).as_secs_f64()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene_actor::wire::to_wire;

    fn scene() -> Scene {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
        Scene::load(&path).expect("the chicken-soup scene loads")
    }

    fn request(scene: &Scene) -> schema::Execute {
        let st = scene.state("easy-dual", Some(1)).expect("variant");
        schema::Execute {
            job_id: 5,
            solution: schema::Solution {
                job_id: 5,
                actions: vec![schema::GroundedAction {
                    name: "noop".into(),
                    ..Default::default()
                }],
                ..Default::default()
            },
            world: to_wire(scene, &st),
            sprinkled: vec![schema::Sprinkled {
                shaker: "salt-shaker".into(),
                region: "pot-body".into(),
            }],
        }
    }

    #[test]
    fn a_solution_without_motion_keeps_the_world_and_the_facts() {
        let scene = scene();
        let req = request(&scene);
        let out = step(&scene, &req);
        assert!(out.ok, "{:?}", out.steps);
        assert_eq!(out.job_id, 5);
        assert_eq!(out.steps.len(), 1);
        let mut world = out.world.clone();
        world.relations.clear();
        world.facts.clear();
        assert_eq!(world, req.world, "nothing moved");
        assert!(
            !out.world.facts.is_empty(),
            "the new state carries its relations"
        );
        assert_eq!(out.sprinkled, req.sprinkled);
    }

    #[test]
    fn a_broken_world_or_solution_is_rejected_with_the_reason() {
        let scene = scene();
        let mut req = request(&scene);
        req.world.objects[0].name = "no-such-object".into();
        let out = step(&scene, &req);
        assert!(!out.ok);
        assert!(
            out.steps[0].message.contains("no-such-object"),
            "{:?}",
            out.steps
        );

        let mut req = request(&scene);
        req.solution.events.push(schema::MotionEvent {
            action_index: 9,
            ..Default::default()
        });
        let out = step(&scene, &req);
        assert!(!out.ok);
        assert!(out.steps[0].message.contains("action 9"), "{:?}", out.steps);
        assert_eq!(
            out.world, req.world,
            "a rejected solution leaves the world as it was"
        );
    }
}
