//! Speed of the hot paths: full-robot collision check against the chicken-soup kitchen
//! (free and colliding configurations), one-arm FK, whole-robot FK, and the Jacobian.
//!
//! Run: `cargo bench -p world --bench world`.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use world::kinematics::{ArmChain, CompiledFk, Rt, jacobian};
use world::{CollisionWorld, Scene};

fn kitchen() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    match Scene::load(p) {
        Ok(s) => s,
        Err(e) => panic!("scene: {e}"),
    }
}

fn benches(c: &mut Criterion) {
    let scene = kitchen();
    let st = match scene.state("obstacles-dual", None) {
        Ok(s) => s,
        Err(e) => panic!("state: {e}"),
    };
    let cw = match CollisionWorld::new(&scene, &st) {
        Ok(c) => c,
        Err(e) => panic!("checker: {e}"),
    };
    let mut scratch = cw.scratch();
    let robot = &scene.robot;
    let left = &robot.arms[0];

    // Free: in front of the sink, arms tucked, close to the counter (the broad phase sees it).
    let mut free = st.robot.clone();
    robot.set_base(&mut free, 1.2, 5.6, std::f64::consts::PI);
    assert!(
        !cw.robot_collides(&free, &mut scratch),
        "free config collides"
    );
    // Reaching: left arm stretched over the sink towards the faucet (many candidates).
    let mut near = free.clone();
    for (d, v) in left.dofs.iter().zip([0.0, 0.4, 0.0, -0.6, 0.0, -0.5, 0.0]) {
        near[*d] = v;
    }
    near[robot.torso_dof] = 0.25;
    let near_collides = cw.robot_collides(&near, &mut scratch);
    // Colliding: arm straight into the closed fridge door.
    let mut hit = st.robot.clone();
    for (d, v) in left.dofs.iter().zip([0.0; 7]) {
        hit[*d] = v;
    }
    robot.set_base(&mut hit, 1.45, 4.75, std::f64::consts::PI);
    hit[robot.torso_dof] = 0.3;
    assert!(
        cw.robot_collides(&hit, &mut scratch),
        "colliding config is free"
    );
    eprintln!(
        "robot: {} links with geometry, {:?} (balls, boxes); kitchen: {} primitives; reaching config collides: {near_collides}",
        cw.robot_part_count(),
        cw.robot_element_count(),
        cw.primitive_count()
    );

    c.bench_function("collision/full_robot_free_tucked", |b| {
        b.iter(|| cw.robot_collides(black_box(&free), &mut scratch))
    });
    c.bench_function("collision/full_robot_reaching_into_sink", |b| {
        b.iter(|| cw.robot_collides(black_box(&near), &mut scratch))
    });
    c.bench_function("collision/full_robot_colliding", |b| {
        b.iter(|| cw.robot_collides(black_box(&hit), &mut scratch))
    });
    c.bench_function("collision/self_tucked", |b| {
        b.iter(|| cw.self_collides(black_box(&free), &mut scratch))
    });
    c.bench_function("collision/full_query_with_names", |b| {
        b.iter(|| cw.robot_collisions(black_box(&hit), &mut scratch))
    });

    let fk = CompiledFk::new(&robot.model);
    let mut links = vec![Rt::identity(); fk.link_count()];
    fk.compute(&near, &Rt::identity(), &mut links);
    let chain = match ArmChain::new(&robot.model, &left.dofs, left.tool) {
        Ok(c) => c,
        Err(e) => panic!("chain: {e}"),
    };
    let parent = links[chain.parent.0];
    let q_arm: Vec<f64> = left.dofs.iter().map(|&d| near[d]).collect();
    c.bench_function("fk/one_arm_chain", |b| {
        b.iter(|| chain.tool_pose(black_box(&parent), black_box(&q_arm)))
    });
    c.bench_function("fk/whole_robot_compiled", |b| {
        b.iter(|| fk.compute(black_box(&near), &Rt::identity(), &mut links))
    });
    c.bench_function("fk/whole_robot_reference_quaternions", |b| {
        b.iter(|| {
            robot
                .model
                .forward_kinematics(black_box(&near), &world::Pose::identity())
        })
    });
    let mut dofs = left.dofs.clone();
    dofs.push(robot.torso_dof);
    dofs.extend(robot.base_dofs);
    let mut jscratch = Vec::new();
    c.bench_function("jacobian/arm_torso_base_11dof", |b| {
        b.iter(|| {
            jacobian(
                &robot.model,
                &fk,
                black_box(&near),
                &Rt::identity(),
                left.tool,
                &dofs,
                &mut jscratch,
            )
        })
    });
}

criterion_group!(world_benches, benches);
criterion_main!(world_benches);
