; Two cities, one plane, two trucks, two packages.
(define (problem log-2) (:domain logistics)
  (:objects apn1 apn2 - airport pos1 pos2 - location cit1 cit2 - city
            tru1 tru2 - truck apn - airplane obj1 obj2 - package)
  (:init (in-city apn1 cit1) (in-city pos1 cit1) (in-city apn2 cit2) (in-city pos2 cit2)
         (at apn apn1) (at tru1 pos1) (at tru2 pos2) (at obj1 pos1) (at obj2 pos2))
  (:goal (and (at obj1 pos2) (at obj2 pos1))))
