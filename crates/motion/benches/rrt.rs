//! RRT-Connect of one arm from carry into the open fridge, into the open cabinet and over the
//! stove (the suite's reach problems), and base + arm from the room into the cabinet.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use motion::{BaseConf, RrtOptions, plan_arm, plan_base_arm};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn bench_rrt(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    let scene = world::Scene::load(path).expect("scene");
    let opts = RrtOptions::default();
    for name in ["fridge", "cabinet", "stove"] {
        let (mut env, goals) = motion::bench::reach_problem(&scene, name, 32).expect("problem");
        if goals.is_empty() {
            continue;
        }
        let mut k = 0u64;
        c.bench_function(&format!("rrt-connect/arm/{name}"), |b| {
            b.iter(|| {
                k += 1;
                let (arm, goal) = &goals[k as usize % goals.len()];
                let mut rng = ChaCha8Rng::seed_from_u64(k);
                black_box(plan_arm(&mut env, *arm, goal, &opts, &mut rng).is_ok())
            })
        });
        if name == "cabinet" {
            // From 1.5 m back in the room to the reach, base and arm together.
            let start = env.state().clone();
            let stance = BaseConf::of(&scene, &start);
            let back = motion::bench::back_in_the_room(&scene, &start);
            env.set_state(&back);
            c.bench_function("rrt-connect/base-arm/cabinet", |b| {
                b.iter(|| {
                    k += 1;
                    let (arm, goal) = &goals[k as usize % goals.len()];
                    let mut rng = ChaCha8Rng::seed_from_u64(k);
                    black_box(plan_base_arm(&mut env, *arm, &stance, goal, &opts, &mut rng).is_ok())
                })
            });
        }
    }
}

criterion_group!(benches, bench_rrt);
criterion_main!(benches);
