//! CPU-time measurement of the hot paths, for shared machines where criterion's wall-clock
//! medians are inflated by other processes: each loop is timed by the thread's own run time
//! (`/proc/thread-self/schedstat`, Linux), best of five.
//!
//! Run: `cargo run -p world --release --example cpu_time`.
use std::hint::black_box;
fn cpu_ns() -> u64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").expect("Linux schedstat");
    s.split_whitespace()
        .next()
        .and_then(|t| t.parse().ok())
        .expect("run time in ns")
}
fn time<F: FnMut()>(name: &str, n: u64, mut f: F) {
    for _ in 0..n / 10 {
        f();
    }
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t0 = cpu_ns();
        for _ in 0..n {
            f();
        }
        best = best.min((cpu_ns() - t0) as f64 / n as f64);
    }
    println!("{name:45} {best:8.1} ns (best of 5, CPU time)");
}
fn main() {
    let p =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    let scene = world::Scene::load(p).expect("kitchen");
    let st = scene.state("obstacles-dual", None).expect("kitchen");
    let cw = world::CollisionWorld::new(&scene, &st).expect("kitchen");
    let mut sc = cw.scratch();
    let robot = &scene.robot;
    let left = &robot.arms[0];
    let mut free = st.robot.clone();
    robot.set_base(&mut free, 1.2, 5.6, std::f64::consts::PI);
    let mut hit = st.robot.clone();
    for d in &left.dofs {
        hit[*d] = 0.0;
    }
    robot.set_base(&mut hit, 1.45, 4.75, std::f64::consts::PI);
    hit[robot.torso_dof] = 0.3;
    let mut open = st.robot.clone();
    robot.set_base(&mut open, 2.0, 6.5, 0.0);
    println!(
        "free {} hit {} open {}",
        cw.robot_collides(&free, &mut sc),
        cw.robot_collides(&hit, &mut sc),
        cw.robot_collides(&open, &mut sc)
    );
    time("collision free, tucked near sink", 200_000, || {
        black_box(cw.robot_collides(black_box(&free), &mut sc));
    });
    time("collision free, middle of the room", 200_000, || {
        black_box(cw.robot_collides(black_box(&open), &mut sc));
    });
    time("collision colliding (arm in fridge door)", 200_000, || {
        black_box(cw.robot_collides(black_box(&hit), &mut sc));
    });
    time("self collision tucked", 100_000, || {
        black_box(cw.self_collides(black_box(&free), &mut sc));
    });
    let fk = world::kinematics::CompiledFk::new(&robot.model);
    let mut links = vec![world::kinematics::Rt::identity(); fk.link_count()];
    time("fk whole robot compiled", 200_000, || {
        fk.compute(
            black_box(&free),
            &world::kinematics::Rt::identity(),
            &mut links,
        );
    });
    let chain =
        world::kinematics::ArmChain::new(&robot.model, &left.dofs, left.tool).expect("kitchen");
    let parent = links[chain.parent.0];
    let qa: Vec<f64> = left.dofs.iter().map(|&d| free[d]).collect();
    time("fk one arm chain", 1_000_000, || {
        black_box(chain.tool_pose(black_box(&parent), black_box(&qa)));
    });
}
