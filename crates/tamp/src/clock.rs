//! The solving thread's CPU time, which the benchmarks report beside wall time (a loaded machine
//! blurs wall time, not CPU time).

/// CPU seconds the calling thread has run (Linux's schedstat; 0 elsewhere, where only wall time
/// can be reported).
pub fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|t| t.parse::<u64>().ok())
        })
        .map_or(0.0, |ns| ns as f64 * 1e-9)
}
