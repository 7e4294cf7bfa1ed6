//! `vlm-tamp inspect FILE`: what a recording holds (topics, counts, sizes, time span) and the
//! episode report it ends with.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use schema::Message;

/// Flags of `vlm-tamp inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The recording (`run.mcap` of a pipeline run).
    pub file: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `vlm-tamp inspect`.
pub fn run(args: InspectArgs) -> anyhow::Result<ExitCode> {
    let rec = bus::record::Recording::open(&args.file)?;
    let s = rec.summary();
    let report = rec
        .messages
        .iter()
        .rev()
        .find(|m| m.schema == schema::EpisodeReport::NAME)
        .and_then(|m| schema::EpisodeReport::decode(&m.data).ok())
        .and_then(|r| serde_json::from_str::<serde_json::Value>(&r.report_json).ok());
    let span_s = s
        .span_ns
        .map(|(a, b)| b.saturating_sub(a) as f64 * 1e-9)
        .unwrap_or(0.0);
    // The Foxglove channels play the trajectories at robot time, far past the bus messages'
    // wall-clock span: both are shown, or the run looks minutes long.
    let bus_times = || {
        rec.messages
            .iter()
            .filter(|m| m.schema.starts_with("vlm_tamp."))
            .map(|m| m.log_time_ns)
    };
    let bus_span_s = match (bus_times().min(), bus_times().max()) {
        (Some(a), Some(b)) => b.saturating_sub(a) as f64 * 1e-9,
        _ => 0.0,
    };
    if args.json {
        let topics: Vec<serde_json::Value> = s
            .topics
            .iter()
            .map(|t| {
                serde_json::json!({"topic": t.topic, "schema": t.schema, "count": t.count, "bytes": t.bytes})
            })
            .collect();
        let v = serde_json::json!({
            "file": args.file.display().to_string(),
            "messages": s.messages,
            "span_s": span_s,
            "bus_span_s": bus_span_s,
            "incomplete": s.incomplete,
            "topics": topics,
            "report": report,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    let viz = if span_s > bus_span_s + 0.005 {
        format!(", with the visualization channels (trajectories at robot time) over {span_s:.2} s")
    } else {
        String::new()
    };
    println!(
        "{}: {} messages, the bus's over {bus_span_s:.2} s{viz}",
        args.file.display(),
        s.messages
    );
    if let Some(why) = &s.incomplete {
        println!("  incomplete (the run was cut off): {why}");
    }
    println!(
        "  {:<44} {:<24} {:>7} {:>11}",
        "topic", "schema", "count", "bytes"
    );
    for t in &s.topics {
        println!(
            "  {:<44} {:<24} {:>7} {:>11}",
            t.topic, t.schema, t.count, t.bytes
        );
    }
    match report {
        Some(r) => println!("episode report:\n{}", serde_json::to_string_pretty(&r)?),
        None => println!("no episode report (the episode did not finish)"),
    }
    Ok(ExitCode::SUCCESS)
}
