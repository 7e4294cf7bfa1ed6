; Driving on roads with lengths: action costs from a static numeric function.
(define (domain roads)
  (:requirements :strips :typing :action-costs)
  (:types city)
  (:predicates (at ?c - city) (road ?a ?b - city) (visited ?c - city))
  (:functions (total-cost) - number (length ?a ?b - city) - number)
  (:action drive :parameters (?a ?b - city)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (and (at ?b) (not (at ?a)) (visited ?b) (increase (total-cost) (length ?a ?b)))))
