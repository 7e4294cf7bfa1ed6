; The samplers of the kitchen domain, in PDDLStream's stream format.
;
; Each stream names a sampler of crates/motion (the solver maps stream names to samplers, so a
; renamed stream needs a matching sampler). Streams with :fluents see the state of the world at
; the point of the plan skeleton where their output is used (object poses, joint positions, held
; objects) and their samples are cached per state; every sampler that checks collisions must
; declare them, since it also checks against objects outside the planning objects, which never
; appear here. test- streams have no outputs and certify collision-freeness.

(define (stream kitchen)

  ; --- grasps, placements ---
  (:stream sample-grasp
    :inputs (?o)
    :domain (Graspable ?o)
    :outputs (?g)
    :certified (Grasp ?o ?g))

  (:stream sample-pose-on
    :inputs (?o ?r)
    :domain (Stackable ?o ?r)
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?p)
    :certified (and (Pose ?o ?p) (Supported ?o ?p ?r)))

  (:stream sample-pose-in
    :inputs (?o ?r)
    :domain (Containable ?o ?r)
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?p)
    :certified (and (Pose ?o ?p) (Contained ?o ?p ?r)))

  (:stream sample-pose-sprinkle
    :inputs (?o ?r)
    :domain (and (Sprinkler ?o) (Region ?r))
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?p)
    :certified (and (Pose ?o ?p) (SprinklePose ?o ?r ?p)))

  ; --- robot configurations and motions ---
  (:stream inverse-reachability
    :inputs (?a ?o ?p ?g)
    :domain (and (Controllable ?a) (Pose ?o ?p) (Grasp ?o ?g))
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?q)
    :certified (and (BConf ?q) (Reach ?a ?o ?p ?g ?q)))

  (:stream inverse-kinematics
    :inputs (?a ?o ?p ?g ?q)
    :domain (Reach ?a ?o ?p ?g ?q)
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?t)
    :certified (and (ATraj ?t) (Kin ?a ?o ?p ?g ?q ?t)))

  (:stream plan-sprinkle
    :inputs (?a ?o ?r ?p ?g ?q)
    :domain (and (SprinklePose ?o ?r ?p) (Reach ?a ?o ?p ?g ?q))
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?t)
    :certified (and (ATraj ?t) (KinSprinkle ?a ?o ?r ?p ?g ?q ?t)))

  (:stream plan-base-motion
    :inputs (?q1 ?q2)
    :domain (and (BConf ?q1) (BConf ?q2))
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?t)
    :certified (BaseMotion ?q1 ?t ?q2))

  ; --- articulated joints: doors, knobs, the faucet handle ---
  (:stream sample-handle-grasp
    :inputs (?j)
    :domain (Joint ?j)
    :outputs (?g)
    :certified (HandleGrasp ?j ?g))

  ; A target position is paired with the position it is reached from (JointTarget), so pulls
  ; are planned for those pairs only, not for every pair of positions. Only a closed joint is
  ; opened and only an opened one closed: no pull that leaves the joint as it was.
  (:stream sample-joint-open
    :inputs (?j ?x1)
    :domain (IsClosedPosition ?j ?x1)
    :outputs (?x2)
    :certified (and (Position ?j ?x2) (IsOpenedPosition ?j ?x2) (JointTarget ?j ?x1 ?x2)))

  (:stream sample-joint-closed
    :inputs (?j ?x1)
    :domain (IsOpenedPosition ?j ?x1)
    :outputs (?x2)
    :certified (and (Position ?j ?x2) (IsClosedPosition ?j ?x2) (JointTarget ?j ?x1 ?x2)))

  (:stream inverse-kinematics-pull
    :inputs (?a ?j ?x1 ?x2 ?g)
    :domain (and (Controllable ?a) (JointTarget ?j ?x1 ?x2) (HandleGrasp ?j ?g))
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?q1 ?q2 ?t)
    :certified (and (BConf ?q1) (BConf ?q2) (ATraj ?t)
                    (KinPull ?a ?j ?x1 ?x2 ?g ?q1 ?q2 ?t)))

  ; --- collision tests, used negated in the Unsafe* axioms ---
  (:stream test-cfree-pose-pose
    :inputs (?o ?p ?o2 ?p2)
    :domain (and (Pose ?o ?p) (Pose ?o2 ?p2))
    :certified (CFreePosePose ?o ?p ?o2 ?p2))

  (:stream test-cfree-traj-pose
    :inputs (?t ?o2 ?p2)
    :domain (and (ATraj ?t) (Pose ?o2 ?p2))
    :certified (CFreeTrajPose ?t ?o2 ?p2))
)
