;; A kitchen problem as the TAMP solver's optimistic phase sees it: stream outputs are
;; placeholder objects (opt-*), every reachable stream instance certified optimistically.
;; Goal: the chicken leg in the pot while the lid covers the pot, so the lid must be moved first.
;; Generated once by hand-run script; the shortest plan has 8 actions
;; (move, pick lid, move, place lid, move, pick chicken, move, place chicken).
(define (problem optimistic-chicken-in-pot)
  (:domain kitchen)
  (:objects
    chicken-leg
    fridge-shelf
    left
    left-counter
    opt-bt1
    opt-bt10
    opt-bt100
    opt-bt101
    opt-bt102
    opt-bt103
    opt-bt104
    opt-bt105
    opt-bt106
    opt-bt107
    opt-bt108
    opt-bt109
    opt-bt11
    opt-bt110
    opt-bt12
    opt-bt13
    opt-bt14
    opt-bt15
    opt-bt16
    opt-bt17
    opt-bt18
    opt-bt19
    opt-bt2
    opt-bt20
    opt-bt21
    opt-bt22
    opt-bt23
    opt-bt24
    opt-bt25
    opt-bt26
    opt-bt27
    opt-bt28
    opt-bt29
    opt-bt3
    opt-bt30
    opt-bt31
    opt-bt32
    opt-bt33
    opt-bt34
    opt-bt35
    opt-bt36
    opt-bt37
    opt-bt38
    opt-bt39
    opt-bt4
    opt-bt40
    opt-bt41
    opt-bt42
    opt-bt43
    opt-bt44
    opt-bt45
    opt-bt46
    opt-bt47
    opt-bt48
    opt-bt49
    opt-bt5
    opt-bt50
    opt-bt51
    opt-bt52
    opt-bt53
    opt-bt54
    opt-bt55
    opt-bt56
    opt-bt57
    opt-bt58
    opt-bt59
    opt-bt6
    opt-bt60
    opt-bt61
    opt-bt62
    opt-bt63
    opt-bt64
    opt-bt65
    opt-bt66
    opt-bt67
    opt-bt68
    opt-bt69
    opt-bt7
    opt-bt70
    opt-bt71
    opt-bt72
    opt-bt73
    opt-bt74
    opt-bt75
    opt-bt76
    opt-bt77
    opt-bt78
    opt-bt79
    opt-bt8
    opt-bt80
    opt-bt81
    opt-bt82
    opt-bt83
    opt-bt84
    opt-bt85
    opt-bt86
    opt-bt87
    opt-bt88
    opt-bt89
    opt-bt9
    opt-bt90
    opt-bt91
    opt-bt92
    opt-bt93
    opt-bt94
    opt-bt95
    opt-bt96
    opt-bt97
    opt-bt98
    opt-bt99
    opt-g1
    opt-g2
    opt-g3
    opt-p1
    opt-p2
    opt-q1
    opt-q10
    opt-q2
    opt-q3
    opt-q4
    opt-q5
    opt-q6
    opt-q7
    opt-q8
    opt-q9
    opt-t1
    opt-t10
    opt-t2
    opt-t3
    opt-t4
    opt-t5
    opt-t6
    opt-t7
    opt-t8
    opt-t9
    p-chicken-0
    p-lid-0
    p-pot-0
    pot-body
    pot-bottom
    pot-lid
    q0
    right
    sink-bottom
  )
  (:init
    (Arm left)
    (Controllable left)
    (HandEmpty left)
    (Arm right)
    (Controllable right)
    (HandEmpty right)
    (Graspable chicken-leg)
    (Grasp chicken-leg opt-g1)
    (Graspable pot-lid)
    (Grasp pot-lid opt-g2)
    (Graspable pot-body)
    (Grasp pot-body opt-g3)
    (Food chicken-leg)
    (Lid pot-lid)
    (Region pot-body)
    (Space pot-body)
    (Surface pot-body)
    (Surface fridge-shelf)
    (Surface left-counter)
    (Surface pot-bottom)
    (Space sink-bottom)
    (PartOf pot-bottom pot-body)
    (Containable chicken-leg pot-body)
    (Stackable pot-lid left-counter)
    (Stackable pot-lid pot-body)
    (AtBConf q0)
    (BConf q0)
    (CanMove)
    (Pose chicken-leg p-chicken-0)
    (Supported chicken-leg p-chicken-0 fridge-shelf)
    (AtPose chicken-leg p-chicken-0)
    (BConf opt-q1)
    (Reach left chicken-leg p-chicken-0 opt-g1 opt-q1)
    (ATraj opt-t1)
    (Kin left chicken-leg p-chicken-0 opt-g1 opt-q1 opt-t1)
    (CFreeTrajPose opt-t1 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t1 chicken-leg opt-p1)
    (CFreeTrajPose opt-t1 pot-lid p-lid-0)
    (CFreeTrajPose opt-t1 pot-lid opt-p2)
    (CFreeTrajPose opt-t1 pot-body p-pot-0)
    (BConf opt-q2)
    (Reach right chicken-leg p-chicken-0 opt-g1 opt-q2)
    (ATraj opt-t2)
    (Kin right chicken-leg p-chicken-0 opt-g1 opt-q2 opt-t2)
    (CFreeTrajPose opt-t2 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t2 chicken-leg opt-p1)
    (CFreeTrajPose opt-t2 pot-lid p-lid-0)
    (CFreeTrajPose opt-t2 pot-lid opt-p2)
    (CFreeTrajPose opt-t2 pot-body p-pot-0)
    (Pose chicken-leg opt-p1)
    (Contained chicken-leg opt-p1 pot-body)
    (BConf opt-q3)
    (Reach left chicken-leg opt-p1 opt-g1 opt-q3)
    (ATraj opt-t3)
    (Kin left chicken-leg opt-p1 opt-g1 opt-q3 opt-t3)
    (CFreeTrajPose opt-t3 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t3 chicken-leg opt-p1)
    (CFreeTrajPose opt-t3 pot-lid p-lid-0)
    (CFreeTrajPose opt-t3 pot-lid opt-p2)
    (CFreeTrajPose opt-t3 pot-body p-pot-0)
    (BConf opt-q4)
    (Reach right chicken-leg opt-p1 opt-g1 opt-q4)
    (ATraj opt-t4)
    (Kin right chicken-leg opt-p1 opt-g1 opt-q4 opt-t4)
    (CFreeTrajPose opt-t4 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t4 chicken-leg opt-p1)
    (CFreeTrajPose opt-t4 pot-lid p-lid-0)
    (CFreeTrajPose opt-t4 pot-lid opt-p2)
    (CFreeTrajPose opt-t4 pot-body p-pot-0)
    (Pose pot-lid p-lid-0)
    (Supported pot-lid p-lid-0 pot-body)
    (AtPose pot-lid p-lid-0)
    (BConf opt-q5)
    (Reach left pot-lid p-lid-0 opt-g2 opt-q5)
    (ATraj opt-t5)
    (Kin left pot-lid p-lid-0 opt-g2 opt-q5 opt-t5)
    (CFreeTrajPose opt-t5 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t5 chicken-leg opt-p1)
    (CFreeTrajPose opt-t5 pot-lid p-lid-0)
    (CFreeTrajPose opt-t5 pot-lid opt-p2)
    (CFreeTrajPose opt-t5 pot-body p-pot-0)
    (BConf opt-q6)
    (Reach right pot-lid p-lid-0 opt-g2 opt-q6)
    (ATraj opt-t6)
    (Kin right pot-lid p-lid-0 opt-g2 opt-q6 opt-t6)
    (CFreeTrajPose opt-t6 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t6 chicken-leg opt-p1)
    (CFreeTrajPose opt-t6 pot-lid p-lid-0)
    (CFreeTrajPose opt-t6 pot-lid opt-p2)
    (CFreeTrajPose opt-t6 pot-body p-pot-0)
    (Pose pot-lid opt-p2)
    (Supported pot-lid opt-p2 left-counter)
    (BConf opt-q7)
    (Reach left pot-lid opt-p2 opt-g2 opt-q7)
    (ATraj opt-t7)
    (Kin left pot-lid opt-p2 opt-g2 opt-q7 opt-t7)
    (CFreeTrajPose opt-t7 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t7 chicken-leg opt-p1)
    (CFreeTrajPose opt-t7 pot-lid p-lid-0)
    (CFreeTrajPose opt-t7 pot-lid opt-p2)
    (CFreeTrajPose opt-t7 pot-body p-pot-0)
    (BConf opt-q8)
    (Reach right pot-lid opt-p2 opt-g2 opt-q8)
    (ATraj opt-t8)
    (Kin right pot-lid opt-p2 opt-g2 opt-q8 opt-t8)
    (CFreeTrajPose opt-t8 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t8 chicken-leg opt-p1)
    (CFreeTrajPose opt-t8 pot-lid p-lid-0)
    (CFreeTrajPose opt-t8 pot-lid opt-p2)
    (CFreeTrajPose opt-t8 pot-body p-pot-0)
    (Pose pot-body p-pot-0)
    (Contained pot-body p-pot-0 sink-bottom)
    (AtPose pot-body p-pot-0)
    (BConf opt-q9)
    (Reach left pot-body p-pot-0 opt-g3 opt-q9)
    (ATraj opt-t9)
    (Kin left pot-body p-pot-0 opt-g3 opt-q9 opt-t9)
    (CFreeTrajPose opt-t9 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t9 chicken-leg opt-p1)
    (CFreeTrajPose opt-t9 pot-lid p-lid-0)
    (CFreeTrajPose opt-t9 pot-lid opt-p2)
    (CFreeTrajPose opt-t9 pot-body p-pot-0)
    (BConf opt-q10)
    (Reach right pot-body p-pot-0 opt-g3 opt-q10)
    (ATraj opt-t10)
    (Kin right pot-body p-pot-0 opt-g3 opt-q10 opt-t10)
    (CFreeTrajPose opt-t10 chicken-leg p-chicken-0)
    (CFreeTrajPose opt-t10 chicken-leg opt-p1)
    (CFreeTrajPose opt-t10 pot-lid p-lid-0)
    (CFreeTrajPose opt-t10 pot-lid opt-p2)
    (CFreeTrajPose opt-t10 pot-body p-pot-0)
    (CFreePosePose chicken-leg p-chicken-0 pot-lid p-lid-0)
    (CFreePosePose chicken-leg p-chicken-0 pot-lid opt-p2)
    (CFreePosePose chicken-leg p-chicken-0 pot-body p-pot-0)
    (CFreePosePose chicken-leg opt-p1 pot-lid p-lid-0)
    (CFreePosePose chicken-leg opt-p1 pot-lid opt-p2)
    (CFreePosePose chicken-leg opt-p1 pot-body p-pot-0)
    (CFreePosePose pot-lid p-lid-0 chicken-leg p-chicken-0)
    (CFreePosePose pot-lid p-lid-0 chicken-leg opt-p1)
    (CFreePosePose pot-lid p-lid-0 pot-body p-pot-0)
    (CFreePosePose pot-lid opt-p2 chicken-leg p-chicken-0)
    (CFreePosePose pot-lid opt-p2 chicken-leg opt-p1)
    (CFreePosePose pot-lid opt-p2 pot-body p-pot-0)
    (CFreePosePose pot-body p-pot-0 chicken-leg p-chicken-0)
    (CFreePosePose pot-body p-pot-0 chicken-leg opt-p1)
    (CFreePosePose pot-body p-pot-0 pot-lid p-lid-0)
    (CFreePosePose pot-body p-pot-0 pot-lid opt-p2)
    (BaseMotion q0 opt-bt1 opt-q1)
    (BaseMotion q0 opt-bt2 opt-q2)
    (BaseMotion q0 opt-bt3 opt-q3)
    (BaseMotion q0 opt-bt4 opt-q4)
    (BaseMotion q0 opt-bt5 opt-q5)
    (BaseMotion q0 opt-bt6 opt-q6)
    (BaseMotion q0 opt-bt7 opt-q7)
    (BaseMotion q0 opt-bt8 opt-q8)
    (BaseMotion q0 opt-bt9 opt-q9)
    (BaseMotion q0 opt-bt10 opt-q10)
    (BaseMotion opt-q1 opt-bt11 q0)
    (BaseMotion opt-q1 opt-bt12 opt-q2)
    (BaseMotion opt-q1 opt-bt13 opt-q3)
    (BaseMotion opt-q1 opt-bt14 opt-q4)
    (BaseMotion opt-q1 opt-bt15 opt-q5)
    (BaseMotion opt-q1 opt-bt16 opt-q6)
    (BaseMotion opt-q1 opt-bt17 opt-q7)
    (BaseMotion opt-q1 opt-bt18 opt-q8)
    (BaseMotion opt-q1 opt-bt19 opt-q9)
    (BaseMotion opt-q1 opt-bt20 opt-q10)
    (BaseMotion opt-q2 opt-bt21 q0)
    (BaseMotion opt-q2 opt-bt22 opt-q1)
    (BaseMotion opt-q2 opt-bt23 opt-q3)
    (BaseMotion opt-q2 opt-bt24 opt-q4)
    (BaseMotion opt-q2 opt-bt25 opt-q5)
    (BaseMotion opt-q2 opt-bt26 opt-q6)
    (BaseMotion opt-q2 opt-bt27 opt-q7)
    (BaseMotion opt-q2 opt-bt28 opt-q8)
    (BaseMotion opt-q2 opt-bt29 opt-q9)
    (BaseMotion opt-q2 opt-bt30 opt-q10)
    (BaseMotion opt-q3 opt-bt31 q0)
    (BaseMotion opt-q3 opt-bt32 opt-q1)
    (BaseMotion opt-q3 opt-bt33 opt-q2)
    (BaseMotion opt-q3 opt-bt34 opt-q4)
    (BaseMotion opt-q3 opt-bt35 opt-q5)
    (BaseMotion opt-q3 opt-bt36 opt-q6)
    (BaseMotion opt-q3 opt-bt37 opt-q7)
    (BaseMotion opt-q3 opt-bt38 opt-q8)
    (BaseMotion opt-q3 opt-bt39 opt-q9)
    (BaseMotion opt-q3 opt-bt40 opt-q10)
    (BaseMotion opt-q4 opt-bt41 q0)
    (BaseMotion opt-q4 opt-bt42 opt-q1)
    (BaseMotion opt-q4 opt-bt43 opt-q2)
    (BaseMotion opt-q4 opt-bt44 opt-q3)
    (BaseMotion opt-q4 opt-bt45 opt-q5)
    (BaseMotion opt-q4 opt-bt46 opt-q6)
    (BaseMotion opt-q4 opt-bt47 opt-q7)
    (BaseMotion opt-q4 opt-bt48 opt-q8)
    (BaseMotion opt-q4 opt-bt49 opt-q9)
    (BaseMotion opt-q4 opt-bt50 opt-q10)
    (BaseMotion opt-q5 opt-bt51 q0)
    (BaseMotion opt-q5 opt-bt52 opt-q1)
    (BaseMotion opt-q5 opt-bt53 opt-q2)
    (BaseMotion opt-q5 opt-bt54 opt-q3)
    (BaseMotion opt-q5 opt-bt55 opt-q4)
    (BaseMotion opt-q5 opt-bt56 opt-q6)
    (BaseMotion opt-q5 opt-bt57 opt-q7)
    (BaseMotion opt-q5 opt-bt58 opt-q8)
    (BaseMotion opt-q5 opt-bt59 opt-q9)
    (BaseMotion opt-q5 opt-bt60 opt-q10)
    (BaseMotion opt-q6 opt-bt61 q0)
    (BaseMotion opt-q6 opt-bt62 opt-q1)
    (BaseMotion opt-q6 opt-bt63 opt-q2)
    (BaseMotion opt-q6 opt-bt64 opt-q3)
    (BaseMotion opt-q6 opt-bt65 opt-q4)
    (BaseMotion opt-q6 opt-bt66 opt-q5)
    (BaseMotion opt-q6 opt-bt67 opt-q7)
    (BaseMotion opt-q6 opt-bt68 opt-q8)
    (BaseMotion opt-q6 opt-bt69 opt-q9)
    (BaseMotion opt-q6 opt-bt70 opt-q10)
    (BaseMotion opt-q7 opt-bt71 q0)
    (BaseMotion opt-q7 opt-bt72 opt-q1)
    (BaseMotion opt-q7 opt-bt73 opt-q2)
    (BaseMotion opt-q7 opt-bt74 opt-q3)
    (BaseMotion opt-q7 opt-bt75 opt-q4)
    (BaseMotion opt-q7 opt-bt76 opt-q5)
    (BaseMotion opt-q7 opt-bt77 opt-q6)
    (BaseMotion opt-q7 opt-bt78 opt-q8)
    (BaseMotion opt-q7 opt-bt79 opt-q9)
    (BaseMotion opt-q7 opt-bt80 opt-q10)
    (BaseMotion opt-q8 opt-bt81 q0)
    (BaseMotion opt-q8 opt-bt82 opt-q1)
    (BaseMotion opt-q8 opt-bt83 opt-q2)
    (BaseMotion opt-q8 opt-bt84 opt-q3)
    (BaseMotion opt-q8 opt-bt85 opt-q4)
    (BaseMotion opt-q8 opt-bt86 opt-q5)
    (BaseMotion opt-q8 opt-bt87 opt-q6)
    (BaseMotion opt-q8 opt-bt88 opt-q7)
    (BaseMotion opt-q8 opt-bt89 opt-q9)
    (BaseMotion opt-q8 opt-bt90 opt-q10)
    (BaseMotion opt-q9 opt-bt91 q0)
    (BaseMotion opt-q9 opt-bt92 opt-q1)
    (BaseMotion opt-q9 opt-bt93 opt-q2)
    (BaseMotion opt-q9 opt-bt94 opt-q3)
    (BaseMotion opt-q9 opt-bt95 opt-q4)
    (BaseMotion opt-q9 opt-bt96 opt-q5)
    (BaseMotion opt-q9 opt-bt97 opt-q6)
    (BaseMotion opt-q9 opt-bt98 opt-q7)
    (BaseMotion opt-q9 opt-bt99 opt-q8)
    (BaseMotion opt-q9 opt-bt100 opt-q10)
    (BaseMotion opt-q10 opt-bt101 q0)
    (BaseMotion opt-q10 opt-bt102 opt-q1)
    (BaseMotion opt-q10 opt-bt103 opt-q2)
    (BaseMotion opt-q10 opt-bt104 opt-q3)
    (BaseMotion opt-q10 opt-bt105 opt-q4)
    (BaseMotion opt-q10 opt-bt106 opt-q5)
    (BaseMotion opt-q10 opt-bt107 opt-q6)
    (BaseMotion opt-q10 opt-bt108 opt-q7)
    (BaseMotion opt-q10 opt-bt109 opt-q8)
    (BaseMotion opt-q10 opt-bt110 opt-q9)
  )
  (:goal (In chicken-leg pot-body)))
