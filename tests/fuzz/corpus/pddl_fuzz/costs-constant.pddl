(define (domain c)
  (:requirements :strips :action-costs)
  (:predicates (p ?x) (q ?x))
  (:functions (total-cost) - number)
  (:action a :parameters (?x) :precondition (p ?x) :effect (and (q ?x) (increase (total-cost) 3))))
;; ==== problem ====
(define (problem c1) (:domain c) (:objects o1 o2)
  (:init (p o1) (p o2) (= (total-cost) 0))
  (:goal (and (q o1) (q o2))) (:metric minimize (total-cost)))
