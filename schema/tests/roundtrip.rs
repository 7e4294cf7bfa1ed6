//! Every message survives encode → decode unchanged; bad bytes and versions are rejected.

use schema::{
    ActionPattern, Base2, Budget, Cancel, CollisionCount, DecodeError, EpisodeReport, Execute,
    Executed, Failure, Goal, GroundedAction, Heartbeat, Held, ImageRef, Message, Mode, MotionEvent,
    MotionEventKind, NamedPose, NamedValue, Plan, PlanItem, Pose, RobotState, SceneImage, Solution,
    Sprinkled, StateRequest, StepCheck, Subproblem, Timings, Trajectory, Turn, VlmExchange,
    VlmQuery, WorldState, all_messages, message_by_name,
};

fn world() -> WorldState {
    WorldState {
        request_id: 7,
        objects: vec![
            NamedPose {
                name: "chicken-leg".into(),
                world_from_object: Pose {
                    translation: [1.0, -2.5, 0.75],
                    rotation: [0.0, 0.0, 0.382_683_4, 0.923_879_5],
                },
            },
            NamedPose {
                name: "pot".into(),
                world_from_object: Pose::IDENTITY,
            },
        ],
        joints: vec![NamedValue {
            name: "fridge-door".into(),
            value: 1.2,
        }],
        robot: RobotState {
            base: Base2 {
                x: 0.5,
                y: 1.5,
                yaw: -3.0,
            },
            joints: vec![
                NamedValue {
                    name: "torso_lift_joint".into(),
                    value: 0.2,
                },
                NamedValue {
                    name: "l_shoulder_pan_joint".into(),
                    value: -0.1,
                },
            ],
        },
        holding: vec![Held {
            arm: "left".into(),
            object: "salt-shaker".into(),
            hand_from_object: Pose {
                translation: [0.1, 0.0, 0.0],
                rotation: [0.0, 0.0, 0.0, 1.0],
            },
            riders: vec![schema::Rider {
                object: "pepper-shaker".into(),
                object_from_rider: Pose {
                    translation: [0.0, 0.0, 0.05],
                    rotation: [0.0, 0.0, 0.0, 1.0],
                },
            }],
        }],
        relations: vec!["chicken-leg is on fridge-shelf".into()],
        scene: "chicken-soup".into(),
        variant: "easy-dual".into(),
        usable_arms: vec!["left".into(), "right".into()],
        facts: vec!["On(chicken-leg, fridge-shelf)".into()],
    }
}

fn solution() -> Solution {
    Solution {
        job_id: 42,
        worker: "solver-1".into(),
        actions: vec![GroundedAction {
            name: "pick".into(),
            args: vec!["left".into(), "chicken-leg".into()],
            values: vec![0.1, 0.2, 0.3],
        }],
        trajectories: vec![Trajectory {
            action_index: 0,
            joint_names: vec!["a".into(), "b".into()],
            waypoints: vec![0.0, 0.0, 0.5, 0.25, 1.0, 0.5],
            times: vec![0.0, 0.5, 1.0],
            kind: "arm".into(),
            dofs: vec![3, 4],
            attached: vec![Held {
                arm: "left".into(),
                object: "chicken-leg".into(),
                hand_from_object: Pose {
                    translation: [0.0, 0.0, 0.1],
                    rotation: [0.0, 0.0, 0.0, 1.0],
                },
                riders: vec![],
            }],
            driven_object: "fridge-door".into(),
            driven_values: vec![0.0, 0.4, 0.8],
        }],
        events: vec![
            MotionEvent {
                action_index: 0,
                kind: MotionEventKind::Move,
                trajectory: 0,
                ..MotionEvent::default()
            },
            MotionEvent {
                action_index: 0,
                kind: MotionEventKind::Attach,
                trajectory: 0,
                arm: "left".into(),
                object: "chicken-leg".into(),
                hand_from_object: Pose {
                    translation: [0.0, 0.0, 0.1],
                    rotation: [0.0, 0.0, 0.0, 1.0],
                },
            },
            MotionEvent {
                action_index: 0,
                kind: MotionEventKind::Detach,
                trajectory: 0,
                arm: "left".into(),
                object: "chicken-leg".into(),
                hand_from_object: Pose::IDENTITY,
            },
        ],
        slot: 1,
        skeletons: 3,
        collided: vec![CollisionCount {
            object: "pot".into(),
            count: 2,
        }],
        share_position: 2,
        inserted: 2,
        timings: Timings {
            total_s: 1.5,
            search_s: 0.1,
            sampling_s: 0.9,
            motion_s: 0.5,
        },
    }
}

