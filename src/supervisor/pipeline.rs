//! Pipeline files (`pipelines/*.toml`): which actors, how many solver workers, transports,
//! restart and shutdown policy. Every key has a default, so an empty file is the local pipeline.

use std::path::Path;

use anyhow::Context;
use serde::Deserialize;

/// A pipeline file.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Pipeline {
    /// Transports.
    pub transport: Transport,
    /// Solver workers.
    pub solver: SolverSection,
    /// The recorder.
    pub recorder: RecorderSection,
    /// Supervision policy.
    pub supervisor: Policy,
    /// Episode settings the pipeline fixes.
    pub episode: EpisodeSection,
    /// The manager.
    pub manager: ManagerSection,
}

/// `[manager]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ManagerSection {
    /// Execute ahead: the next subgoal is observed and solved while the executor still checks
    /// the last solution (taken back if the check fails); false: each check is waited for.
    pub overlap: bool,
}

impl Default for ManagerSection {
    fn default() -> Self {
        Self { overlap: true }
    }
}

/// `[episode]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct EpisodeSection {
    /// `subgoals`, `actions` or `tamp`: overrides `--mode` (the baseline pipeline files set it).
    pub mode: Option<String>,
}

/// `[transport]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Transport {
    /// iceoryx2 prefix.
    pub iceoryx_prefix: String,
    /// zenoh endpoint of the manager (port 0: a free one per run).
    pub zenoh_listen: String,
    /// The topics' run segment; empty: unique per run. Remote workers must use the same.
    pub run_id: String,
}

impl Default for Transport {
    fn default() -> Self {
        Self {
            iceoryx_prefix: "vlmtamp_".into(),
            zenoh_listen: "tcp/127.0.0.1:0".into(),
            run_id: String::new(),
        }
    }
}

/// `[solver]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSection {
    /// Number of workers the supervisor starts; 0 = one per core.
    pub workers: u32,
    /// How jobs reach the workers.
    pub transport: JobTransport,
    /// Remote workers (`vlm-tamp worker --connect`) the manager waits for besides its own.
    pub remote_workers: u32,
    /// The workers also split each job's first round of skeletons among them
    /// (`solver::portfolio` explains the rule); false: a plain seed portfolio.
    pub split: bool,
    /// Milliseconds slot 0 of a job runs alone before the other workers start on it (they
    /// start at once when slot 0 fails a skeleton or finishes undecided); 0: all at once.
    pub hedge_ms: u64,
}

impl Default for SolverSection {
    fn default() -> Self {
        SolverSection {
            workers: 0,
            transport: JobTransport::default(),
            remote_workers: 0,
            // 29 % less episode wall time than the plain portfolio over 10 episodes (BENCHMARKS.md).
            split: true,
            // Most subgoals are solved by slot 0 within tens of milliseconds; the other slots
            // would only compete with it for the cores (BENCHMARKS.md, "Pipeline").
            hedge_ms: 100,
        }
    }
}

/// How jobs reach the workers.
#[derive(Debug, Clone, Copy, Deserialize, Default, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum JobTransport {
    /// iceoryx2 shared memory (workers on this machine).
    #[default]
    Iceoryx2,
    /// zenoh (workers anywhere).
    Zenoh,
}

/// `[recorder]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecorderSection {
    /// Record at all.
    pub enabled: bool,
    /// File name in the run folder.
    pub file: String,
    /// Also write the Foxglove visualization channels (robot and kitchen, images).
    pub viz: bool,
}

impl Default for RecorderSection {
    fn default() -> Self {
        Self {
            enabled: true,
            file: "run.mcap".into(),
            viz: true,
        }
    }
}

/// `[supervisor]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Policy {
    /// Restarts of one worker within the window.
    pub max_restarts: u32,
    /// The restart window.
    pub restart_window_s: f64,
    /// First back-off.
    pub backoff_initial_s: f64,
    /// Longest back-off.
    pub backoff_max_s: f64,
    /// Time an actor gets to print `ready`.
    pub start_timeout_s: f64,
    /// SIGINT to SIGTERM.
    pub sigint_timeout_s: f64,
    /// SIGTERM to SIGKILL.
    pub sigterm_timeout_s: f64,
}

impl Default for Policy {
    fn default() -> Self {
        Self {
            max_restarts: 3,
            restart_window_s: 60.0,
            backoff_initial_s: 0.2,
            backoff_max_s: 5.0,
            start_timeout_s: 60.0,
            sigint_timeout_s: 5.0,
            sigterm_timeout_s: 2.0,
        }
    }
}

impl Pipeline {
    /// Reads a pipeline file; errors name the file, line and column.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the pipeline file {}", path.display()))?;
        toml::from_str(&text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let before = &text[..s.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                    format!(":{line}:{col}")
                })
                .unwrap_or_default();
            anyhow::anyhow!(
                "{}{at}: {}; see pipelines/local.toml for every key",
                path.display(),
                e.message()
            )
        })
    }

    /// The number of workers the supervisor starts (0 in the file = cores).
    pub fn workers(&self) -> u32 {
        if self.solver.workers > 0 {
            self.solver.workers
        } else {
            std::thread::available_parallelism()
                .map(|n| n.get() as u32)
                .unwrap_or(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_pipelines_parse_and_typos_are_located() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines");
        let p = Pipeline::load(&dir.join("local.toml")).expect("local.toml");
        assert_eq!(p.transport.iceoryx_prefix, "vlmtamp_");
        assert!(p.workers() >= 1);
        let d = Pipeline::load(&dir.join("distributed.toml")).expect("distributed.toml");
        assert_eq!(d.solver.transport, JobTransport::Zenoh);
        let a = Pipeline::load(&dir.join("actions-baseline.toml")).expect("actions-baseline.toml");
        assert_eq!(a.episode.mode.as_deref(), Some("actions"));
        let t = Pipeline::load(&dir.join("tamp-baseline.toml")).expect("tamp-baseline.toml");
        assert_eq!(t.episode.mode.as_deref(), Some("tamp"));
        let tmp = std::env::temp_dir().join(format!("vt-pipeline-{}.toml", std::process::id()));
        std::fs::write(&tmp, "[solver]\nworkerz = 2\n").expect("write");
        let e = Pipeline::load(&tmp).expect_err("unknown key");
        let _ = std::fs::remove_file(&tmp);
        assert!(e.to_string().contains(":2:1"), "{e}");
    }
}
