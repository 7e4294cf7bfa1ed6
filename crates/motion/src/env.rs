//! [`Env`]: one scene in one world state with its compiled collision checker — the
//! `(&Scene, &WorldState)` pair every sampler and planner works on, compiled once.
//!
//! Compiling world's [`CollisionWorld`] costs far more than a query, so a caller that draws
//! many samples in one state (a TAMP stream) builds one `Env` and passes it to each call;
//! after the state changes (an object moved, a door turned, something grasped) it calls
//! [`Env::set_state`], which refreshes only what changed. Cloning an `Env` is cheaper than
//! building one (the carry configurations are solved once, in [`Env::new`]): a solver worker
//! clones its env per subproblem and sets the subproblem's state.

use world::collision::{MovingParts, Scratch};
use world::{CollisionWorld, Scene, WorldState};

use crate::config::{BaseLimits, carry_configuration, holding_carry_configuration};
use crate::failure::{Collided, MotionError};
use crate::rrt::Rrt;

/// A scene, a world state and the collision checker compiled for them.
#[derive(Debug, Clone)]
pub struct Env<'s> {
    /// The static scene.
    pub scene: &'s Scene,
    state: WorldState,
    world: CollisionWorld,
    scratch: Scratch,
    /// Robot configuration buffer the sub-space validity tests write into.
    q: Vec<f64>,
    carry: Vec<Vec<f64>>,
    carry_holding: Vec<Vec<f64>>,
    limits: BaseLimits,
    /// The planner's reusable trees.
    pub(crate) rrt: Rrt,
    /// The parts the last sub-space of [`Env::sub_moving_valid`] moves.
    moving: Option<MovingParts>,
}

impl<'s> Env<'s> {
    /// Compiles the checker for `state`.
    pub fn new(scene: &'s Scene, state: &WorldState) -> Result<Env<'s>, MotionError> {
        if state.scene != scene.name {
            return Err(MotionError::Input(format!(
                "world state is of scene `{}`, not `{}`",
                state.scene, scene.name
            )));
        }
        if state.poses.len() != scene.bodies.len() || state.held.len() != scene.robot.arms.len() {
            return Err(MotionError::Input(format!(
                "world state does not fit scene `{}` ({} poses for {} bodies)",
                scene.name,
                state.poses.len(),
                scene.bodies.len()
            )));
        }
        let world = CollisionWorld::new(scene, state)?;
        let scratch = world.scratch();
        let carry = (0..scene.robot.arms.len())
            .map(|a| carry_configuration(scene, a))
            .collect::<Result<Vec<_>, _>>()?;
        let carry_holding = (0..scene.robot.arms.len())
            .map(|a| holding_carry_configuration(scene, a))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Env {
            scene,
            state: state.clone(),
            world,
            scratch,
            q: state.robot.clone(),
            carry,
            carry_holding,
            limits: BaseLimits::of(scene, state),
            rrt: Rrt::new(),
            moving: None,
        })
    }

    /// The current world state.
    pub fn state(&self) -> &WorldState {
        &self.state
    }

    /// The carry configuration of arm `arm` (values of its joints).
    pub fn carry(&self, arm: usize) -> &[f64] {
        self.carry.get(arm).map_or(&[], |c| c.as_slice())
    }

    /// The carry configuration of arm `arm` while it holds something.
    pub fn carry_holding(&self, arm: usize) -> &[f64] {
        self.carry_holding.get(arm).map_or(&[], |c| c.as_slice())
    }

    /// `q` with the arms as they are between actions in the env's state (what the hands hold
    /// decides between the two carries, see [`crate::config::canonical_arms`]).
    pub fn canonical(&self, q: &[f64]) -> Vec<f64> {
        let mut out = q.to_vec();
        crate::config::canonical_arms(
            self.scene,
            &self.state,
            &self.carry,
            &self.carry_holding,
            &mut out,
        );
        out
    }

    /// Where the base may go.
    pub fn base_limits(&self) -> &BaseLimits {
        &self.limits
    }

    /// Replaces the world state and brings the checker up to date.
    pub fn set_state(&mut self, state: &WorldState) {
        self.state.clone_from(state);
        self.world.sync(self.scene, &self.state);
        self.q.clone_from(&self.state.robot);
    }

    /// Changes the state in place with `f`, then refreshes the checker.
    pub fn update(&mut self, f: impl FnOnce(&Scene, &mut WorldState)) {
        f(self.scene, &mut self.state);
        self.world.sync(self.scene, &self.state);
        self.q.clone_from(&self.state.robot);
    }

    /// Leaves a body out of every check (e.g. the object being grasped, while approaching it).
    pub fn set_ignored(&mut self, body: usize, ignored: bool) {
        self.world.set_ignored(body, ignored);
    }

    /// True when the robot at `q` (with what it holds) touches nothing and not itself.
    #[inline]
    pub fn robot_valid(&mut self, q: &[f64]) -> bool {
        !self.world.robot_or_self_collides(q, &mut self.scratch)
    }

    /// True when the robot at `q` (with what it holds) touches nothing; self-contact not tested.
    #[inline]
    pub fn robot_env_free(&mut self, q: &[f64]) -> bool {
        !self.world.robot_collides(q, &mut self.scratch)
    }

