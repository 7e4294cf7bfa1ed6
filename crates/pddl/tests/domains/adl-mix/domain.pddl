; Disjunctive, existential, universal and implication preconditions in one small domain:
; paint tiles; a tile may be painted when a neighbour is painted or it is a seed tile, and
; "finish" needs every tile painted.
(define (domain adl-mix)
  (:requirements :adl)
  (:types tile)
  (:predicates (painted ?t - tile) (seed ?t - tile) (next ?a ?b - tile) (done) (broken ?t - tile))
  (:action paint :parameters (?t - tile)
    :precondition (and (not (painted ?t))
                       (or (seed ?t) (exists (?n - tile) (and (next ?n ?t) (painted ?n))))
                       (imply (broken ?t) (exists (?n - tile) (and (next ?t ?n) (painted ?n)))))
    :effect (painted ?t))
  (:action finish :parameters ()
    :precondition (forall (?t - tile) (painted ?t))
    :effect (done)))
