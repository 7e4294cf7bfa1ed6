//! Runs the trials of a study in parallel, one episode per trial.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use manager::EpisodeReport;

use crate::study::{Cell, Trial};

/// Runs every trial on `threads` worker threads; `run` plays one episode. Results come back in
/// trial order. `progress` is called after each trial with (done, total).
pub fn run_trials<F, P>(
    trials: &[Trial],
    threads: usize,
    run: F,
    progress: P,
) -> Vec<(Cell, Result<EpisodeReport, String>)>
where
    F: Fn(&Trial) -> Result<EpisodeReport, String> + Sync,
    P: Fn(usize, usize) + Sync,
{
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<EpisodeReport, String>>>> =
        Mutex::new(vec![None; trials.len()]);
    std::thread::scope(|s| {
        for _ in 0..threads.max(1).min(trials.len().max(1)) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(t) = trials.get(i) else { break };
                    // A panic in one episode must not take the study down: it becomes that
                    // trial's error.
                    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(t)))
                        .unwrap_or_else(|_| {
                            Err(format!("trial {} of {} panicked", t.index, t.cell.variant))
                        });
                    if let Ok(mut v) = results.lock() {
                        v[i] = Some(r);
                    }
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, trials.len());
                }
            });
        }
    });
    let results = results.into_inner().unwrap_or_default();
    trials
        .iter()
        .zip(results)
        .map(|(t, r)| {
            (
                t.cell.clone(),
                r.unwrap_or_else(|| Err("not run".to_string())),
            )
        })
        .collect()
}
