; Reverse a tower of three; the goal uses the recursive derived predicate.
(define (problem towers-3) (:domain towers-axioms)
  (:objects a b c - block)
  (:init (on a b) (on b c) (on c table) (handfree))
  (:goal (and (above c a) (on b a) (on a table) (handfree))))
