(define (domain d) (:requirements :strips :typing :conditional-effects)
  (:types t)
  (:predicates (p ?x - t))
  (:action a :parameters (?x - u) :precondition (and (p ?x) (r ?x)) :effect (when (p ?x) (not (p ?x)))))
;; ==== problem ====
(define (problem x) (:domain e) (:objects o - w) (:init (p z) (= (cost) 1)) (:goal (or (p o))))
