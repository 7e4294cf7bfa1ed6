; The kitchen TAMP domain of vlm-tamp, in PDDLStream's format (untyped, type predicates).
;
; Continuous values (poses ?p, grasps ?g, base configurations ?q, joint positions ?x,
; trajectories ?t) are objects produced by the streams of stream.pddl. The solver loads this file
; and stream.pddl at start, so both may be edited: keep action and predicate names in step with
; the samplers named in stream.pddl.
;
; Conventions that shape the search:
; - Every manipulation action starts and ends with the arm in its carry configuration, so arm
;   configurations are not part of the symbolic state.
; - (CanMove) is cleared by move_base and set by every manipulation, so two base motions never
;   follow each other and the search does not chain them.
; - Objects resting on a movable supporter (the lid on the pot, the chicken in it) have poses
;   relative to that supporter: moving the pot moves them, and their On/In facts stay true.
; - Collisions with objects outside the planning objects are checked geometrically by the
;   samplers (they see the whole world), never symbolically.

(define (domain kitchen)
  (:requirements :strips :equality :negative-preconditions :derived-predicates
                 :disjunctive-preconditions :existential-preconditions)

  (:predicates
    ; --- static types and roles (from the scene file) ---
    (Arm ?a) (Controllable ?a)
    (Graspable ?o) (Food ?o) (Sprinkler ?o) (Lid ?o)
    (Surface ?r) (Space ?r) (Region ?r)
    (Stackable ?o ?r)          ; ?o may be placed on surface ?r
    (Containable ?o ?r)        ; ?o may be placed inside space ?r
    (PartOf ?r ?c)             ; surface ?r belongs to container ?c (pot-bottom of pot-body)
    (Joint ?j) (Door ?j) (Knob ?j)

    ; --- certified by streams ---
    (Pose ?o ?p) (Supported ?o ?p ?r) (Contained ?o ?p ?r)
    (Grasp ?o ?g) (HandleGrasp ?j ?g)
    (BConf ?q) (Reach ?a ?o ?p ?g ?q)
    (ATraj ?t) (Kin ?a ?o ?p ?g ?q ?t)
    (BaseMotion ?q1 ?t ?q2)
    (Position ?j ?x) (IsOpenedPosition ?j ?x) (IsClosedPosition ?j ?x) (JointTarget ?j ?x1 ?x2)
    (KinPull ?a ?j ?x1 ?x2 ?g ?q1 ?q2 ?t)
    (SprinklePose ?o ?r ?p) (KinSprinkle ?a ?o ?r ?p ?g ?q ?t)
    (CFreePosePose ?o ?p ?o2 ?p2) (CFreeTrajPose ?t ?o2 ?p2)

    ; --- fluents ---
    (AtPose ?o ?p) (AtGrasp ?a ?o ?g) (HandEmpty ?a)
    (AtBConf ?q) (AtPosition ?j ?x)
    (CanMove) (SprinkledTo ?o ?r)

    ; --- derived ---
    (On ?o ?r) (In ?o ?r) (Holding ?a ?o)
    (OpenedJoint ?j) (ClosedJoint ?j) (TurnedOn ?j) (TurnedOff ?j)
    (Covered ?c) (Blocked ?r)
    (UnsafePose ?o ?p) (UnsafeATraj ?t)
  )

  ; ---------------------------------------------------------------- actions

  (:action move_base
    :parameters (?q1 ?q2 ?t)
    :precondition (and (CanMove) (BaseMotion ?q1 ?t ?q2) (AtBConf ?q1) (not (= ?q1 ?q2)))
    :effect (and (AtBConf ?q2) (not (AtBConf ?q1)) (not (CanMove))))

  (:action pick
    :parameters (?a ?o ?p ?g ?q ?t)
    :precondition (and (Controllable ?a) (Graspable ?o)
                       (Kin ?a ?o ?p ?g ?q ?t) (AtPose ?o ?p) (HandEmpty ?a) (AtBConf ?q)
                       (not (UnsafeATraj ?t)))
    :effect (and (AtGrasp ?a ?o ?g) (CanMove)
                 (not (AtPose ?o ?p)) (not (HandEmpty ?a))))

  ; Places on a surface or into a space; ?r names which, for On/In and for action mode.
  (:action place
    :parameters (?a ?o ?r ?p ?g ?q ?t)
    :precondition (and (Controllable ?a)
                       (or (Supported ?o ?p ?r) (Contained ?o ?p ?r))
                       (Kin ?a ?o ?p ?g ?q ?t) (AtGrasp ?a ?o ?g) (AtBConf ?q)
                       (not (Blocked ?r))
                       (not (UnsafePose ?o ?p)) (not (UnsafeATraj ?t)))
    :effect (and (AtPose ?o ?p) (HandEmpty ?a) (CanMove)
                 (not (AtGrasp ?a ?o ?g))))

  ; One grasp-pull-release motion for doors, knobs and the faucet handle; the base may move
  ; along with it (from ?q1 to ?q2).
  (:action pull
    :parameters (?a ?j ?x1 ?x2 ?g ?q1 ?q2 ?t)
    :precondition (and (Controllable ?a) (Joint ?j) (not (= ?x1 ?x2))
                       (KinPull ?a ?j ?x1 ?x2 ?g ?q1 ?q2 ?t)
                       (HandEmpty ?a) (AtPosition ?j ?x1) (AtBConf ?q1)
                       (not (UnsafeATraj ?t)))
    :effect (and (AtPosition ?j ?x2) (not (AtPosition ?j ?x1))
                 (AtBConf ?q2) (not (AtBConf ?q1)) (CanMove)))

  (:action sprinkle
    :parameters (?a ?o ?r ?p ?g ?q ?t)
    :precondition (and (Controllable ?a) (Sprinkler ?o) (Region ?r)
                       (KinSprinkle ?a ?o ?r ?p ?g ?q ?t)
                       (AtGrasp ?a ?o ?g) (AtBConf ?q)
                       (not (Covered ?r)) (not (UnsafeATraj ?t)))
    :effect (and (SprinkledTo ?o ?r) (CanMove)))

  ; ---------------------------------------------------------------- derived predicates

  (:derived (On ?o ?r)
    (exists (?p) (and (Supported ?o ?p ?r) (AtPose ?o ?p))))

  (:derived (In ?o ?r)
    (exists (?p) (and (Contained ?o ?p ?r) (AtPose ?o ?p))))

  (:derived (Holding ?a ?o)
    (exists (?g) (and (Arm ?a) (Grasp ?o ?g) (AtGrasp ?a ?o ?g))))

  (:derived (OpenedJoint ?j)
    (exists (?x) (and (IsOpenedPosition ?j ?x) (AtPosition ?j ?x))))

  (:derived (ClosedJoint ?j)
    (exists (?x) (and (IsClosedPosition ?j ?x) (AtPosition ?j ?x))))

  (:derived (TurnedOn ?j)
    (and (Knob ?j) (OpenedJoint ?j)))

  (:derived (TurnedOff ?j)
    (and (Knob ?j) (ClosedJoint ?j)))

  ; A container is covered while something (the lid) rests on its rim.
  (:derived (Covered ?c)
    (exists (?o ?p) (and (Region ?c) (Supported ?o ?p ?c) (AtPose ?o ?p))))

  ; Nothing goes into, onto the bottom of, or onto the rim of a covered container.
  (:derived (Blocked ?r)
    (or (Covered ?r)
        (exists (?c) (and (PartOf ?r ?c) (Covered ?c)))))

  ; Negated collision tests (test-cfree-* in stream.pddl): assumed collision-free while
  ; planning optimistically, evaluated for real during refinement.
  (:derived (UnsafePose ?o ?p)
    (exists (?o2 ?p2) (and (Pose ?o ?p) (Graspable ?o2) (not (= ?o ?o2)) (AtPose ?o2 ?p2)
                           (not (CFreePosePose ?o ?p ?o2 ?p2)))))

  (:derived (UnsafeATraj ?t)
    (exists (?o2 ?p2) (and (ATraj ?t) (Graspable ?o2) (AtPose ?o2 ?p2)
                           (not (CFreeTrajPose ?t ?o2 ?p2)))))
)
