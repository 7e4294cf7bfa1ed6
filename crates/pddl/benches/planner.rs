//! Planner speed on the repository's test domains: grounding, satisficing search, optimal
//! search, top-k enumeration (plain and forbid-superset) and the prompter's reachability check.
//! Run with `cargo bench -p pddl`.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use pddl::{SearchOptions, Task, TopKOptions};

fn load(domain: &str, problem: &str) -> Task {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/domains")
        .join(domain);
    match Task::from_files(&d.join("domain.pddl"), &d.join(problem)) {
        Ok(t) => t,
        Err(e) => panic!("{e}"),
    }
}

fn bench(c: &mut Criterion) {
    let kitchen = load("kitchen", "p01.pddl");
    let logistics = load("logistics", "p01.pddl");
    let blocks = load("blocksworld", "p02.pddl");
    let gripper = load("gripper", "p01.pddl");
    let ground = |t: &Task| t.ground().unwrap_or_else(|e| panic!("{e}"));
    c.bench_function("ground/kitchen-p01", |b| {
        b.iter(|| black_box(ground(&kitchen)))
    });
    c.bench_function("ground/logistics-p01", |b| {
        b.iter(|| black_box(ground(&logistics)))
    });
    let (gk, gb, gg) = (ground(&kitchen), ground(&blocks), ground(&gripper));
    c.bench_function("search/lazy-greedy-ff/blocks-p02", |b| {
        b.iter(|| black_box(pddl::search(&gb, &SearchOptions::default())))
    });
    c.bench_function("search/optimal-lmcut/gripper-p01", |b| {
        b.iter(|| black_box(pddl::search(&gg, &SearchOptions::optimal())))
    });
    c.bench_function("search/ff-astar/kitchen-p01", |b| {
        b.iter(|| black_box(pddl::search(&gk, &SearchOptions::ff_astar())))
    });
    let k12 = TopKOptions::default();
    c.bench_function("topk12/blocks-p02", |b| {
        b.iter(|| black_box(pddl::top_k(&gb, &k12)))
    });
    let forbid = TopKOptions {
        forbid_superset: true,
        ..TopKOptions::default()
    };
    c.bench_function("topk12-forbid/kitchen-p01", |b| {
        b.iter(|| black_box(pddl::top_k(&gk, &forbid)))
    });
    c.bench_function("parse+ground+topk12-forbid/kitchen-p01", |b| {
        b.iter(|| black_box(pddl::top_k(&ground(&kitchen), &forbid)))
    });
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/domains/kitchen");
    let streams = std::fs::read_to_string(dir.join("stream.pddl")).unwrap_or_default();
    let streams =
        pddl::parse_stream_file("stream.pddl", &streams).unwrap_or_else(|e| panic!("{e}"));
    let goal =
        pddl::parse_formula("g", "(on chicken pot-bottom)").unwrap_or_else(|e| panic!("{e}"));
    c.bench_function("reachable/kitchen-on-chicken-pot", |b| {
        b.iter(|| {
            black_box(pddl::check_reachable(
                &kitchen,
                Some(&streams),
                None,
                &goal,
                Duration::from_secs(5),
            ))
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
