; The parcel goes by truck from d1 to the hub h1, then by plane to a2.  c1 is a truck and a plane.
(define (problem either-p01)
  (:domain either-delivery)
  (:objects t1 - truck
            pl1 - plane
            c1 - (either truck plane)
            d1 d2 - depot
            a1 a2 - airport
            h1 - hub
            pt1 - port
            pk1 - parcel
            l1 - letter)
  (:init (at t1 d1) (at pl1 a1) (at c1 d2) (at pk1 d1) (at l1 pt1)
         (road d1 h1) (road h1 d1) (road h1 d2) (road d2 pt1)
         (runway h1) (runway a2) (runway pt1) (runway base))
  (:goal (and (at pk1 a2))))
