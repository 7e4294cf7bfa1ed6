; a->d directly costs 10; a->b->c->d costs 6 (three steps). Optimal cost 6.
(define (problem roads-4) (:domain roads)
  (:objects a b c d - city)
  (:init (at a) (road a d) (road a b) (road b c) (road c d) (road b a) (road c b) (road d c)
         (= (length a d) 10) (= (length a b) 2) (= (length b c) 2) (= (length c d) 2)
         (= (length b a) 2) (= (length c b) 2) (= (length d c) 2) (= (total-cost) 0))
  (:goal (at d))
  (:metric minimize (total-cost)))
