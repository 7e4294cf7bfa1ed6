//! The in-process engine: the scene, solver and executor actors' logic called directly
//! (`vlm-tamp run --in-process`, and the default until the pipeline runs the same code as
//! processes).

use std::io::Cursor;
use std::time::Instant;

use manager::{Engine, EpisodeFacts, Job, JobFailure, Observation, Solved, Target};
use tamp::kitchen::{Kitchen, KitchenPlan, execute};
use world::{Scene, WorldState};

/// The whole episode in one process.
pub struct InProcess<'s> {
    /// The scene.
    pub scene: &'s Scene,
    /// The kitchen solver.
    pub kitchen: &'s Kitchen,
}

/// The labelled image of a state as PNG bytes.
pub fn png(scene: &Scene, state: &WorldState) -> Option<Vec<u8>> {
    let img = world::draw::scene_image(scene, state).ok()?;
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).ok()?;
    Some(out.into_inner())
}

impl Engine for InProcess<'_> {
    type Solution = KitchenPlan;

    fn observe(&mut self, state: &WorldState, render: bool) -> Observation {
        let started = Instant::now();
        let (relations, text) = scene_actor::observe(self.scene, state);
        let image_png = if render { png(self.scene, state) } else { None };
        tracing::debug!(
            "observed (image: {render}) in {:.1} ms",
            1e3 * started.elapsed().as_secs_f64()
        );
        Observation {
            relations,
            text,
            image_png,
        }
    }

    fn check(
        &mut self,
        state: &WorldState,
        facts: &EpisodeFacts,
        target: &Target,
    ) -> Result<(), String> {
        manager::goal::symbolic_check(self.kitchen, self.scene, state, facts, target)
    }

    fn solve(&mut self, job: &Job<'_>) -> Result<Solved<KitchenPlan>, JobFailure> {
        let started = Instant::now();
        let r = self.kitchen.solve(
            self.scene,
            job.state,
            &job.facts.sprinkled,
            job.objects,
            &job.target.goal,
            job.target.only.clone(),
            job.seed,
            None,
        );
        let planning_s = started.elapsed().as_secs_f64();
        tracing::debug!("planned in {:.1} ms", 1e3 * planning_s);
        match r {
            Ok(Ok(plan)) => Ok(Solved {
                actions: plan.steps.iter().map(|s| s.text()).collect(),
                motions: plan.motions(),
                skeletons: plan.stats.skeletons,
                planning_s,
                solution: plan,
            }),
            Ok(Err(f)) => Err(JobFailure {
                reason: f.reason,
                collided: f.collided,
                planning_s,
            }),
            Err(e) => Err(JobFailure {
                reason: e.to_string(),
                collided: Default::default(),
                planning_s,
            }),
        }
    }

    fn execute(
        &mut self,
        state: &WorldState,
        facts: &mut EpisodeFacts,
        plan: &KitchenPlan,
    ) -> Result<WorldState, String> {
        let started = Instant::now();
        let next = execute(self.scene, state, plan).map_err(|e| e.to_string())?;
        tracing::debug!(
            "executed in {:.1} ms",
            1e3 * started.elapsed().as_secs_f64()
        );
        for s in &plan.steps {
            if s.action == "sprinkle"
                && let [_, shaker, region, ..] = s.args.as_slice()
            {
                facts.sprinkled.insert((shaker.clone(), region.clone()));
            }
        }
        Ok(next)
    }
}
