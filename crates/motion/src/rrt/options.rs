//! The settings of a planning call, with the flag a caller raises to stop it early.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Settings of one planning call.
#[derive(Debug, Clone)]
pub struct RrtOptions {
    /// Tree extensions per attempt.
    pub iterations: usize,
    /// Attempts (fresh trees) before giving up.
    pub restarts: usize,
    /// Largest extension, in resolution steps (see [`crate::space::JointSpace::distance`]).
    pub range: f64,
    /// Random shortcut attempts on a found path.
    pub shortcuts: usize,
    /// How many invalid configurations to keep for naming the blockers on failure.
    pub keep_invalid: usize,
    /// Bisection levels of a new tree edge tested when it is added (see
    /// [`crate::space::JointSpace::edge_levels_valid`]); the rest are tested only when the edge lies on a
    /// path the trees found (lazy checking: most tree edges never lie on one). `u32::MAX`
    /// tests every edge in full at once.
    pub eager_levels: u32,
    /// Raised by another thread to stop the call early (a solver worker whose job was
    /// cancelled): looked at every few dozen extensions; the call then fails with
    /// [`super::RrtFailure::cancelled`] set. `None`: never cancelled.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Default for RrtOptions {
    fn default() -> Self {
        RrtOptions {
            iterations: 3000,
            restarts: 2,
            range: 25.0,
            shortcuts: 60,
            keep_invalid: 24,
            eager_levels: 2,
            cancel: None,
        }
    }
}

impl RrtOptions {
    /// True when the cancel flag is raised.
    #[inline]
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// Equal settings; cancel flags are equal when they are the same flag (or both absent).
impl PartialEq for RrtOptions {
    fn eq(&self, o: &RrtOptions) -> bool {
        self.iterations == o.iterations
            && self.restarts == o.restarts
            && self.range == o.range
            && self.shortcuts == o.shortcuts
            && self.keep_invalid == o.keep_invalid
            && self.eager_levels == o.eager_levels
            && match (&self.cancel, &o.cancel) {
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                (None, None) => true,
                _ => false,
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rrt::Rrt;
    use crate::rrt::tests::square;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Across the unit square of the planner's own tests, from the left to the right side.
    fn across(
        opts: &RrtOptions,
        rng: &mut ChaCha8Rng,
        valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Result<(Vec<Vec<f64>>, crate::rrt::RrtStats), crate::rrt::RrtFailure> {
        let mut valid = valid;
        Rrt::new().plan(&square(), &[0.1, 0.5], &[0.9, 0.5], opts, rng, &mut valid)
    }

    #[test]
    fn a_raised_flag_stops_the_search_within_a_few_dozen_extensions() {
        let flag = Arc::new(AtomicBool::new(false));
        let opts = RrtOptions {
            iterations: 100_000,
            restarts: 1,
            cancel: Some(flag.clone()),
            ..RrtOptions::default()
        };
        // A closed wall: without the flag the search would run all its iterations.
        let mut checks = 0;
        let mut closed = |q: &[f64]| {
            checks += 1;
            if checks == 500 {
                flag.store(true, Ordering::Relaxed);
            }
            (q[0] - 0.5).abs() >= 0.05
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let err = across(&opts, &mut rng, &mut closed).expect_err("cancelled");
        assert!(err.cancelled);
        assert!(err.stats.checks >= 500);
        // Raised at check 500: a handful of checks per extension, one look every 32.
        assert!(err.stats.iterations < 500, "{:?}", err.stats);

        // Raised before the call: nothing is checked.
        let err = across(&opts, &mut rng, &mut |_| true).expect_err("cancelled");
        assert!(err.cancelled && err.stats.checks == 0);

        // Lowered again, the same call plans.
        flag.store(false, Ordering::Relaxed);
        let path = across(&opts, &mut rng, &mut |_| true);
        assert!(path.is_ok());
    }

    #[test]
    fn a_cancelled_arm_plan_says_so() {
        let scene = crate::testutil::kitchen();
        let st = scene.state("obstacles-dual", None).expect("state");
        let mut env = crate::Env::new(&scene, &st).expect("env");
        let carry = env.carry(0).to_vec();
        let opts = RrtOptions {
            cancel: Some(Arc::new(AtomicBool::new(true))),
            ..RrtOptions::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let r = crate::plan_arm(&mut env, 0, &carry, &opts, &mut rng);
        assert!(matches!(r, Err(crate::PlanFailure::Cancelled)), "{r:?}");
        assert_eq!(
            crate::PlanFailure::Cancelled.to_string(),
            "motion plan: cancelled"
        );
    }
}