fn roundtrip<M: Message>(m: &M) {
    let bytes = m.encode();
    let back = M::decode(&bytes).unwrap_or_else(|e| panic!("{}: {e}", M::NAME));
    assert_eq!(&back, m, "{} changed in a round trip", M::NAME);
    assert_eq!(
        M::root_version(&M::view(&bytes).expect("view")),
        schema::SCHEMA_VERSION
    );
}

#[test]
fn every_message_roundtrips() {
    roundtrip(&Goal {
        episode: "run-1".into(),
        text: "make chicken soup".into(),
        mode: Mode::Actions,
        seed: 123,
        max_reprompts: 2,
        max_tamp_attempts: 3,
        render: true,
        tamp_time_limit_s: 0.0,
    });
    roundtrip(&Goal {
        episode: "run-2".into(),
        text: "make chicken soup".into(),
        mode: Mode::Tamp,
        seed: 7,
        max_reprompts: 0,
        max_tamp_attempts: 1,
        render: false,
        tamp_time_limit_s: 120.0,
    });
    roundtrip(&StateRequest {
        request_id: 9,
        with_image: true,
        annotation: "objects".into(),
    });
    roundtrip(&world());
    roundtrip(&SceneImage {
        request_id: 9,
        png: vec![0x89, b'P', b'N', b'G', 0, 1, 2, 255],
        width: 640,
        height: 480,
        annotation: "surfaces".into(),
    });
    let query = VlmQuery {
        query_id: 3,
        goal: "make chicken soup".into(),
        mode: Mode::Subgoals,
        prompt: "You are a robot...".into(),
        relations: "pot is on stove".into(),
        image: Some(ImageRef {
            request_id: 9,
            width: 640,
            height: 480,
        }),
        history: vec![Turn {
            role: "assistant".into(),
            text: "1. open fridge".into(),
        }],
        failed: "(On chicken-leg pot-bottom)".into(),
        collided: vec!["salt-shaker".into()],
        query_json: r#"{"goal":"make chicken soup"}"#.into(),
    };
    roundtrip(&query);
    roundtrip(&VlmQuery {
        image: None,
        ..query
    });
    roundtrip(&Plan {
        query_id: 3,
        mode: Mode::Subgoals,
        items: vec![PlanItem {
            name: "On".into(),
            args: vec!["chicken-leg".into(), "pot-bottom".into()],
            negated: true,
        }],
        answers: vec!["English".into(), "Formal".into()],
        exchanges: vec![VlmExchange {
            backend: "offline".into(),
            question_digest: "0123456789abcdef".into(),
            question_start: "You are".into(),
            answer: "1. On(a, b)".into(),
        }],
        rejected: vec!["item 2 `On(x)`: needs 2 arguments".into()],
        status: "ok".into(),
        detail: String::new(),
        vlm_s: 0.25,
    });
    let sub = Subproblem {
        job_id: 42,
        attempt: 2,
        seed: 99,
        world: world(),
        objects: vec!["pot".into()],
        goals: vec!["(On chicken-leg pot-bottom)".into()],
        action: Some("(pick left chicken-leg)".into()),
        budget: Budget {
            timeout_s: 30.0,
            max_skeletons: 12,
            max_samples: 100,
        },
        slot: 3,
        assignee: "solver-2".into(),
        sprinkled: vec![Sprinkled {
            shaker: "salt-shaker".into(),
            region: "pot-bottom".into(),
        }],
        only: Some(vec![ActionPattern {
            schema: "pick".into(),
            args: vec![None, Some("chicken-leg".into())],
        }]),
        item: "pick(chicken-leg)".into(),
        sent_unix_ns: 1_700_000_000_123_456_789,
        split_slots: 2,
    };
    roundtrip(&sub);
    roundtrip(&Subproblem {
        action: None,
        only: None,
        ..sub.clone()
    });
    roundtrip(&Subproblem {
        only: Some(Vec::new()),
        ..sub
    });
    roundtrip(&solution());
    roundtrip(&Failure {
        job_id: 42,
        worker: "solver-2".into(),
        reason: "no IK for pick".into(),
        collided: vec![CollisionCount {
            object: "salt-shaker".into(),
            count: 5,
        }],
        timings: Timings::default(),
        slot: 2,
        cancelled: true,
    });
    roundtrip(&Cancel {
        job_id: 42,
        reason: "solved by solver-1".into(),
        from_slot: 2,
    });
    roundtrip(&Execute {
        job_id: 42,
        solution: solution(),
        world: world(),
        sprinkled: vec![Sprinkled {
            shaker: "pepper-shaker".into(),
            region: "pot-bottom".into(),
        }],
    });
    roundtrip(&Executed {
        job_id: 42,
        ok: false,
        world: world(),
        steps: vec![StepCheck {
            action_index: 0,
            ok: false,
            message: "collision with pot at t = 0.4 s".into(),
        }],
        sprinkled: Vec::new(),
    });
    roundtrip(&EpisodeReport {
        episode: "run-1".into(),
        success: true,
        completion: 0.75,
        subproblems: 8,
        solved: 6,
        actions: 30,
        inserted: 4,
        reprompts: 1,
        planning_s: 12.5,
        vlm_s: 3.25,
        wall_s: 20.0,
        report_json: "{\"success\":true}".into(),
    });
    roundtrip(&Heartbeat {
        actor: "solver-1".into(),
        pid: 4242,
        seq: 17,
        state: "started".into(),
        job_id: 42,
        slot: 1,
        unix_ns: 1_700_000_000_000_000_000,
        position: 0,
        first_round: 0,
    });
    roundtrip(&Heartbeat {
        actor: "solver-1".into(),
        state: "share-failed".into(),
        job_id: 42,
        slot: 1,
        position: 3,
        first_round: 12,
        ..Heartbeat::default()
    });
}

