; Draft of the VLM-TAMP kitchen domain in PDDLStream style (after the published
; mobile_v5 domain's shape, written from the project's reference notes): untyped, with type
; predicates; continuous values (poses, grasps, configurations, trajectories) are objects
; produced by the streams in stream.pddl.
(define (domain kitchen-draft)
  (:requirements :strips :equality :negative-preconditions :derived-predicates
                 :disjunctive-preconditions :existential-preconditions)
  (:predicates
    ; type predicates
    (Arm ?a) (Controllable ?a) (Graspable ?o) (Joint ?j) (Door ?j) (Drawer ?j) (Knob ?j)
    (Stackable ?o ?r) (Containable ?o ?r) (Sprinkler ?o) (Region ?r) (Food ?o)
    (MovableLink ?l) (StaticLink ?l) (UnattachedJoint ?j) (JointAffectLink ?j ?l)
    ; certified by streams
    (Pose ?o ?p) (Supported ?o ?p ?r) (Contained ?o ?p ?r) (Grasp ?o ?g) (HandleGrasp ?o ?g)
    (BConf ?q) (AConf ?a ?q) (Reach ?a ?o ?p ?g ?q) (Kin ?a ?o ?p ?g ?q ?t) (BaseMotion ?q1 ?t ?q2)
    (ATraj ?t) (Position ?j ?p) (IsOpenedPosition ?j ?p) (IsClosedPosition ?j ?p)
    (KinPullOneAction ?a ?o ?p1 ?p2 ?g ?q1 ?q2 ?bt ?aq1 ?aq2 ?at) (SprinklePose ?o2 ?p2 ?o1 ?p1)
    (CFreePosePose ?o ?p ?o2 ?p2) (CFreeApproachPose ?o ?p ?g ?o2 ?p2) (CFreeTrajPose ?t ?o2 ?p2)
    ; fluents
    (AtPose ?o ?p) (AtPosition ?j ?p) (AtGrasp ?a ?o ?g) (HandEmpty ?a) (AtBConf ?q) (AtAConf ?a ?q)
    (CanMove) (CanPick) (CanPull ?a) (CanGraspHandle) (CanMoveBase)
    (Picked ?o) (Placed ?o) (Moved ?o) (Stacked ?o ?r) (PulledOneAction ?j) (Pulled ?j)
    (GraspedHandle ?j) (SprinkledTo ?o1 ?o2)
    ; derived
    (On ?o ?r) (In ?o ?r) (Holding ?a ?o) (OpenedJoint ?j) (ClosedJoint ?j)
    (Arrangeable ?o ?p ?r) (UnsafePose ?o ?p) (UnsafeApproach ?o ?p ?g) (UnsafeATraj ?t)
    (UnsafePoseBetween ?o1 ?p1 ?o2))

  (:action move_base
    :parameters (?q1 ?q2 ?t)
    :precondition (and (CanMoveBase) (CanMove) (BaseMotion ?q1 ?t ?q2) (AtBConf ?q1)
                       (not (= ?q1 ?q2)))
    :effect (and (AtBConf ?q2) (not (AtBConf ?q1)) (not (CanMove))))

  (:action pick
    :parameters (?a ?o ?p ?g ?q ?t)
    :precondition (and (Kin ?a ?o ?p ?g ?q ?t) (Graspable ?o) (CanPick) (AtPose ?o ?p)
                       (HandEmpty ?a) (AtBConf ?q) (not (UnsafeApproach ?o ?p ?g))
                       (not (UnsafeATraj ?t)))
    :effect (and (AtGrasp ?a ?o ?g) (CanMove) (Picked ?o) (not (AtPose ?o ?p))
                 (not (HandEmpty ?a))))

  (:action place
    :parameters (?a ?o ?p ?g ?q ?t)
    :precondition (and (Kin ?a ?o ?p ?g ?q ?t) (AtGrasp ?a ?o ?g) (AtBConf ?q)
                       (not (UnsafePose ?o ?p)) (not (UnsafeApproach ?o ?p ?g))
                       (not (UnsafeATraj ?t)) (not (CanMove)))
    :effect (and (AtPose ?o ?p) (HandEmpty ?a) (CanPull ?a) (CanMove) (not (AtGrasp ?a ?o ?g))))

  (:action arrange
    :parameters (?a ?o ?r ?p ?g ?q ?t)
    :precondition (and (Kin ?a ?o ?p ?g ?q ?t) (Arrangeable ?o ?p ?r) (AtGrasp ?a ?o ?g)
                       (AtBConf ?q) (not (Stacked ?o ?r)) (not (UnsafePose ?o ?p))
                       (not (UnsafeApproach ?o ?p ?g)) (not (UnsafeATraj ?t)) (not (CanMove)))
    :effect (and (AtPose ?o ?p) (HandEmpty ?a) (CanPull ?a) (CanMove) (Stacked ?o ?r)
                 (Moved ?o) (Placed ?o) (not (AtGrasp ?a ?o ?g))))

  (:action sprinkle
    :parameters (?a ?o1 ?p1 ?o2 ?p2 ?g ?q ?t)
    :precondition (and (Kin ?a ?o1 ?p1 ?g ?q ?t) (Sprinkler ?o1) (Region ?o2) (AtPose ?o2 ?p2)
                       (AtGrasp ?a ?o1 ?g) (SprinklePose ?o2 ?p2 ?o1 ?p1) (AtBConf ?q)
                       (not (UnsafePose ?o1 ?p1)) (not (UnsafePoseBetween ?o1 ?p1 ?o2))
                       (not (CanMove)))
    :effect (and (SprinkledTo ?o1 ?o2) (CanMove)))

  ; One macro for doors, drawers, knobs and the faucet: grasp the handle, pull or turn it
  ; along a trajectory (the base moves during the pull), release it.
  (:action grasp_pull_ungrasp_handle
    :parameters (?a ?o ?p1 ?p2 ?g ?q1 ?q2 ?bt ?aq1 ?aq2 ?at)
    :precondition (and (Joint ?o) (CanGraspHandle) (not (PulledOneAction ?o)) (not (Pulled ?o))
                       (not (= ?p1 ?p2)) (CanPull ?a) (HandEmpty ?a) (AtBConf ?q1)
                       (AtAConf ?a ?aq1) (AtPosition ?o ?p1) (Position ?o ?p2) (UnattachedJoint ?o)
                       (KinPullOneAction ?a ?o ?p1 ?p2 ?g ?q1 ?q2 ?bt ?aq1 ?aq2 ?at)
                       (not (UnsafeATraj ?at)))
    :effect (and (AtPosition ?o ?p2) (not (AtPosition ?o ?p1)) (PulledOneAction ?o)
                 (GraspedHandle ?o) (CanMove) (AtBConf ?q2) (not (AtBConf ?q1))))

  (:derived (On ?o ?r)
    (exists (?p) (and (Supported ?o ?p ?r) (AtPose ?o ?p))))
  (:derived (In ?o ?r)
    (exists (?p) (and (Contained ?o ?p ?r) (AtPose ?o ?p))))
  (:derived (Holding ?a ?o)
    (exists (?g) (and (Arm ?a) (Grasp ?o ?g) (AtGrasp ?a ?o ?g))))
  (:derived (OpenedJoint ?o)
    (exists (?p) (and (Joint ?o) (Position ?o ?p) (AtPosition ?o ?p) (IsOpenedPosition ?o ?p)
                      (CanPick))))
  (:derived (ClosedJoint ?o)
    (exists (?p) (and (Joint ?o) (Position ?o ?p) (AtPosition ?o ?p) (IsClosedPosition ?o ?p)
                      (CanPick))))
  (:derived (Arrangeable ?o ?p ?r)
    (or (Supported ?o ?p ?r) (Contained ?o ?p ?r)))
  (:derived (UnsafePose ?o ?p)
    (exists (?o2 ?p2) (and (Pose ?o ?p) (Graspable ?o2) (AtPose ?o2 ?p2) (not (= ?o ?o2))
                           (not (CFreePosePose ?o ?p ?o2 ?p2)))))
  (:derived (UnsafeApproach ?o ?p ?g)
    (exists (?o2 ?p2) (and (Pose ?o ?p) (Grasp ?o ?g) (Graspable ?o2) (AtPose ?o2 ?p2)
                           (not (= ?o ?o2)) (not (CFreeApproachPose ?o ?p ?g ?o2 ?p2)))))
  (:derived (UnsafeATraj ?t)
    (exists (?o2 ?p2) (and (ATraj ?t) (Graspable ?o2) (AtPose ?o2 ?p2)
                           (not (CFreeTrajPose ?t ?o2 ?p2)))))
  (:derived (UnsafePoseBetween ?o1 ?p1 ?o2)
    (exists (?o3 ?p3) (and (Pose ?o1 ?p1) (Region ?o2) (Graspable ?o3) (AtPose ?o3 ?p3)
                           (not (Food ?o3)) (not (= ?o1 ?o3)) (not (= ?o2 ?o3))
                           (not (CFreePosePose ?o1 ?p1 ?o3 ?p3))))))
