//! The prompter actor over the bus: [`serve`] answers each VlmQuery with a Plan (the process
//! side), [`Client`] is the manager's [`Vlm`] that asks it (the seam `run_episode` takes).
//!
//! A query travels as its structured form (`Query` as JSON in `VlmQuery::query_json`, plus the
//! readable fields for the recording); the labelled image is not copied into it but named by
//! the SceneImage's request id, which the prompter receives from the scene directly.

use std::cell::Cell;
use std::io::Write;
use std::path::Path;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use bus::BusError;
use bus::local::{LocalBus, LocalConfig, LocalPublisher, LocalSubscriber, Waiter};

use crate::backend::VlmError;
use crate::backend::replay::Exchange;
use crate::{Item, ItemError, Mode, PlanAnswer, PromptError, Prompter, Query, Vlm};

/// The schema's mode.
pub fn mode_to_wire(m: Mode) -> schema::Mode {
    match m {
        Mode::Subgoals => schema::Mode::Subgoals,
        Mode::Actions => schema::Mode::Actions,
    }
}

/// A query as the message the prompter actor reads.
pub fn query_to_wire(
    q: &Query,
    query_id: u64,
    image: Option<schema::ImageRef>,
) -> schema::VlmQuery {
    schema::VlmQuery {
        query_id,
        goal: q.goal.clone(),
        mode: mode_to_wire(q.mode),
        prompt: String::new(),
        relations: q.relations.join("\n"),
        image: if q.image_png.is_some() { image } else { None },
        history: q
            .history
            .iter()
            .map(|i| schema::Turn {
                role: "achieved".into(),
                text: i.to_string(),
            })
            .collect(),
        failed: q
            .failed
            .as_ref()
            .map(|f| format!("{}: {}", f.item, f.reason))
            .unwrap_or_default(),
        collided: q.collided.clone(),
        // A Query serialises without fail (plain data, string keys).
        query_json: serde_json::to_string(q).unwrap_or_default(),
    }
}

/// The answer (or why there is none) as a Plan message; `exchanges` are the VLM calls made.
pub fn answer_to_wire(
    query_id: u64,
    mode: Mode,
    answer: &Result<PlanAnswer, PromptError>,
    exchanges: &[Exchange],
    vlm_s: f64,
) -> schema::Plan {
    let mut plan = schema::Plan {
        query_id,
        mode: mode_to_wire(mode),
        items: Vec::new(),
        answers: Vec::new(),
        exchanges: exchanges
            .iter()
            .map(|e| schema::VlmExchange {
                backend: e.backend.clone(),
                question_digest: e.question_digest.clone(),
                question_start: e.question_start.clone(),
                answer: e.answer.clone(),
            })
            .collect(),
        rejected: Vec::new(),
        status: "ok".into(),
        detail: String::new(),
        vlm_s,
    };
    match answer {
        Ok(a) => {
            plan.items = a
                .items
                .iter()
                .map(|i| schema::PlanItem {
                    name: i.name.clone(),
                    args: i.args.clone(),
                    negated: false,
                })
                .collect();
            plan.answers = vec![a.english.clone(), a.formal.clone()];
            plan.rejected = a.rejected.iter().map(ToString::to_string).collect();
        }
        Err(PromptError::NoPlan {
            answer, rejected, ..
        }) => {
            plan.status = "no-plan".into();
            plan.detail = answer.clone();
            plan.rejected = rejected.iter().map(ToString::to_string).collect();
        }
        Err(PromptError::Vlm(e)) => {
            plan.status = "error".into();
            plan.detail = e.to_string();
        }
    }
    plan
}

