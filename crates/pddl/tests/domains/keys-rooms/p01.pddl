; r1 - r2 -x- r3 -x- r4: key k1 (in r1) opens r2/r3, key k2 (in r3) opens r3/r4; one hand.
(define (problem keys-4) (:domain keys-rooms)
  (:objects r1 r2 r3 r4 - room k1 k2 - key)
  (:init (at r1) (adj r1 r2) (adj r2 r1) (adj r2 r3) (adj r3 r2) (adj r3 r4) (adj r4 r3)
         (locked r2 r3) (locked r3 r2) (locked r3 r4) (locked r4 r3)
         (opens k1 r2 r3) (opens k1 r3 r2) (opens k2 r3 r4) (opens k2 r4 r3)
         (key-at k1 r1) (key-at k2 r3))
  (:goal (and (at r4) (has k2))))
