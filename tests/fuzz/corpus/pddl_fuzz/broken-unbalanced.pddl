(define (domain d) (:requirements :strips)
  (:predicates (p ?x)
  (:action a :parameters (?x) :precondition (p ?x) :effect (not (p ?x)))
;; ==== problem ====
(define (problem x) (:domain d) (:objects o) (:init (p o)) (:goal (p o))