#[test]
fn a_megabyte_image_roundtrips() {
    let png: Vec<u8> = (0..4_000_000u32).map(|i| (i % 251) as u8).collect();
    roundtrip(&SceneImage {
        request_id: 1,
        png,
        width: 2000,
        height: 2000,
        annotation: "objects".into(),
    });
}

#[test]
fn garbage_is_rejected_not_panicked_on() {
    for bytes in [&b""[..], &b"\x01\x02\x03"[..], &[0xff; 64][..]] {
        assert!(matches!(
            WorldState::decode(bytes),
            Err(DecodeError::Invalid { .. })
        ));
    }
}

#[test]
fn a_buffer_without_version_is_rejected() {
    // A Heartbeat built by hand without the version field, as a foreign writer would.
    let mut fbb = flatbuffers::FlatBufferBuilder::new();
    let actor = fbb.create_string("x");
    let root = schema::fb::vlm_tamp::Heartbeat::create(
        &mut fbb,
        &schema::fb::vlm_tamp::HeartbeatArgs {
            version: 0,
            actor: Some(actor),
            pid: 1,
            seq: 1,
            ..Default::default()
        },
    );
    fbb.finish(root, None);
    let err = Heartbeat::decode(fbb.finished_data()).expect_err("must fail");
    assert_eq!(
        err,
        DecodeError::MissingVersion {
            message: "vlm_tamp.Heartbeat"
        }
    );
    assert!(err.to_string().contains("vlm_tamp.Heartbeat"));
}

#[test]
fn inconsistent_trajectory_shape_is_rejected() {
    let mut s = solution();
    s.trajectories[0].waypoints.pop();
    let err = Solution::decode(&s.encode()).expect_err("must fail");
    assert!(matches!(err, DecodeError::BadShape { .. }), "{err}");
}

#[test]
fn waypoint_rows_index_the_flat_vector() {
    let t = &solution().trajectories[0];
    assert_eq!(t.waypoint(1), Some(&[0.5, 0.25][..]));
    assert_eq!(t.waypoint(3), None);
}

#[test]
fn binary_schemas_are_bfbs_files_naming_their_root() {
    let all = all_messages();
    assert_eq!(all.len(), 14);
    for m in all {
        // A binary schema is a FlatBuffer with file identifier "BFBS" at bytes 4..8.
        assert_eq!(&m.bfbs[4..8], b"BFBS", "{} is not a .bfbs", m.bfbs_file);
        let short = m.name.trim_start_matches("vlm_tamp.");
        assert!(
            m.bfbs.windows(m.name.len()).any(|w| w == m.name.as_bytes()),
            "{} does not mention {short}",
            m.bfbs_file
        );
        assert_eq!(message_by_name(m.name), Some(m));
    }
    let mut topics: Vec<_> = all.iter().map(|m| m.topic).collect();
    topics.sort_unstable();
    topics.dedup();
    assert_eq!(topics.len(), 14, "default topics must be distinct");
}
