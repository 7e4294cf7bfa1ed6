; A line t1-t2-t3-t4 seeded at t2; t1 is broken (needs a painted neighbour on its right).
(define (problem adl-4) (:domain adl-mix)
  (:objects t1 t2 t3 t4 - tile)
  (:init (seed t2) (broken t1)
         (next t1 t2) (next t2 t1) (next t2 t3) (next t3 t2) (next t3 t4) (next t4 t3))
  (:goal (and (done) (exists (?t - tile) (and (seed ?t) (painted ?t))))))
