//! IK for the PR2's 7-DoF left arm: targets reachable by construction (FK of random in-limit
//! joint values), solved from the carry configuration, collision checks off.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use motion::{Env, IkOptions, IkSolver};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn bench_ik(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    let scene = world::Scene::load(path).expect("scene");
    let st = scene.state("obstacles-dual", None).expect("state");
    let env = Env::new(&scene, &st).expect("env");
    let start = env.canonical(&st.robot);
    let solver = IkSolver::new(&scene.robot, 0, false).expect("solver");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let targets: Vec<world::Pose> = (0..256)
        .map(|_| {
            let mut q = start.clone();
            for &d in &scene.robot.arms[0].dofs {
                let j = scene.robot.model.joint(scene.robot.model.dofs[d]);
                q[d] = if j.lower.is_finite() {
                    rng.random_range(j.lower..=j.upper)
                } else {
                    rng.random_range(-3.0..3.0)
                };
            }
            solver.tool_pose(&q)
        })
        .collect();
    let opts = IkOptions {
        use_torso: false,
        check_collisions: false,
        ..IkOptions::default()
    };
    let mut i = 0;
    let mut q = start.clone();
    c.bench_function("ik/pr2-left-arm", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            q.copy_from_slice(&start);
            let r = solver.solve(&mut q, &targets[i], &opts, &mut rng, |_| Ok(()));
            black_box(r.is_ok())
        })
    });
}

criterion_group!(benches, bench_ik);
criterion_main!(benches);
