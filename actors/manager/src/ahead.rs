//! Executing ahead: the episode goes on to the next item while the executor still checks the
//! last solution, and takes everything back if the check fails.
//!
//! The executor's dense check of a solution (5–20 ms a subgoal in the kitchen) does not change
//! the world it leads to; only whether the world gets there. So an engine that can play a
//! solution without waiting ([`crate::Engine::execute_ahead`]) lets the next subgoal be
//! observed and solved from the predicted world while the check runs in the executor's
//! process. Before anything depends on the check having passed (the next execution, a failure
//! that goes back to the VLM, the end of a plan) the episode settles it: a passed check
//! changes nothing, a failed one restores the [`Checkpoint`] taken before and plays the item's
//! rejection exactly as without executing ahead. The report is therefore the same either way;
//! only the progress events of the speculative stretch are held back until the check passes.
//!
//! Up to [`AHEAD_DEPTH`] solutions may be unconfirmed while the next item is solved: a short
//! solve that ends before the executor has checked the solution before it need not wait for
//! that check. Each has its checkpoint; a rejection restores the oldest rejected one's and
//! drops the later ones, whose items were solved from a world that does not come.

use std::collections::VecDeque;

use prompter::Item;
use world::WorldState;

use crate::episode::Event;
use crate::goal::EpisodeFacts;
use crate::report::{EpisodeReport, SubproblemRecord};

/// How many executions may be unconfirmed at once. Two: the next item's job goes out at once
/// when a short solve ends before the executor has checked the solution before it (the
/// executor then checks both back to back while the next solve runs), instead of waiting for
/// that check as with one.
pub const AHEAD_DEPTH: usize = 2;

/// What the episode was just before an item's solution was sent to execute ahead.
#[derive(Debug, Clone)]
pub(crate) struct Checkpoint {
    /// The world before the solution.
    pub state: WorldState,
    /// The facts before it.
    pub facts: EpisodeFacts,
    /// The report before the item was recorded as solved.
    pub report: EpisodeReport,
    /// The job counter (the next solver seeds derive from it).
    pub job_index: u64,
    /// Items achieved before it.
    pub history: usize,
}

/// A solution whose check has not come back yet.
#[derive(Debug, Clone)]
pub(crate) struct Ahead {
    /// Index of its item in the plan.
    pub k: usize,
    /// The item's solved record (its actions, attempts).
    pub record: SubproblemRecord,
    /// The world and facts it was predicted to lead to.
    pub after: (WorldState, EpisodeFacts),
    /// How to take it back.
    pub before: Checkpoint,
}

/// How an execution ahead ended.
#[derive(Debug)]
pub(crate) enum Settled {
    /// The check passed and the world is the predicted one.
    Confirmed,
    /// The check passed but the executor's world differs from the prediction: the episode
    /// goes on from the executor's.
    Differs(WorldState, EpisodeFacts),
    /// The executor rejected the solution.
    Rejected(String),
}

impl Settled {
    /// Compares what the executor answered with the prediction.
    pub fn of(
        answer: Result<(WorldState, EpisodeFacts), String>,
        predicted: &(WorldState, EpisodeFacts),
    ) -> Settled {
        match answer {
            Ok(got) if got == *predicted => Settled::Confirmed,
            Ok((state, facts)) => Settled::Differs(state, facts),
            Err(why) => Settled::Rejected(why),
        }
    }
}

/// An [`Event`] with its data owned, to be emitted later.
#[derive(Debug, Clone)]
enum HeldEvent {
    Plan {
        query: u32,
        items: Vec<Item>,
    },
    Attempt {
        item: Item,
        attempt: u32,
        objects: Vec<String>,
    },
    Executed {
        item: Item,
        actions: Vec<String>,
        state: WorldState,
    },
    Skipped {
        item: Item,
    },
    Failed {
        item: Item,
        reason: String,
    },
}

impl HeldEvent {
    fn of(e: &Event<'_>) -> Self {
        match *e {
            Event::Plan { query, items } => HeldEvent::Plan {
                query,
                items: items.to_vec(),
            },
            Event::Attempt {
                item,
                attempt,
                objects,
            } => HeldEvent::Attempt {
                item: item.clone(),
                attempt,
                objects: objects.to_vec(),
            },
            Event::Executed {
                item,
                actions,
                state,
            } => HeldEvent::Executed {
                item: item.clone(),
                actions: actions.to_vec(),
                state: state.clone(),
            },
            Event::Skipped { item } => HeldEvent::Skipped { item: item.clone() },
            Event::Failed { item, reason } => HeldEvent::Failed {
                item: item.clone(),
                reason: reason.to_string(),
            },
        }
    }

    fn event(&self) -> Event<'_> {
        match self {
            HeldEvent::Plan { query, items } => Event::Plan {
                query: *query,
                items,
            },
            HeldEvent::Attempt {
                item,
                attempt,
                objects,
            } => Event::Attempt {
                item,
                attempt: *attempt,
                objects,
            },
            HeldEvent::Executed {
                item,
                actions,
                state,
            } => Event::Executed {
                item,
                actions,
                state,
            },
            HeldEvent::Skipped { item } => Event::Skipped { item },
            HeldEvent::Failed { item, reason } => Event::Failed { item, reason },
        }
    }
}

/// The episode's progress events, held back while an execution is unconfirmed: the events of
/// a stretch that may be taken back are shown only once it stands. One held stretch per
/// unconfirmed execution, oldest first: the events that came after execution i started and
/// before execution i + 1 did.
pub(crate) struct Progress<'f> {
    sink: &'f mut dyn FnMut(Event<'_>),
    held: VecDeque<Vec<HeldEvent>>,
}

impl<'f> Progress<'f> {
    /// Passes events on to `sink`.
    pub fn new(sink: &'f mut dyn FnMut(Event<'_>)) -> Self {
        Self {
            sink,
            held: VecDeque::new(),
        }
    }

    /// Shows `e` now, or keeps it while holding.
    pub fn emit(&mut self, e: Event<'_>) {
        match self.held.back_mut() {
            Some(held) => held.push(HeldEvent::of(&e)),
            None => (self.sink)(e),
        }
    }

    /// Starts holding events back (one more execution is unconfirmed from now on).
    pub fn hold(&mut self) {
        self.held.push_back(Vec::new());
    }

    /// The oldest unconfirmed execution stands: shows `first` (its Executed event), then what
    /// was held behind it; the stretches of later executions stay held.
    pub fn release(&mut self, first: Event<'_>) {
        let held = self.held.pop_front().unwrap_or_default();
        (self.sink)(first);
        for h in &held {
            (self.sink)(h.event());
        }
    }

    /// Every unconfirmed stretch was taken back: their events are dropped.
    pub fn discard(&mut self) {
        self.held.clear();
    }
}
