; A one-dimensional pick-and-place world for testing the solver: blocks of width 1 on a line,
; a robot that must drive to a block's position to pick or place it.
(define (domain line)
  (:requirements :strips :equality :negative-preconditions :derived-predicates :existential-preconditions)
  (:predicates (Block ?b) (Region ?r) (Pose ?b ?p) (Contained ?b ?p ?r) (AtPose ?b ?p)
               (HandEmpty) (Holding ?b) (CFree ?b ?p ?b2 ?p2) (In ?b ?r) (Unsafe ?b ?p)
               (Conf ?q) (AtConf ?q) (Motion ?q1 ?t ?q2) (Kin ?b ?p ?q) (CanMove))
  (:action move
    :parameters (?q1 ?q2 ?t)
    :precondition (and (CanMove) (AtConf ?q1) (Motion ?q1 ?t ?q2) (not (= ?q1 ?q2)))
    :effect (and (AtConf ?q2) (not (AtConf ?q1)) (not (CanMove))))
  (:action pick
    :parameters (?b ?p ?q)
    :precondition (and (Kin ?b ?p ?q) (AtConf ?q) (AtPose ?b ?p) (HandEmpty))
    :effect (and (Holding ?b) (CanMove) (not (AtPose ?b ?p)) (not (HandEmpty))))
  (:action place
    :parameters (?b ?p ?r ?q)
    :precondition (and (Kin ?b ?p ?q) (AtConf ?q) (Contained ?b ?p ?r) (Holding ?b)
                       (not (Unsafe ?b ?p)))
    :effect (and (AtPose ?b ?p) (HandEmpty) (CanMove) (not (Holding ?b))))
  (:derived (In ?b ?r) (exists (?p) (and (Contained ?b ?p ?r) (AtPose ?b ?p))))
  (:derived (Unsafe ?b ?p)
    (exists (?b2 ?p2) (and (Pose ?b ?p) (Block ?b2) (AtPose ?b2 ?p2) (not (= ?b ?b2))
                           (not (CFree ?b ?p ?b2 ?p2)))))
)
