; Sussman-like: reverse a 3-tower. Optimal length 6.
(define (problem bw-3) (:domain bw) (:objects a b c)
  (:init (clear a) (on a b) (on b c) (ontable c) (handempty))
  (:goal (and (on c b) (on b a))))
