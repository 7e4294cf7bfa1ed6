//! The motion suite without the command-line crate:
//! `cargo run --release -p motion --example motion_bench -- [TRIALS] [KIND...]`
//! (`RUST_LOG=motion=debug` shows why calls fail).

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let mut args = std::env::args().skip(1);
    let trials: usize = match args.next() {
        Some(t) => t
            .parse()
            .map_err(|e| format!("TRIALS must be a count, got `{t}`: {e}"))?,
        None => 100,
    };
    let kinds: Vec<String> = args.collect();
    let kinds: Vec<&str> = kinds.iter().map(String::as_str).collect();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    let scene = world::Scene::load(path)?;
    let report = motion::bench::run_kinds(&scene, trials, &kinds)?;
    print!("{}", motion::bench::table(&report));
    Ok(())
}
