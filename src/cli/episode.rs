//! What `run`, `solve` and `bench` share: loading a scene with its kitchen solver, readying the
//! robot, building the VLM backend, running one episode.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use manager::{EpisodeConfig, EpisodeReport, Event, run_episode};
use prompter::backend::Backend;
use prompter::backend::offline::Offline;
use prompter::backend::openai::{OpenAi, OpenAiConfig};
use prompter::backend::replay::Replay;
use prompter::{Item, Mode, Prompter, Settings};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tamp::kitchen::{Kitchen, default_settings};
use world::{Scene, WorldState};

use crate::engine::InProcess;

/// What the episode asks the VLM for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RunMode {
    /// Subgoals, each refined by full TAMP (the paper's method).
    Subgoals,
    /// Primitive actions, each refined with only base motions added (the paper's baseline).
    Actions,
    /// No VLM: the recipe's whole goal in one TAMP call (pure-TAMP baseline).
    Tamp,
}

/// Where the VLM answers come from.
#[derive(Debug, Clone, Args)]
pub struct VlmArgs {
    /// `offline` (the deterministic stand-in, no network), `openai` (any OpenAI-compatible
    /// endpoint), or `replay:FILE` (the answers of a recorded run).
    #[arg(long, default_value = "offline")]
    pub vlm: String,
    /// Chat-completions endpoint for `--vlm openai` (full URL or its `/v1` base).
    #[arg(long, default_value = "https://api.openai.com/v1/chat/completions")]
    pub vlm_url: String,
    /// Model name for `--vlm openai`.
    #[arg(long, default_value = "gpt-4o-mini")]
    pub vlm_model: String,
    /// Environment variable holding the API key (none needed for a local server).
    #[arg(long, default_value = "OPENAI_API_KEY")]
    pub vlm_key_env: String,
    /// Time limit of one VLM call, seconds.
    #[arg(long, default_value_t = 60.0)]
    pub vlm_timeout: f64,
    /// The recipe file the offline stand-in answers from.
    #[arg(long)]
    pub recipes: Option<PathBuf>,
}

/// A scene loaded with what planning in it needs.
pub struct Setup {
    /// The scene.
    pub scene: Scene,
    /// The variant.
    pub variant: String,
    /// The initial state, arms readied.
    pub state: WorldState,
    /// The kitchen solver.
    pub kitchen: Kitchen,
}

/// Loads a scene (name or path) and its kitchen solver; readies the arms.
pub fn setup(scene: &str, variant: Option<&str>, seed: u64) -> anyhow::Result<Setup> {
    let path = super::scene::find_scene(scene)?;
    let scene = Scene::load(&path)?;
    let variant = variant.unwrap_or(&scene.default_variant).to_string();
    let state = scene.state(&variant, Some(seed))?;
    let state = ready(&scene, state)?;
    let dir = kitchen_dir(&path);
    let kitchen = Kitchen::load(
        &dir.join("domain.pddl"),
        &dir.join("stream.pddl"),
        default_settings(),
    )?;
    Ok(Setup {
        scene,
        variant,
        state,
        kitchen,
    })
}

/// Loads a scene and its kitchen solver only (no initial state, arms not readied): what the
/// actors that get their states in messages need.
pub fn load(scene: &str) -> anyhow::Result<(Scene, Kitchen)> {
    let path = super::scene::find_scene(scene)?;
    let loaded = Scene::load(&path)?;
    let dir = kitchen_dir(&path);
    let kitchen = Kitchen::load(
        &dir.join("domain.pddl"),
        &dir.join("stream.pddl"),
        default_settings(),
    )?;
    Ok((loaded, kitchen))
}

/// The domain folder of a scene: `kitchen/` next to the scene file, else the scenes folder's.
fn kitchen_dir(scene_path: &Path) -> PathBuf {
    let beside = scene_path
        .parent()
        .unwrap_or(Path::new("."))
        .join("kitchen");
    if beside.join("domain.pddl").is_file() {
        return beside;
    }
    super::scene::scenes_dir().join("kitchen")
}

/// Scenes start with the arms tucked; every plan starts from the carry configuration.
pub(crate) fn ready(scene: &Scene, state: WorldState) -> anyhow::Result<WorldState> {
    let mut env = motion::Env::new(scene, &state)?;
    let seq = motion::ready(&mut env, &mut ChaCha8Rng::seed_from_u64(0))
        .context("moving the arms from tucked to their carry configuration")?;
    motion::validate(scene, &state, &seq).context("the arms' first motion failed its check")
}

/// The recipe file: `--recipes`, else `kitchen/recipes.toml` in the scenes folder.
pub fn recipes_path(vlm: &VlmArgs) -> PathBuf {
    vlm.recipes.clone().unwrap_or_else(|| {
        super::scene::scenes_dir()
            .join("kitchen")
            .join("recipes.toml")
    })
}

