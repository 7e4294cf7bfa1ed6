//! `vlm-tamp`: the supervisor binary and every sub-command of the project.

mod cli;
mod engine;
mod supervisor;

use std::process::ExitCode;

use clap::Parser;

/// `vlm-tamp inspect FILE | head` ends quietly, as Unix tools do, instead of panicking in
/// `println!` when the reader goes away: SIGPIPE gets its default action back (Rust's runtime
/// ignores it).
fn default_sigpipe() {
    use nix::sys::signal::{SigHandler, Signal, signal};
    // SAFETY: called first thing in `main`, before any thread exists; SIG_DFL runs no code of ours.
    #[allow(unsafe_code)]
    let _ = unsafe { signal(Signal::SIGPIPE, SigHandler::SigDfl) };
}

fn main() -> ExitCode {
    default_sigpipe();
    let args = cli::Cli::parse();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("VLM_TAMP_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(args.default_log_filter())),
        )
        .with_writer(std::io::stderr)
        .init();
    match cli::run(args) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(cli::EXIT_BAD_INPUT)
        }
    }
}
