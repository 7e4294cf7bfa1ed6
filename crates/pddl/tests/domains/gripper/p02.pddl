; Eight balls from rooma to roomb: optimal length 23 (two balls per trip). One ball per
; trip takes 31 steps; the greedy first plan mixes the two.
(define (problem gripper-8) (:domain gripper-typed)
  (:objects rooma roomb - room
            ball1 ball2 ball3 ball4 ball5 ball6 ball7 ball8 - ball)
  (:init (at-robby rooma) (free left) (free right)
         (at ball1 rooma) (at ball2 rooma) (at ball3 rooma) (at ball4 rooma)
         (at ball5 rooma) (at ball6 rooma) (at ball7 rooma) (at ball8 rooma))
  (:goal (and (at ball1 roomb) (at ball2 roomb) (at ball3 roomb) (at ball4 roomb)
              (at ball5 roomb) (at ball6 roomb) (at ball7 roomb) (at ball8 roomb))))
