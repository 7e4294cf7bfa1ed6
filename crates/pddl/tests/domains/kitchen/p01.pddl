; An optimistic subproblem as the TAMP solver would build it: the stream outputs are
; placeholder objects (#...), their certified facts are in :init. Goal: chicken on the pot
; bottom and the fridge door open.
(define (problem kitchen-chicken) (:domain kitchen-draft)
  (:objects left chicken salt fridge-door shelf pot-bottom
            #p0 #p1 #ps #g1 #q0 #q1 #q2 #t1 #t2 #bt0 #bt1 #bt2 #pos0 #pos1 #hg #qa #qb #aq0 #aq1 #at)
  (:init
    (Arm left) (Controllable left) (HandEmpty left) (CanPull left) (AtAConf left #aq0)
    (CanMove) (CanPick) (CanMoveBase) (CanGraspHandle) (AtBConf #q0) (BConf #q0)
    (Graspable chicken) (Food chicken) (Stackable chicken pot-bottom) (Stackable chicken shelf)
    (Graspable salt) (Sprinkler salt) (Pose salt #ps) (AtPose salt #ps)
    (Pose chicken #p0) (AtPose chicken #p0) (Supported chicken #p0 shelf)
    (Pose chicken #p1) (Supported chicken #p1 pot-bottom)
    (Grasp chicken #g1)
    (BConf #q1) (Reach left chicken #p0 #g1 #q1) (ATraj #t1) (Kin left chicken #p0 #g1 #q1 #t1)
    (BConf #q2) (Reach left chicken #p1 #g1 #q2) (ATraj #t2) (Kin left chicken #p1 #g1 #q2 #t2)
    (Joint fridge-door) (Door fridge-door) (UnattachedJoint fridge-door)
    (Position fridge-door #pos0) (AtPosition fridge-door #pos0) (IsClosedPosition fridge-door #pos0)
    (Position fridge-door #pos1) (IsOpenedPosition fridge-door #pos1) (HandleGrasp fridge-door #hg)
    (BConf #qa) (BConf #qb) (AConf left #aq1) (ATraj #at)
    (KinPullOneAction left fridge-door #pos0 #pos1 #hg #q0 #qa #bt0 #aq0 #aq1 #at)
    (BaseMotion #qa #bt1 #q1) (BaseMotion #q1 #bt2 #q2)
    (CFreePosePose chicken #p1 salt #ps) (CFreeApproachPose chicken #p1 #g1 salt #ps)
    (CFreeApproachPose chicken #p0 #g1 salt #ps)
    (CFreeTrajPose #t1 salt #ps) (CFreeTrajPose #t2 salt #ps) (CFreeTrajPose #at salt #ps)
    (CFreeTrajPose #t1 chicken #p0) (CFreeTrajPose #at chicken #p0))
  (:goal (and (On chicken pot-bottom) (OpenedJoint fridge-door))))
