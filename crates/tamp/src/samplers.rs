//! What the solver needs from the geometric side: samplers for streams, tests, and a state it can
//! advance along a plan skeleton.

use std::collections::BTreeMap;

use rand_chacha::ChaCha8Rng;

/// An argument of a stream or an action: a discrete object, or a continuous value.
#[derive(Debug, Clone, Copy)]
pub enum Input<'a, V> {
    /// A discrete object, by name.
    Object(&'a str),
    /// A continuous value.
    Value(&'a V),
}

impl<'a, V> Input<'a, V> {
    /// The object name, if this is a discrete object.
    pub fn object(&self) -> Option<&'a str> {
        match self {
            Input::Object(n) => Some(n),
            Input::Value(_) => None,
        }
    }

    /// The value, if this is a continuous value.
    pub fn value(&self) -> Option<&'a V> {
        match self {
            Input::Object(_) => None,
            Input::Value(v) => Some(v),
        }
    }
}

/// Why a sampler produced nothing this time.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StreamFailure {
    /// What went wrong, for the failure report.
    pub reason: String,
    /// Named objects the robot or the object collided with, with counts.
    pub collided: BTreeMap<String, u32>,
    /// The sampler can produce nothing more for these inputs (a finite list ran out).
    pub exhausted: bool,
}

impl StreamFailure {
    /// A failure with a reason and no collisions.
    pub fn new(reason: impl Into<String>) -> Self {
        StreamFailure {
            reason: reason.into(),
            ..Default::default()
        }
    }
}

/// The outcome of a test stream.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TestOutcome {
    /// The certified fact holds.
    pub pass: bool,
    /// When it does not: the named objects in the way.
    pub collided: Vec<String>,
}

/// The geometric side of a domain.
pub trait Samplers {
    /// A continuous value: pose, grasp, configuration, trajectory, joint position.
    type Value: Clone + std::fmt::Debug;
    /// The world as the refinement simulates it along a skeleton.
    type State: Clone;

    /// A digest of everything in `state` a fluent stream may look at (poses, joints, held
    /// objects, the robot): equal digests mean a fluent stream's samples can be reused.
    fn digest(&self, state: &Self::State) -> u64;

    /// The next candidate outputs of `stream` for `inputs` in `state`; `attempt` counts the
    /// calls made for this instance before (0 first), so finite generators can walk a list.
    fn sample(
        &mut self,
        stream: &str,
        inputs: &[Input<'_, Self::Value>],
        state: &Self::State,
        attempt: u32,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<Self::Value>, StreamFailure>;

    /// Whether instances `a` and `b` of the fluent `stream` have the same outputs in `state` up
    /// to a symmetry (the stances that reach a grasp and its half-turn twin): when one ran dry,
    /// the other will too, so the solver gives it only a few calls
    /// ([`Settings::twin_calls`](crate::Settings::twin_calls)). False by default.
    fn interchangeable(
        &self,
        stream: &str,
        a: &[Input<'_, Self::Value>],
        b: &[Input<'_, Self::Value>],
        state: &Self::State,
    ) -> bool {
        let _ = (stream, a, b, state);
        false
    }

    /// Evaluates a test stream (no outputs).
    fn test(
        &mut self,
        stream: &str,
        inputs: &[Input<'_, Self::Value>],
        state: &Self::State,
    ) -> TestOutcome;

    /// `state` with `object` out of the way (a movable object taken out of the world, a joint
    /// at the other end of its range), to confirm that `object` is what failed a sampler:
    /// samplers report everything they touched, much of it not in the way of every candidate.
    /// `None` (the default) when the samplers cannot say; every object named is then believed.
    fn without(&self, state: &Self::State, object: &str) -> Option<Self::State> {
        let _ = (state, object);
        None
    }

    /// Advances `state` by one action whose arguments are all bound.
    fn apply(
        &mut self,
        action: &str,
        args: &[Input<'_, Self::Value>],
        state: &mut Self::State,
    ) -> Result<(), String>;
}