/// Builds the VLM backend `--vlm` names; `seed` selects the stand-in's plan.
pub fn backend(vlm: &VlmArgs, seed: u64) -> anyhow::Result<Box<dyn Backend>> {
    let b: Box<dyn Backend> = match vlm.vlm.as_str() {
        "offline" => Box::new(Offline::from_file(&recipes_path(vlm), seed)?),
        "openai" => Box::new(OpenAi::new(OpenAiConfig {
            url: vlm.vlm_url.clone(),
            model: vlm.vlm_model.clone(),
            key_env: vlm.vlm_key_env.clone(),
            timeout: Duration::from_secs_f64(vlm.vlm_timeout.max(0.1)),
            ..OpenAiConfig::default()
        })),
        other => match other.strip_prefix("replay:") {
            Some(file) if file.ends_with(".mcap") => {
                Box::new(replay_from_recording(Path::new(file))?)
            }
            Some(file) if !file.is_empty() => Box::new(Replay::from_jsonl(Path::new(file))?),
            _ => bail!("--vlm must be `offline`, `openai` or `replay:FILE`, not `{other}`"),
        },
    };
    Ok(b)
}

/// The VLM calls of a recorded pipeline run (`run.mcap`): every Plan's exchanges, in order.
pub fn replay_from_recording(path: &Path) -> anyhow::Result<Replay> {
    use schema::Message;
    let rec = bus::record::Recording::open(path)?;
    let mut exchanges = Vec::new();
    for m in rec
        .messages
        .iter()
        .filter(|m| m.schema == schema::Plan::NAME)
    {
        let plan = schema::Plan::decode(&m.data)
            .with_context(|| format!("{}: a recorded Plan does not decode", path.display()))?;
        exchanges.extend(
            plan.exchanges
                .into_iter()
                .map(|e| prompter::backend::replay::Exchange {
                    backend: e.backend,
                    question_digest: e.question_digest,
                    question_start: e.question_start,
                    answer: e.answer,
                }),
        );
    }
    if exchanges.is_empty() {
        bail!(
            "{}: the recording holds no VLM answers (no Plan messages); record a run with \
             `vlm-tamp run` (the pipeline records by default)",
            path.display()
        );
    }
    Ok(Replay::new(path.to_path_buf(), exchanges))
}

/// Runs one episode in process.
pub fn episode(
    setup: &Setup,
    config: &EpisodeConfig,
    prompter: &mut Prompter,
    on_event: &mut dyn FnMut(Event<'_>),
) -> anyhow::Result<(EpisodeReport, WorldState)> {
    let scene = &setup.scene;
    let objects = scene_actor::prompt_objects(scene)?;
    let arms = setup.state.usable_arms.clone();
    let surf = |n: &str| scene_actor::is_surface(scene, n);
    let space = |n: &str| scene_actor::is_space(scene, n);
    let mut engine = InProcess {
        scene,
        kitchen: &setup.kitchen,
    };
    Ok(run_episode(
        config,
        &objects,
        &arms,
        &surf,
        &space,
        scene,
        setup.state.clone(),
        prompter,
        &mut engine,
        on_event,
    )?)
}

/// The recipe's whole goal as literals, for the pure-TAMP baseline.
pub fn tamp_goal(vlm: &VlmArgs, goal: &str) -> anyhow::Result<Vec<Item>> {
    let path = recipes_path(vlm);
    let book = prompter::backend::offline::recipes::RecipeBook::load(&path)?;
    let recipe = book
        .find(goal)
        .with_context(|| format!("{} has no recipe for `{goal}`", path.display()))?;
    if recipe.tamp_goal.is_empty() {
        bail!(
            "{}: the recipe for `{goal}` has no tamp_goal (the end state as literals)",
            path.display()
        );
    }
    recipe
        .tamp_goal
        .iter()
        .map(|s| {
            prompter::backend::offline::observe::read_item(s).with_context(|| {
                format!(
                    "{}: tamp_goal entry `{s}` is not `Name(arg, ...)`",
                    path.display()
                )
            })
        })
        .collect()
}

/// A prompter over the backend `--vlm` names.
pub fn prompter(vlm: &VlmArgs, seed: u64) -> anyhow::Result<Prompter> {
    Ok(Prompter::new(backend(vlm, seed)?, Settings::default()))
}

/// The mode as the manager knows it.
pub fn manager_mode(mode: RunMode) -> Mode {
    match mode {
        RunMode::Actions => Mode::Actions,
        RunMode::Subgoals | RunMode::Tamp => Mode::Subgoals,
    }
}
