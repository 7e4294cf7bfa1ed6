; Bring two items from home to office, leave the briefcase at home, items out of it.
(define (problem briefcase-2) (:domain briefcase)
  (:objects home office - location paper pen - portable)
  (:init (at-b home) (at paper home) (at pen home))
  (:goal (and (at paper office) (at pen office) (at-b home)
              (forall (?p - portable) (not (in ?p))))))