/// A Plan message as the answer `run_episode` expects.
pub fn answer_from_wire(p: &schema::Plan, mode: Mode) -> Result<PlanAnswer, PromptError> {
    let rejected: Vec<ItemError> = p
        .rejected
        .iter()
        .enumerate()
        .map(|(i, r)| ItemError {
            position: i + 1,
            text: String::new(),
            reason: r.clone(),
        })
        .collect();
    match p.status.as_str() {
        "ok" => Ok(PlanAnswer {
            items: p
                .items
                .iter()
                .map(|i| Item {
                    name: i.name.clone(),
                    args: i.args.clone(),
                })
                .collect(),
            english: p.answers.first().cloned().unwrap_or_default(),
            formal: p.answers.get(1).cloned().unwrap_or_default(),
            rejected,
            corrections: p.exchanges.len().saturating_sub(2),
            vlm_seconds: p.vlm_s,
        }),
        "no-plan" => Err(PromptError::NoPlan {
            what: mode.noun(),
            corrections: p.exchanges.len().saturating_sub(2),
            answer: p.detail.clone(),
            rejected,
        }),
        other => Err(PromptError::Vlm(VlmError::Config(format!(
            "the prompter actor could not answer query {} ({other}): {}",
            p.query_id, p.detail
        )))),
    }
}

/// Answers VlmQueries until `stop`, appending each query's VLM calls to `transcript` (JSON
/// lines, as `--vlm replay:FILE` reads them) as it goes; `ready` is called once subscribed.
pub fn serve(
    prompter: &mut Prompter,
    config: &LocalConfig,
    transcript: Option<&Path>,
    stop: &AtomicBool,
    ready: &mut dyn FnMut(),
) -> Result<(), BusError> {
    let bus = LocalBus::new(config, "prompter")?;
    let queries = bus.subscriber::<schema::VlmQuery>()?;
    let images = bus.subscriber::<schema::SceneImage>()?;
    let plans = bus.publisher::<schema::Plan>()?;
    let waiter = Waiter::new()?;
    let _a = waiter.attach(&queries)?;
    let mut file = match transcript {
        Some(p) => Some(std::fs::File::create(p).map_err(|source| BusError::Io {
            path: p.display().to_string(),
            source,
        })?),
        None => None,
    };
    let mut last_image: Option<schema::SceneImage> = None;
    ready();
    while !stop.load(Ordering::Relaxed) {
        queries.drain_events()?;
        while let Some(sample) = queries.try_recv()? {
            // The scene publishes the image before the state the query is built from.
            while let Some(img) = images.try_recv()? {
                last_image = Some(img.decode()?);
            }
            let wire = sample.decode()?;
            let before = prompter.transcript().len();
            let vlm_before = prompter.vlm_seconds();
            let answer = match serde_json::from_str::<Query>(&wire.query_json) {
                Ok(mut q) => {
                    q.image_png = match (&wire.image, &last_image) {
                        (Some(r), Some(img)) if img.request_id == r.request_id => {
                            Some(img.png.clone())
                        }
                        _ => None,
                    };
                    prompter.query(&q)
                }
                Err(e) => Err(PromptError::Vlm(VlmError::Config(format!(
                    "query {} is not a prompter query: {e}",
                    wire.query_id
                )))),
            };
            let mode = if wire.mode == schema::Mode::Actions {
                Mode::Actions
            } else {
                Mode::Subgoals
            };
            let new = &prompter.transcript()[before..];
            if let Some(f) = file.as_mut() {
                for ex in new {
                    let line = serde_json::to_string(ex).unwrap_or_default();
                    writeln!(f, "{line}").map_err(|source| BusError::Io {
                        path: transcript
                            .map(|p| p.display().to_string())
                            .unwrap_or_default(),
                        source,
                    })?;
                }
            }
            let plan = answer_to_wire(
                wire.query_id,
                mode,
                &answer,
                new,
                prompter.vlm_seconds() - vlm_before,
            );
            plans.send(&plan)?;
        }
        waiter.wait(Duration::from_millis(100), |_| {})?;
    }
    Ok(())
}

/// The manager's side: a [`Vlm`] whose answers come from the prompter actor.
pub struct Client {
    _bus: LocalBus,
    queries: LocalPublisher<schema::VlmQuery>,
    plans: LocalSubscriber<schema::Plan>,
    describe: String,
    stand_in: bool,
    vlm_s: f64,
    next_id: u64,
    timeout: Duration,
    /// The last labelled image the scene sent the manager, set by the manager's engine.
    pub image: Rc<Cell<Option<schema::ImageRef>>>,
    /// Every Plan received, in order.
    pub plans_seen: Vec<schema::Plan>,
}

