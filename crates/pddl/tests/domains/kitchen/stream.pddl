; Draft stream declarations for the kitchen domain (PDDLStream syntax).
(define (stream kitchen-draft)
  (:stream sample-pose
    :inputs (?o ?r) :domain (Stackable ?o ?r)
    :outputs (?p) :certified (and (Pose ?o ?p) (Supported ?o ?p ?r)))
  (:stream sample-pose-inside
    :inputs (?o ?r) :domain (Containable ?o ?r)
    :outputs (?p) :certified (and (Pose ?o ?p) (Contained ?o ?p ?r)))
  (:stream sample-grasp
    :inputs (?o) :domain (Graspable ?o)
    :outputs (?g) :certified (Grasp ?o ?g))
  (:stream sample-handle-grasp
    :inputs (?o) :domain (Joint ?o)
    :outputs (?g) :certified (HandleGrasp ?o ?g))
  (:stream inverse-reachability
    :inputs (?a ?o ?p ?g) :domain (and (Controllable ?a) (Pose ?o ?p) (Grasp ?o ?g))
    :outputs (?q) :certified (and (BConf ?q) (Reach ?a ?o ?p ?g ?q)))
  (:stream inverse-kinematics
    :inputs (?a ?o ?p ?g ?q) :domain (Reach ?a ?o ?p ?g ?q)
    :fluents (AtPose)
    :outputs (?t) :certified (and (ATraj ?t) (Kin ?a ?o ?p ?g ?q ?t)))
  (:stream plan-base-motion
    :inputs (?q1 ?q2) :domain (and (BConf ?q1) (BConf ?q2))
    :fluents (AtPose AtGrasp AtPosition)
    :outputs (?t) :certified (BaseMotion ?q1 ?t ?q2))
  (:stream get-joint-position-open
    :inputs (?o ?p1) :domain (and (Joint ?o) (Position ?o ?p1))
    :outputs (?p2) :certified (and (Position ?o ?p2) (IsOpenedPosition ?o ?p2)))
  (:stream get-joint-position-closed
    :inputs (?o ?p1) :domain (and (Joint ?o) (Position ?o ?p1))
    :outputs (?p2) :certified (and (Position ?o ?p2) (IsClosedPosition ?o ?p2)))
  (:stream inverse-kinematics-pull
    :inputs (?a ?o ?p1 ?p2 ?g)
    :domain (and (Controllable ?a) (Joint ?o) (Position ?o ?p1) (Position ?o ?p2) (HandleGrasp ?o ?g))
    :outputs (?q1 ?q2 ?bt ?aq1 ?aq2 ?at)
    :certified (and (BConf ?q1) (BConf ?q2) (AConf ?a ?aq1) (AConf ?a ?aq2) (ATraj ?at)
                    (KinPullOneAction ?a ?o ?p1 ?p2 ?g ?q1 ?q2 ?bt ?aq1 ?aq2 ?at)))
  (:stream sample-pose-sprinkle
    :inputs (?o1 ?o2 ?p2) :domain (and (Sprinkler ?o1) (Region ?o2) (Pose ?o2 ?p2))
    :outputs (?p1) :certified (and (Pose ?o1 ?p1) (SprinklePose ?o2 ?p2 ?o1 ?p1)))
  (:stream test-cfree-pose-pose
    :inputs (?o1 ?p1 ?o2 ?p2) :domain (and (Pose ?o1 ?p1) (Pose ?o2 ?p2))
    :certified (CFreePosePose ?o1 ?p1 ?o2 ?p2))
  (:stream test-cfree-approach-pose
    :inputs (?o1 ?p1 ?g1 ?o2 ?p2) :domain (and (Pose ?o1 ?p1) (Grasp ?o1 ?g1) (Pose ?o2 ?p2))
    :certified (CFreeApproachPose ?o1 ?p1 ?g1 ?o2 ?p2))
  (:stream test-cfree-traj-pose
    :inputs (?t ?o2 ?p2) :domain (and (ATraj ?t) (Pose ?o2 ?p2))
    :certified (CFreeTrajPose ?t ?o2 ?p2))
  (:function (Distance ?q1 ?q2) (and (BConf ?q1) (BConf ?q2))))
