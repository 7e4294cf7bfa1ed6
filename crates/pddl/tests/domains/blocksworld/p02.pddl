; Two towers to one. 6 blocks.
(define (problem bw-6) (:domain bw) (:objects a b c d e f)
  (:init (clear a) (on a b) (on b c) (ontable c)
         (clear d) (on d e) (on e f) (ontable f) (handempty))
  (:goal (and (on f e) (on e d) (on d c) (on c b) (on b a))))
