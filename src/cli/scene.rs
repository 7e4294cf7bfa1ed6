//! `vlm-tamp scene ...`: list the scenes, show one's objects, relations and labelled image.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use serde_json::json;
use world::relations::{describe, relations};
use world::{JointSemantic, Scene};

/// Scene sub-commands.
#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// List the scenes and their variants.
    List(ListArgs),
    /// Print a scene's planning objects and relations; optionally write its labelled image.
    Show(ShowArgs),
}

/// Arguments of `scene list`.
#[derive(Debug, Args)]
pub struct ListArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Arguments of `scene show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Scene name (looked up in the scenes folder) or path to a scene file.
    scene: String,
    /// Variant (default: the scene's default variant).
    #[arg(long)]
    variant: Option<String>,
    /// Seed for the variant's small random changes (open door angles).
    #[arg(long)]
    seed: Option<u64>,
    /// Another robot than the scene's: a name in the scenes' robots folder (`rummy`) or a
    /// robot description file.
    #[arg(long)]
    robot: Option<String>,
    /// Write the labelled image (two annotated panels) to this PNG file.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Print JSON: {"objects": [...], "relations": [[pred, args...], ...]}.
    #[arg(long)]
    json: bool,
}

/// Runs a scene sub-command.
pub fn run(cmd: SceneCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        SceneCommand::List(args) => list(&args),
        SceneCommand::Show(args) => show(&args),
    }
}

/// The scenes folder: `$VLM_TAMP_SCENES`, else the repository's `scenes/`, else `./scenes`.
pub(crate) fn scenes_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("VLM_TAMP_SCENES") {
        return PathBuf::from(dir);
    }
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    if repo.is_dir() {
        return repo;
    }
    PathBuf::from("scenes")
}

/// Scene files directly in the scenes folder, sorted.
fn scene_files(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).with_context(|| {
        format!(
            "cannot read the scenes folder {} (set VLM_TAMP_SCENES to the folder holding the scene files)",
            dir.display()
        )
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Writes to stdout; a closed pipe (`| head`) ends the output quietly instead of panicking.
fn emit(text: &str) -> anyhow::Result<ExitCode> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
        Err(e) => Err(anyhow::Error::new(e).context("cannot write to stdout")),
    }
}

fn list(args: &ListArgs) -> anyhow::Result<ExitCode> {
    let mut out = String::new();
    let dir = scenes_dir();
    let mut rows = Vec::new();
    for f in scene_files(&dir)? {
        let scene = Scene::load(&f)?;
        rows.push((scene, f));
    }
    if args.json {
        let v: Vec<_> = rows
            .iter()
            .map(|(s, f)| {
                json!({
                    "name": s.name,
                    "path": f,
                    "description": s.description,
                    "robot": s.robot.model.name,
                    "variants": s.variants,
                    "default_variant": s.default_variant,
                })
            })
            .collect();
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        if rows.is_empty() {
            writeln!(out, "no scenes in {}", dir.display())?;
        }
        for (s, _) in &rows {
            writeln!(
                out,
                "{} — {} (robot: {})",
                s.name, s.description, s.robot.model.name
            )?;
            for v in &s.variants {
                let mark = if *v == s.default_variant {
                    " (default)"
                } else {
                    ""
                };
                let arms = s.usable_arms(v)?.join(", ");
                writeln!(out, "  {v}{mark}: arms {arms}")?;
            }
        }
    }
    emit(&out)
}

/// A scene by name (in the scenes folder) or by path.
pub(crate) fn find_scene(name: &str) -> anyhow::Result<PathBuf> {
    let as_path = Path::new(name);
    if as_path.is_file() {
        return Ok(as_path.to_path_buf());
    }
    let dir = scenes_dir();
    let candidate = dir.join(format!("{name}.toml"));
    if candidate.is_file() {
        return Ok(candidate);
    }
    let known: Vec<String> = scene_files(&dir)
        .unwrap_or_default()
        .iter()
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    bail!(
        "no scene `{name}`: not a file, and no {name}.toml in {}; known scenes: {}",
        dir.display(),
        if known.is_empty() {
            "(none)".into()
        } else {
            known.join(", ")
        }
    )
}

/// A robot description by name (in the scenes' `robots/` folder) or by path.
fn find_robot(name: &str) -> anyhow::Result<PathBuf> {
    let as_path = Path::new(name);
    if as_path.is_file() {
        return Ok(as_path.to_path_buf());
    }
    let dir = scenes_dir().join("robots");
    let candidate = dir.join(format!("{name}.toml"));
    if candidate.is_file() {
        return Ok(candidate);
    }
    let known: Vec<String> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
                .collect()
        })
        .unwrap_or_default();
    bail!(
        "no robot `{name}`: not a file, and no {name}.toml in {}; known robots: {}",
        dir.display(),
        if known.is_empty() {
            "(none)".into()
        } else {
            known.join(", ")
        }
    )
}

fn types_of(o: &world::Object) -> Vec<&'static str> {
    let mut t = Vec::new();
    if o.roles.movable {
        t.push("movable");
    }
    if o.roles.surface {
        t.push("surface");
    }
    if o.roles.space {
        t.push("space");
    }
    if o.roles.region {
        t.push("region");
    }
    if let Some(j) = o.joint {
        t.push("joint");
        t.push(match j.kind {
            JointSemantic::Door => "door",
            JointSemantic::Knob => "knob",
            JointSemantic::Faucet => "faucet",
        });
    }
    t
}

fn show(args: &ShowArgs) -> anyhow::Result<ExitCode> {
    let mut out = String::new();
    let path = find_scene(&args.scene)?;
    let robot = args.robot.as_deref().map(find_robot).transpose()?;
    let scene = Scene::load_with_robot(&path, robot.as_deref())?;
    let variant = args
        .variant
        .clone()
        .unwrap_or_else(|| scene.default_variant.clone());
    let st = scene.state(&variant, args.seed)?;
    let rels = relations(&scene, &st);
    if let Some(png) = &args.png {
        let image = world::draw::scene_image(&scene, &st)?;
        world::draw::save_png(&image, png)?;
        if !args.json {
            eprintln!(
                "wrote {} ({}x{})",
                png.display(),
                image.width(),
                image.height()
            );
        }
    }
    if args.json {
        let objects: Vec<_> = scene
            .objects
            .iter()
            .map(|o| json!({ "name": o.name, "types": types_of(o) }))
            .collect();
        let relations: Vec<Vec<String>> = rels.iter().map(|r| r.to_list()).collect();
        let value = json!({
            "scene": scene.name,
            "variant": variant,
            "seed": args.seed,
            "usable_arms": st.usable_arms,
            "objects": objects,
            "relations": relations,
            "description": describe(&scene, &st),
        });
        writeln!(out, "{}", serde_json::to_string_pretty(&value)?)?;
        return emit(&out);
    }
    let seed = args.seed.map_or("none".to_string(), |s| s.to_string());
    writeln!(out, "{} — variant {variant}, seed {seed}", scene.name)?;
    writeln!(
        out,
        "robot: {}, usable arms: {}",
        scene.robot.model.name,
        st.usable_arms.join(", ")
    )?;
    writeln!(out, "planning objects ({}):", scene.objects.len())?;
    for kind in [
        "movable", "surface", "space", "region", "door", "knob", "faucet",
    ] {
        let names: Vec<&str> = scene
            .objects
            .iter()
            .filter(|o| types_of(o).contains(&kind))
            .map(|o| o.name.as_str())
            .collect();
        if !names.is_empty() {
            writeln!(out, "  {kind:8} {}", names.join(", "))?;
        }
    }
    writeln!(out, "relations:")?;
    for line in describe(&scene, &st) {
        writeln!(out, "  {line}")?;
    }
    emit(&out)
}
