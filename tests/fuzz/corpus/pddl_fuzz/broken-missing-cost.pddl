(define (domain d) (:requirements :strips :action-costs)
  (:predicates (p ?x) (q ?x))
  (:functions (total-cost) - number (f ?x) - number)
  (:action a :parameters (?x) :precondition (p ?x) :effect (and (q ?x) (increase (total-cost) (f ?x)))))
;; ==== problem ====
(define (problem x) (:domain d) (:objects o1 o2) (:init (p o1) (p o2) (= (f o1) 2)) (:goal (q o2)))
