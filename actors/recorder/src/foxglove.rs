//! Visualization channels in Foxglove's schemas, so a recording opens in Foxglove and shows
//! the robot at work: `viz/scene` (`foxglove.SceneUpdate`: the kitchen's bodies and the robot
//! as cubes, cylinders and spheres, one entity each, moving along every executed trajectory)
//! and `viz/image` (`foxglove.CompressedImage`: the labelled images the scene sends).
//!
//! JSON encoding with JSON schemas, not FlatBuffers: these channels are for viewing only, the
//! JSON is short to write and read, and Foxglove's FlatBuffers decoding needs their exact
//! binary schemas, which we would have to regenerate from their repository. The schemas below
//! list the fields we write (Foxglove recognises the types by name).

use std::collections::HashMap;

use base64::Engine as _;
use motion::Step;
use serde_json::{Value, json};
use world::{Pose, Scene, WorldState};

use crate::scene_json::EntityWriter;

/// The scene channel's topic (after `vlm-tamp/<run>/`).
pub const SCENE_TOPIC: &str = "viz/scene";
/// The image channel's topic.
pub const IMAGE_TOPIC: &str = "viz/image";
/// Schema name of the scene channel.
pub const SCENE_SCHEMA: &str = "foxglove.SceneUpdate";
/// Schema name of the image channel.
pub const IMAGE_SCHEMA: &str = "foxglove.CompressedImage";

/// JSON schema of what we write as `foxglove.SceneUpdate`.
pub const SCENE_JSON_SCHEMA: &str = r#"{"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":{"type":"object"},"frame_locked":{"type":"boolean"},"metadata":{"type":"array"},"arrows":{"type":"array"},"cubes":{"type":"array"},"spheres":{"type":"array"},"cylinders":{"type":"array"},"lines":{"type":"array"},"triangles":{"type":"array"},"texts":{"type":"array"},"models":{"type":"array"}}}}}}"#;
/// JSON schema of what we write as `foxglove.CompressedImage`.
pub const IMAGE_JSON_SCHEMA: &str = r#"{"title":"foxglove.CompressedImage","type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},"data":{"type":"string","contentEncoding":"base64"},"format":{"type":"string"}}}"#;

/// Frames per second of trajectory time drawn (waypoints closer than that are skipped).
const FPS: f64 = 10.0;

/// One visualization message: topic (after the run), log time, JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct VizMessage {
    /// [`SCENE_TOPIC`] or [`IMAGE_TOPIC`].
    pub topic: &'static str,
    /// Log time, ns since the Unix epoch.
    pub log_time_ns: u64,
    /// The message.
    pub json: String,
}

/// The visualization state: what was drawn last, the executions under way.
pub struct Viz<'s> {
    scene: &'s Scene,
    /// Per body: its pose and joints when last drawn.
    drawn: HashMap<usize, (Pose, Vec<f64>)>,
    /// Execute requests by job id: the state to play from and the solution.
    pending: HashMap<u64, (WorldState, schema::Solution)>,
    /// The animation clock (ns): executions are played one after another from here.
    clock_ns: u64,
    started: bool,
    writer: EntityWriter,
    /// Length of the last frame's JSON (the next one's capacity).
    last_len: usize,
}