impl Client {
    /// A client on `config`'s bus; `describe`/`stand_in` name the backend the prompter actor
    /// runs (for the report), `timeout` bounds one query.
    pub fn new(
        config: &LocalConfig,
        describe: String,
        stand_in: bool,
        timeout: Duration,
    ) -> Result<Self, BusError> {
        let bus = LocalBus::new(config, "manager-vlm")?;
        let plans = bus.subscriber::<schema::Plan>()?;
        let queries = bus.publisher::<schema::VlmQuery>()?;
        Ok(Self {
            _bus: bus,
            queries,
            plans,
            describe,
            stand_in,
            vlm_s: 0.0,
            next_id: 0,
            timeout,
            image: Rc::new(Cell::new(None)),
            plans_seen: Vec::new(),
        })
    }

    /// Subscribers of the query topic now (the prompter actor, and the recorder if any).
    pub fn subscribers(&self) -> usize {
        self.queries.subscribers()
    }

    fn ask(&mut self, q: &Query) -> Result<schema::Plan, String> {
        self.next_id += 1;
        let id = self.next_id;
        self.queries
            .send(&query_to_wire(q, id, self.image.get()))
            .map_err(|e| e.to_string())?;
        let deadline = Instant::now() + self.timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(format!(
                    "no answer to query {id} from the prompter actor within {:?}; is it running?",
                    self.timeout
                ));
            }
            if let Some(s) = self.plans.recv_timeout(left).map_err(|e| e.to_string())? {
                let p = s.decode().map_err(|e| e.to_string())?;
                if p.query_id == id {
                    return Ok(p);
                }
            }
        }
    }
}

impl Vlm for Client {
    fn query(&mut self, q: &Query) -> Result<PlanAnswer, PromptError> {
        let plan = self
            .ask(q)
            .map_err(|e| PromptError::Vlm(VlmError::Config(e)))?;
        self.vlm_s += plan.vlm_s;
        let answer = answer_from_wire(&plan, q.mode);
        self.plans_seen.push(plan);
        answer
    }
    fn describe(&self) -> String {
        self.describe.clone()
    }
    fn is_stand_in(&self) -> bool {
        self.stand_in
    }
    fn vlm_seconds(&self) -> f64 {
        self.vlm_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_and_their_absence_round_trip() {
        let ok = Ok(PlanAnswer {
            items: vec![Item::new("On", &["a", "b"]), Item::new("Holding", &["c"])],
            english: "Put a on b.".into(),
            formal: "[On(a, b), Holding(c)]".into(),
            rejected: vec![],
            corrections: 0,
            vlm_seconds: 0.5,
        });
        let wire = answer_to_wire(3, Mode::Subgoals, &ok, &[], 0.5);
        let bytes = schema::Message::encode(&wire);
        let back: schema::Plan = schema::Message::decode(&bytes).expect("decodes");
        let again = answer_from_wire(&back, Mode::Subgoals).expect("a plan");
        assert_eq!(Ok(again), ok.map_err(|_: PromptError| ()));

        let none: Result<PlanAnswer, PromptError> = Err(PromptError::NoPlan {
            what: "subgoals",
            corrections: 2,
            answer: "nonsense".into(),
            rejected: vec![],
        });
        let wire = answer_to_wire(4, Mode::Subgoals, &none, &[], 0.0);
        match answer_from_wire(&wire, Mode::Subgoals) {
            Err(PromptError::NoPlan { answer, .. }) => assert_eq!(answer, "nonsense"),
            other => panic!("expected no plan, got {other:?}"),
        }
        let err: Result<PlanAnswer, PromptError> =
            Err(PromptError::Vlm(VlmError::Config("key missing".into())));
        let wire = answer_to_wire(5, Mode::Subgoals, &err, &[], 0.0);
        let e = answer_from_wire(&wire, Mode::Subgoals).expect_err("an error");
        assert!(e.to_string().contains("key missing"), "{e}");
    }
}