    /// The robot configuration buffer, for sub-space tests: write a few entries, then call
    /// [`Env::buffer_valid`].
    pub fn buffer(&mut self) -> &mut [f64] {
        &mut self.q
    }

    /// [`Env::robot_valid`] at the buffer's configuration.
    #[inline]
    pub fn buffer_valid(&mut self) -> bool {
        !self
            .world
            .robot_or_self_collides(&self.q, &mut self.scratch)
    }

    /// Validity of the configuration whose `dofs` entries are `values` (others from the buffer).
    #[inline]
    pub fn sub_valid(&mut self, dofs: &[usize], values: &[f64]) -> bool {
        for (&d, &v) in dofs.iter().zip(values) {
            self.q[d] = v;
        }
        self.buffer_valid()
    }

    /// [`Env::sub_valid`] testing only the parts that `dofs` move, against everything else:
    /// the same answer when the buffer with `dofs` at some other values was valid (a planner's
    /// start, checked in full), at a fraction of the cost for one arm of a large robot.
    #[inline]
    pub fn sub_moving_valid(&mut self, dofs: &[usize], values: &[f64]) -> bool {
        for (&d, &v) in dofs.iter().zip(values) {
            self.q[d] = v;
        }
        let moving = match &self.moving {
            Some(m) if m.dofs() == dofs => m,
            _ => self
                .moving
                .insert(self.world.moving_parts(self.scene, dofs)),
        };
        !self
            .world
            .moving_collides(&self.q, &mut self.scratch, moving)
    }

    /// Resets the buffer to `q`.
    pub fn set_buffer(&mut self, q: &[f64]) {
        self.q.clear();
        self.q.extend_from_slice(q);
    }

    /// What the robot at `q` hits: movable and articulated planning objects, one count each.
    /// Static furniture and self-contact are not objects the planner can do anything about,
    /// so they do not appear (see [`Env::obstacles`] for everything).
    pub fn collided(&mut self, q: &[f64]) -> Collided {
        let mut c = Collided::new();
        let mut last = String::new();
        for h in self.world.robot_planning_collisions(q, &mut self.scratch) {
            if h.name != last {
                c.add(&h.name);
                last.clone_from(&h.name);
            }
        }
        c
    }

    /// Every name the robot at `q` touches, furniture included, and `self` for self-contact.
    pub fn obstacles(&mut self, q: &[f64]) -> Vec<String> {
        let mut names: Vec<String> = self
            .world
            .robot_collisions(q, &mut self.scratch)
            .into_iter()
            .map(|h| h.name)
            .collect();
        if !self.world.self_collisions(q, &mut self.scratch).is_empty() {
            names.push("self".into());
        }
        names.sort();
        names.dedup();
        names
    }

    /// The checker itself, for queries this type does not wrap.
    pub fn collision_world(&self) -> &CollisionWorld {
        &self.world
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::kitchen;

    #[test]
    fn the_one_pass_validity_test_agrees_with_the_full_collision_lists() {
        use rand::SeedableRng;
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        let space = crate::config::arm_space(&scene, 0);
        let dofs = scene.robot.arms[0].dofs.clone();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut x = vec![0.0; dofs.len()];
        let (mut free, mut blocked) = (0, 0);
        for _ in 0..400 {
            space.sample(&mut rng, &mut x);
            let q = crate::plan::with(&st.robot, &dofs, &x);
            let valid = env.robot_valid(&q);
            assert_eq!(valid, env.obstacles(&q).is_empty(), "{q:?}");
            env.set_buffer(&st.robot);
            assert_eq!(valid, env.sub_valid(&dofs, &x));
            if valid {
                free += 1;
            } else {
                blocked += 1;
            }
        }
        // With the start valid, testing only the arm's parts gives the same answers.
        let start = env.canonical(&st.robot);
        env.set_buffer(&start);
        assert!(env.buffer_valid());
        for _ in 0..400 {
            space.sample(&mut rng, &mut x);
            env.set_buffer(&start);
            let full = env.sub_valid(&dofs, &x);
            env.set_buffer(&start);
            assert_eq!(full, env.sub_moving_valid(&dofs, &x), "{x:?}");
        }
        // Both outcomes occur, so the agreement means something.
        assert!(free > 20 && blocked > 20, "{free} free, {blocked} blocked");
    }

    #[test]
    fn start_is_valid_and_the_closed_fridge_is_named() {
        let scene = kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = Env::new(&scene, &st).expect("env");
        assert!(env.robot_valid(&st.robot), "{:?}", env.obstacles(&st.robot));
        let mut q = st.robot.clone();
        for &d in &scene.robot.arms[0].dofs {
            q[d] = 0.0;
        }
        scene
            .robot
            .set_base(&mut q, 1.45, 4.75, std::f64::consts::PI);
        q[scene.robot.torso_dof] = 0.3;
        assert!(!env.robot_valid(&q));
        assert!(
            env.collided(&q).contains("fridge-door"),
            "{:?}",
            env.obstacles(&q)
        );
    }
}
