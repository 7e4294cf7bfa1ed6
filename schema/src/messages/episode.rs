//! Messages of the episode loop: goal, scene state and image, VLM query and plan, report, heartbeat.

use flatbuffers::{Allocator, FlatBufferBuilder, WIPOffset};

use crate::fb::vlm_tamp as fb;
use crate::wire::{message_meta, read_str, read_strings, read_tables, strings, tables};
use crate::{DecodeError, Message, Mode, SCHEMA_VERSION};

/// Starts an episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Episode id (the run's name).
    pub episode: String,
    /// The natural-language goal ("make chicken soup").
    pub text: String,
    /// Subgoals (the paper's method) or actions (the baseline).
    pub mode: Mode,
    /// Seed every random choice of the episode flows from.
    pub seed: u64,
    /// N_reprompt.
    pub max_reprompts: u32,
    /// N_TAMP.
    pub max_tamp_attempts: u32,
    /// Render the labelled image for each VLM query.
    pub render: bool,
    /// Wall-clock limit of the one TAMP call in mode `Tamp`, seconds (0: the solver's default).
    pub tamp_time_limit_s: f64,
}

impl Message for Goal {
    message_meta!(Goal, "goal", "goal.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let episode = fbb.create_string(&self.episode);
        let text = fbb.create_string(&self.text);
        fb::Goal::create(
            fbb,
            &fb::GoalArgs {
                version: SCHEMA_VERSION,
                episode: Some(episode),
                text: Some(text),
                mode: self.mode,
                seed: self.seed,
                max_reprompts: self.max_reprompts,
                max_tamp_attempts: self.max_tamp_attempts,
                render: self.render,
                tamp_time_limit_s: self.tamp_time_limit_s,
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        Ok(Goal {
            episode: read_str(r.episode()),
            text: read_str(r.text()),
            mode: r.mode(),
            seed: r.seed(),
            max_reprompts: r.max_reprompts(),
            max_tamp_attempts: r.max_tamp_attempts(),
            render: r.render(),
            tamp_time_limit_s: r.tamp_time_limit_s(),
        })
    }
}

/// Asks the scene for its state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StateRequest {
    /// Echoed in the WorldState and SceneImage that answer.
    pub request_id: u64,
    /// Whether a labelled image is wanted too.
    pub with_image: bool,
    /// Annotation set to draw.
    pub annotation: String,
}

impl Message for StateRequest {
    message_meta!(StateRequest, "state_request", "state_request.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let annotation = fbb.create_string(&self.annotation);
        fb::StateRequest::create(
            fbb,
            &fb::StateRequestArgs {
                version: SCHEMA_VERSION,
                request_id: self.request_id,
                with_image: self.with_image,
                annotation: Some(annotation),
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        Ok(StateRequest {
            request_id: r.request_id(),
            with_image: r.with_image(),
            annotation: read_str(r.annotation()),
        })
    }
}

/// A labelled scene image (PNG).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneImage {
    /// The StateRequest answered.
    pub request_id: u64,
    /// PNG file bytes.
    pub png: Vec<u8>,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Annotation set drawn.
    pub annotation: String,
}

impl Message for SceneImage {
    message_meta!(SceneImage, "scene_image", "scene_image.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let png = fbb.create_vector(&self.png);
        let annotation = fbb.create_string(&self.annotation);
        fb::SceneImage::create(
            fbb,
            &fb::SceneImageArgs {
                version: SCHEMA_VERSION,
                request_id: self.request_id,
                png: Some(png),
                width: self.width,
                height: self.height,
                annotation: Some(annotation),
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        Ok(SceneImage {
            request_id: r.request_id(),
            png: r.png().map(|v| v.bytes().to_vec()).unwrap_or_default(),
            width: r.width(),
            height: r.height(),
            annotation: read_str(r.annotation()),
        })
    }
}

/// Refers to a SceneImage published earlier.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImageRef {
    /// The request id the image answered.
    pub request_id: u64,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// One earlier turn of the VLM conversation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Turn {
    /// "system", "user" or "assistant".
    pub role: String,
    /// The turn's text.
    pub text: String,
}

/// Everything the VLM is told in one planning round.
#[derive(Debug, Clone, PartialEq)]
pub struct VlmQuery {
    /// Echoed in the Plan that answers.
    pub query_id: u64,
    /// The goal text.
    pub goal: String,
    /// Subgoals or actions.
    pub mode: Mode,
    /// The prompt as sent.
    pub prompt: String,
    /// The relation list as text.
    pub relations: String,
    /// The labelled image, if one goes with the query.
    pub image: Option<ImageRef>,
    /// Earlier turns.
    pub history: Vec<Turn>,
    /// The subgoal or action that failed; empty on the first query.
    pub failed: String,
    /// Objects the robot collided with while planning.
    pub collided: Vec<String>,
    /// The structured query (prompter::Query as JSON, without the image).
    pub query_json: String,
}

impl Message for VlmQuery {
    message_meta!(VlmQuery, "vlm_query", "vlm_query.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let goal = fbb.create_string(&self.goal);
        let prompt = fbb.create_string(&self.prompt);
        let relations = fbb.create_string(&self.relations);
        let image = self.image.map(|i| {
            fb::ImageRef::create(
                fbb,
                &fb::ImageRefArgs {
                    request_id: i.request_id,
                    width: i.width,
                    height: i.height,
                },
            )
        });
        let history = tables(fbb, &self.history, |t, fbb| {
            let role = fbb.create_string(&t.role);
            let text = fbb.create_string(&t.text);
            fb::Turn::create(
                fbb,
                &fb::TurnArgs {
                    role: Some(role),
                    text: Some(text),
                },
            )
        });
        let failed = fbb.create_string(&self.failed);
        let collided = strings(fbb, &self.collided);
        let query_json = fbb.create_string(&self.query_json);
        fb::VlmQuery::create(
            fbb,
            &fb::VlmQueryArgs {
                version: SCHEMA_VERSION,
                query_id: self.query_id,
                goal: Some(goal),
                mode: self.mode,
                prompt: Some(prompt),
                relations: Some(relations),
                image,
                history: Some(history),
                failed: Some(failed),
                collided: Some(collided),
                query_json: Some(query_json),
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let history = read_tables(r.history(), |t| {
            Ok::<_, DecodeError>(Turn {
                role: read_str(t.role()),
                text: read_str(t.text()),
            })
        })?;
        Ok(VlmQuery {
            query_id: r.query_id(),
            goal: read_str(r.goal()),
            mode: r.mode(),
            prompt: read_str(r.prompt()),
            relations: read_str(r.relations()),
            image: r.image().map(|i| ImageRef {
                request_id: i.request_id(),
                width: i.width(),
                height: i.height(),
            }),
            history,
            failed: read_str(r.failed()),
            collided: read_strings(r.collided()),
            query_json: read_str(r.query_json()),
        })
    }
}

/// One formal plan entry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanItem {
    /// Predicate (subgoal) or action name.
    pub name: String,
    /// Arguments.
    pub args: Vec<String>,
    /// A negated literal (subgoals only).
    pub negated: bool,
}

/// The prompter's answer to a VlmQuery.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The query answered.
    pub query_id: u64,
    /// Subgoals or actions.
    pub mode: Mode,
    /// The formal plan.
    pub items: Vec<PlanItem>,
    /// The raw VLM answers in order.
    pub answers: Vec<String>,
    /// The VLM calls behind this plan, as the replay backend reads them.
    pub exchanges: Vec<VlmExchange>,
    /// Entries rejected by the checks (and not fixed by the VLM).
    pub rejected: Vec<String>,
    /// "ok", "no-plan" or "error".
    pub status: String,
    /// For "no-plan" the last answer, for "error" the backend's error.
    pub detail: String,
    /// Seconds spent waiting for the VLM on this query.
    pub vlm_s: f64,
}

/// One VLM call: who answered, a digest of the question, the answer.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct VlmExchange {
    /// Which backend answered.
    pub backend: String,
    /// FNV-1a digest of the question.
    pub question_digest: String,
    /// The start of the question.
    pub question_start: String,
    /// The answer.
    pub answer: String,
}

impl Message for Plan {
    message_meta!(Plan, "plan", "plan.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let items = tables(fbb, &self.items, |i, fbb| {
            let name = fbb.create_string(&i.name);
            let args = strings(fbb, &i.args);
            fb::PlanItem::create(
                fbb,
                &fb::PlanItemArgs {
                    name: Some(name),
                    args: Some(args),
                    negated: i.negated,
                },
            )
        });
        let answers = strings(fbb, &self.answers);
        let exchanges = tables(fbb, &self.exchanges, |e, fbb| {
            let backend = fbb.create_string(&e.backend);
            let question_digest = fbb.create_string(&e.question_digest);
            let question_start = fbb.create_string(&e.question_start);
            let answer = fbb.create_string(&e.answer);
            fb::VlmExchange::create(
                fbb,
                &fb::VlmExchangeArgs {
                    backend: Some(backend),
                    question_digest: Some(question_digest),
                    question_start: Some(question_start),
                    answer: Some(answer),
                },
            )
        });
        let rejected = strings(fbb, &self.rejected);
        let status = fbb.create_string(&self.status);
        let detail = fbb.create_string(&self.detail);
        fb::Plan::create(
            fbb,
            &fb::PlanArgs {
                version: SCHEMA_VERSION,
                query_id: self.query_id,
                mode: self.mode,
                items: Some(items),
                answers: Some(answers),
                exchanges: Some(exchanges),
                rejected: Some(rejected),
                status: Some(status),
                detail: Some(detail),
                vlm_s: self.vlm_s,
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        let items = read_tables(r.items(), |i| {
            Ok::<_, DecodeError>(PlanItem {
                name: read_str(i.name()),
                args: read_strings(i.args()),
                negated: i.negated(),
            })
        })?;
        Ok(Plan {
            query_id: r.query_id(),
            mode: r.mode(),
            items,
            answers: read_strings(r.answers()),
            exchanges: read_tables(r.exchanges(), |e| {
                Ok::<_, DecodeError>(VlmExchange {
                    backend: read_str(e.backend()),
                    question_digest: read_str(e.question_digest()),
                    question_start: read_str(e.question_start()),
                    answer: read_str(e.answer()),
                })
            })?,
            rejected: read_strings(r.rejected()),
            status: read_str(r.status()),
            detail: read_str(r.detail()),
            vlm_s: r.vlm_s(),
        })
    }
}

/// The metrics of one episode.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EpisodeReport {
    /// Episode id.
    pub episode: String,
    /// Task success.
    pub success: bool,
    /// Fraction of subgoals achieved, 0..1.
    pub completion: f64,
    /// Subproblems posed.
    pub subproblems: u32,
    /// Subproblems solved.
    pub solved: u32,
    /// Actions executed.
    pub actions: u32,
    /// Actions TAMP inserted.
    pub inserted: u32,
    /// VLM reprompts.
    pub reprompts: u32,
    /// Seconds spent planning.
    pub planning_s: f64,
    /// Seconds spent waiting for the VLM.
    pub vlm_s: f64,
    /// Wall-clock seconds of the episode.
    pub wall_s: f64,
    /// The manager's whole report (every subproblem) as JSON.
    pub report_json: String,
}

impl Message for EpisodeReport {
    message_meta!(EpisodeReport, "episode_report", "episode_report.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let episode = fbb.create_string(&self.episode);
        let report_json = fbb.create_string(&self.report_json);
        fb::EpisodeReport::create(
            fbb,
            &fb::EpisodeReportArgs {
                version: SCHEMA_VERSION,
                episode: Some(episode),
                success: self.success,
                completion: self.completion,
                subproblems: self.subproblems,
                solved: self.solved,
                actions: self.actions,
                inserted: self.inserted,
                reprompts: self.reprompts,
                planning_s: self.planning_s,
                vlm_s: self.vlm_s,
                wall_s: self.wall_s,
                report_json: Some(report_json),
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        Ok(EpisodeReport {
            episode: read_str(r.episode()),
            success: r.success(),
            completion: r.completion(),
            subproblems: r.subproblems(),
            solved: r.solved(),
            actions: r.actions(),
            inserted: r.inserted(),
            reprompts: r.reprompts(),
            planning_s: r.planning_s(),
            vlm_s: r.vlm_s(),
            wall_s: r.wall_s(),
            report_json: read_str(r.report_json()),
        })
    }
}

/// An actor is alive.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heartbeat {
    /// Actor name ("solver-2").
    pub actor: String,
    /// Process id.
    pub pid: u32,
    /// Increases by one per heartbeat.
    pub seq: u64,
    /// `alive` (a periodic beat), `joined`/`left` (liveliness seen by the manager), `started`
    /// (a worker began job `job_id`).
    pub state: String,
    /// The job concerned (0 = none).
    pub job_id: u64,
    /// Its portfolio slot.
    pub slot: u32,
    /// When (ns since the Unix epoch).
    pub unix_ns: u64,
    /// `share-failed`: 1 + the first-round position that failed (split mode).
    pub position: u32,
    /// `share-done`: how many skeletons the first round listed (split mode).
    pub first_round: u32,
}

impl Message for Heartbeat {
    message_meta!(Heartbeat, "heartbeat", "heartbeat.bfbs");

    fn build<'b, A: Allocator + 'b>(
        &self,
        fbb: &mut FlatBufferBuilder<'b, A>,
    ) -> WIPOffset<Self::Root<'b>> {
        let actor = fbb.create_string(&self.actor);
        let state = fbb.create_string(&self.state);
        fb::Heartbeat::create(
            fbb,
            &fb::HeartbeatArgs {
                version: SCHEMA_VERSION,
                actor: Some(actor),
                pid: self.pid,
                seq: self.seq,
                state: Some(state),
                job_id: self.job_id,
                slot: self.slot,
                unix_ns: self.unix_ns,
                position: self.position,
                first_round: self.first_round,
            },
        )
    }

    fn from_root(r: Self::Root<'_>) -> Result<Self, DecodeError> {
        Ok(Heartbeat {
            actor: read_str(r.actor()),
            pid: r.pid(),
            seq: r.seq(),
            state: read_str(r.state()),
            job_id: r.job_id(),
            slot: r.slot(),
            unix_ns: r.unix_ns(),
            position: r.position(),
            first_round: r.first_round(),
        })
    }
}
