//! The shipped robots load, have the published PR2 kinematics, and Rummy reaches further.

use std::path::PathBuf;

use world::{Pose, Robot, Vec3};

fn robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/robots")
}

fn tool_at_zero(robot: &Robot, arm: &str) -> Vec3 {
    let mut q = robot.model.zero_configuration();
    q[robot.torso_dof] = 0.0;
    let arm = robot.arm(arm).expect("arm");
    let poses = robot.model.forward_kinematics(&q, &Pose::identity());
    poses[arm.tool.0].translation.vector
}

#[test]
fn pr2_has_published_kinematics() {
    let pr2 = Robot::load(robots_dir().join("pr2.toml")).expect("pr2 loads");
    // 3 base + torso + head pan/tilt + 2 x (7 arm + 1 gripper).
    assert_eq!(pr2.model.dof_count(), 22);
    let torso = pr2.model.joint(pr2.model.dofs[pr2.torso_dof]);
    assert_eq!((torso.lower, torso.upper), (0.0, 0.33));
    // Shoulder at (-0.05, +-0.188, 0.051 + 0.739675); arm straight out: 0.1 + 0.4 + 0.321 + 0.18.
    let l = tool_at_zero(&pr2, "left");
    assert!(
        (l - Vec3::new(-0.05 + 1.001, 0.188, 0.790675)).norm() < 1e-9,
        "{l}"
    );
    let r = tool_at_zero(&pr2, "right");
    assert!(
        (r - Vec3::new(0.951, -0.188, 0.790675)).norm() < 1e-9,
        "{r}"
    );
    let pan = pr2
        .model
        .joint(pr2.model.joint_id("l_shoulder_pan_joint").expect("pan"));
    assert!((pan.lower + 0.714601836603).abs() < 1e-12 && (pan.upper - 2.2853981634).abs() < 1e-12);
    pr2.model
        .check_configuration(&pr2.tucked_configuration())
        .expect("tuck within limits");
}

#[test]
fn rummy_reaches_further_with_the_same_names() {
    let pr2 = Robot::load(robots_dir().join("pr2.toml")).expect("pr2");
    let rummy = Robot::load(robots_dir().join("rummy.toml")).expect("rummy");
    let reach = |r: &Robot| {
        let shoulder = r.model.link_id("l_shoulder_pan_link").expect("pan");
        let q = r.model.zero_configuration();
        let poses = r.model.forward_kinematics(&q, &Pose::identity());
        (tool_at_zero(r, "left") - poses[shoulder.0].translation.vector).norm()
    };
    let ratio = reach(&rummy) / reach(&pr2);
    assert!((1.3..=1.5).contains(&ratio), "reach ratio {ratio}");
    for arm in &pr2.arms {
        assert!(rummy.arm(&arm.name).is_ok());
    }
}

#[test]
fn bad_robot_description_is_located() {
    let dir = std::env::temp_dir().join(format!("world-robot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let text = std::fs::read_to_string(robots_dir().join("pr2.toml"))
        .expect("read")
        .replace("\"l_elbow_flex_joint\"", "\"l_elbow_flx_joint\"")
        .replace(
            "urdf = \"pr2.urdf\"",
            &format!("urdf = {:?}", robots_dir().join("pr2.urdf")),
        );
    let path = dir.join("pr2.toml");
    std::fs::write(&path, text).expect("write");
    let err = Robot::load(&path).expect_err("unknown joint");
    let msg = err.to_string();
    assert!(
        msg.contains("pr2.toml:14") && msg.contains("l_elbow_flx_joint"),
        "{msg}"
    );
}
