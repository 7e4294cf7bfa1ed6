//! The runner, summary and figure on synthetic reports (the real episodes are run by
//! `vlm-tamp bench paper`).

use experiment::{Study, figure, markdown, run_trials, summarise};
use manager::{EpisodeConfig, EpisodeReport};
use prompter::backend::offline::Offline;
use prompter::backend::offline::recipes::RecipeBook;
use prompter::{Mode, Prompter, Settings};

fn report(success: bool, completion: f64, mode: Mode) -> EpisodeReport {
    let book = RecipeBook::parse(
        "[stand-in]\nput_down_surface = \"t\"\n[stand-in.rates]\n[stand-in.format.first]\nnumbered = 1\n[stand-in.format.reprompt]\nnumbered = 1\n",
        std::path::Path::new("r.toml"),
    )
    .expect("minimal recipe file");
    let p = Prompter::new(Box::new(Offline::new(book, 0)), Settings::default());
    let cfg = EpisodeConfig {
        goal: "g".into(),
        mode,
        max_reprompts: 0,
        n_tamp: 3,
        seed: 0,
        render: false,
    };
    let mut r = EpisodeReport::new(&cfg, &p);
    r.success = success;
    r.completion = completion;
    r.subproblems = 10;
    r.solved = (completion * 10.0) as usize;
    r.actions = 30;
    r.inserted = 4;
    r
}

#[test]
fn trials_run_in_parallel_and_summarise_per_cell() {
    let study = Study::paper(4, false);
    let trials = study.trials();
    let results = run_trials(
        &trials,
        2,
        |t| {
            if t.cell.variant == "easy-single" && t.index == 3 {
                return Err("engine error".into());
            }
            let mode = t.cell.method.mode.unwrap_or(Mode::Subgoals);
            Ok(report(
                mode == Mode::Subgoals,
                if mode == Mode::Subgoals { 1.0 } else { 0.3 },
                mode,
            ))
        },
        |_, _| {},
    );
    assert_eq!(results.len(), trials.len());
    let s = summarise(&study, &results);
    assert_eq!(s.len(), 24);
    let first = &s[0];
    assert_eq!(first.cell.variant, "easy-single");
    assert_eq!(first.trials, 3);
    assert_eq!(first.errors.len(), 1);
    let sub = s
        .iter()
        .find(|c| c.cell.variant == "obstacles-dual" && c.cell.method.mode == Some(Mode::Subgoals))
        .expect("cell");
    assert_eq!(sub.success, 1.0);
    let act = s
        .iter()
        .find(|c| c.cell.variant == "obstacles-dual" && c.cell.method.mode == Some(Mode::Actions))
        .expect("cell");
    assert_eq!(act.success, 0.0);
    assert!((act.completion.mean - 0.3).abs() < 1e-9);
    let md = markdown(&s, "stand-in note");
    assert!(
        md.contains("| obstacles-dual | subgoals r=0 | 4 | 100 % |"),
        "{md}"
    );
    assert!(md.contains("(1 errors)"));
    let methods: Vec<String> = study.methods.iter().map(|m| m.label()).collect();
    let (png, svg) = figure(&s, &study.variants, &methods, "test");
    assert_eq!((png.width(), png.height()), (1500, 900));
    assert!(svg.contains("a) task success") && svg.starts_with("<svg"));
    // Bars are drawn: the subgoal colour appears in the image.
    assert!(png.pixels().any(|p| p.0[..3] == [158, 202, 225]));
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("figure.png");
    png.save(&out).expect("the PNG encodes");
}