fn stamp(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

impl<'s> Viz<'s> {
    /// Nothing drawn yet.
    pub fn new(scene: &'s Scene) -> Self {
        Self {
            scene,
            drawn: HashMap::new(),
            pending: HashMap::new(),
            clock_ns: 0,
            started: false,
            writer: EntityWriter::default(),
            last_len: 0,
        }
    }

    /// One frame of `st` at `ns`: the robot, and every body that moved since it was drawn.
    fn frame(&mut self, st: &WorldState, ns: u64) -> VizMessage {
        let scene = self.scene;
        let mut json = String::with_capacity(self.last_len + 256);
        json.push_str("{\"deletions\":[],\"entities\":[");
        for (b, body) in scene.bodies.iter().enumerate() {
            let now = (scene.body_pose(st, b), scene.body_joints(st, b));
            if self
                .drawn
                .get(&b)
                .is_some_and(|(p, j)| *p == now.0 && j.as_slice() == now.1)
            {
                continue;
            }
            let poses = scene.link_poses(st, b);
            let shapes = body.model.links.iter().enumerate().flat_map(|(l, link)| {
                let at = poses[l];
                link.visuals
                    .iter()
                    .map(move |v| (v.shape, at * v.link_from_shape, v.color))
            });
            self.writer
                .entity(&mut json, &format!("body/{}", body.name), ns, shapes);
            json.push(',');
            self.drawn.insert(b, (now.0, now.1.to_vec()));
        }
        let robot = scene.robot_link_poses(st);
        let shapes = scene
            .robot
            .model
            .links
            .iter()
            .enumerate()
            .flat_map(|(l, link)| {
                let at = robot[l];
                link.visuals
                    .iter()
                    .map(move |v| (v.shape, at * v.link_from_shape, v.color))
            });
        self.writer.entity(&mut json, "robot", ns, shapes);
        json.push_str("]}");
        self.last_len = json.len();
        VizMessage {
            topic: SCENE_TOPIC,
            log_time_ns: ns,
            json,
        }
    }

    /// Plays an executed solution from `state`, a frame every 1/[`FPS`] s of trajectory time.
    fn animate(&mut self, mut state: WorldState, solution: &schema::Solution) -> Vec<VizMessage> {
        let Ok(plan) = solver::convert::plan_from_wire(solution) else {
            return Vec::new();
        };
        let scene = self.scene;
        let mut out = Vec::new();
        let mut t0 = self.clock_ns;
        for step in plan.steps.iter().flat_map(|s| s.sequence.steps.iter()) {
            match step {
                Step::Move(t) => {
                    let mut next_s = 0.0;
                    for (i, &time) in t.times.iter().enumerate() {
                        let last = i + 1 == t.times.len();
                        if time < next_s && !last {
                            continue;
                        }
                        next_s = time + 1.0 / FPS;
                        let q = t.configuration_at(&state.robot, i);
                        if scene.set_robot_configuration(&mut state, &q).is_err() {
                            continue;
                        }
                        if let Some(d) = &t.driven
                            && let Some(&v) = d.values.get(i)
                        {
                            let _ = scene.set_joint(&mut state, &d.object, v);
                        }
                        out.push(self.frame(&state, t0 + (time * 1e9) as u64));
                    }
                    let _ = t.apply(scene, &mut state);
                    t0 += (t.duration() * 1e9) as u64;
                }
                Step::Attach(a) => {
                    let _ = scene.attach_with(&mut state, &a.arm, &a.object, a.hand_from_object);
                }
                Step::Detach { arm, .. } => {
                    let _ = scene.detach(&mut state, arm);
                }
            }
        }
        self.clock_ns = t0;
        out
    }

    /// The visualization messages a recorded message gives (`topic` after the run id).
    pub fn step(&mut self, topic: &str, bytes: &[u8], now_ns: u64) -> Vec<VizMessage> {
        use schema::Message;
        self.clock_ns = self.clock_ns.max(now_ns);
        match topic {
            "world_state" if !self.started => {
                let Ok(w) = schema::WorldState::decode(bytes) else {
                    return Vec::new();
                };
                let Ok(st) = scene_actor::wire::from_wire(self.scene, &w) else {
                    return Vec::new();
                };
                self.started = true;
                vec![self.frame(&st, now_ns)]
            }
            "execute" => {
                if let Ok(e) = schema::Execute::decode(bytes)
                    && let Ok(st) = scene_actor::wire::from_wire(self.scene, &e.world)
                {
                    self.pending.insert(e.job_id, (st, e.solution));
                }
                Vec::new()
            }
            "executed" => {
                let Ok(e) = schema::Executed::decode(bytes) else {
                    return Vec::new();
                };
                match self.pending.remove(&e.job_id) {
                    Some((st, solution)) if e.ok => self.animate(st, &solution),
                    _ => Vec::new(),
                }
            }
            "scene_image" => {
                let Ok(img) = schema::SceneImage::view(bytes) else {
                    return Vec::new();
                };
                let data = img.png().map(|v| v.bytes()).unwrap_or_default();
                vec![VizMessage {
                    topic: IMAGE_TOPIC,
                    log_time_ns: now_ns,
                    json: json!({"timestamp": stamp(now_ns), "frame_id": "camera",
                        "data": base64::engine::general_purpose::STANDARD.encode(data),
                        "format": "png"})
                    .to_string(),
                }]
            }
            _ => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use schema::Message;

    #[test]
    fn the_first_state_draws_every_body_and_the_robot_once() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
        let scene = Scene::load(&path).expect("scene");
        let st = scene.state("easy-dual", Some(0)).expect("variant");
        let bytes = scene_actor::wire::with_relations(&scene, &st).encode();
        let mut viz = Viz::new(&scene);
        let out = viz.step("world_state", &bytes, 1_500_000_000);
        assert_eq!(out.len(), 1);
        let v: Value = serde_json::from_str(&out[0].json).expect("JSON");
        let entities = v["entities"].as_array().expect("entities");
        assert_eq!(entities.len(), scene.bodies.len() + 1);
        assert!(entities.iter().any(|e| e["id"] == "robot"));
        assert_eq!(entities[0]["timestamp"]["sec"], 1);
        let shapes = |e: &Value| {
            ["cubes", "spheres", "cylinders"]
                .iter()
                .map(|k| e[k].as_array().map_or(0, Vec::len))
                .sum::<usize>()
        };
        assert!(
            entities.iter().all(|e| shapes(e) > 0),
            "every entity has primitives"
        );
        assert!(
            viz.step("world_state", &bytes, 2).is_empty(),
            "only the first state is drawn"
        );
    }
}
