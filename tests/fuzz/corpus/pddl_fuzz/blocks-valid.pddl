; Blocks world with heavy blocks (Zhang et al., ICRA 2017, Sec. V.B).  Lifting a block (pick-up,
; unstack) costs (lift-cost ?x): more for a heavy block than for a light one; put-down and stack
; cost 1.  The goal "a tower of height k" stays in STRIPS: every block on the table or in a
; stack knows its level (h1 = on the table, (next ?l ?m) orders the levels), and the zero-cost
; declare-tower needs a block at the problem's (tower-level ?l).
(define (domain heavy-blocks)
  (:requirements :strips :typing :action-costs)
  (:types block level)
  (:constants h1 - level)
  (:predicates
    (on ?x ?y - block)
    (ontable ?x - block)
    (clear ?x - block)
    (handempty)
    (holding ?x - block)
    (level-of ?x - block ?l - level)
    (next ?l ?m - level)
    (tower-level ?l - level)
    (tower-built))
  (:functions
    (total-cost) - number
    (lift-cost ?x - block) - number)

  (:action pick-up
    :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x) (not (level-of ?x h1))
                 (increase (total-cost) (lift-cost ?x))))

  (:action put-down
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (ontable ?x) (clear ?x) (handempty) (level-of ?x h1)
                 (increase (total-cost) 1)))

  (:action unstack
    :parameters (?x ?y - block ?l - level)
    :precondition (and (on ?x ?y) (clear ?x) (handempty) (level-of ?x ?l))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (clear ?x)) (not (handempty)) (not (level-of ?x ?l))
                 (increase (total-cost) (lift-cost ?x))))

  (:action stack
    :parameters (?x ?y - block ?l ?m - level)
    :precondition (and (holding ?x) (clear ?y) (level-of ?y ?l) (next ?l ?m))
    :effect (and (not (holding ?x)) (not (clear ?y)) (on ?x ?y) (clear ?x) (handempty) (level-of ?x ?m)
                 (increase (total-cost) 1)))

  (:action declare-tower
    :parameters (?x - block ?l - level)
    :precondition (and (level-of ?x ?l) (tower-level ?l))
    :effect (and (tower-built) (increase (total-cost) 0))))
;; ==== problem ====
(define (problem test-01)
  (:domain heavy-blocks)
  (:objects b1 b2 b3 - block h2 h3 - level)
  (:init
    (handempty) (tower-level h3)
    (= (total-cost) 0)
    (next h1 h2) (next h2 h3)
    (ontable b3) (level-of b3 h1) (clear b3)
    (ontable b2) (level-of b2 h1) (on b1 b2) (level-of b1 h2) (clear b1)
    (= (lift-cost b1) 1) (= (lift-cost b2) 1) (= (lift-cost b3) 4)
  )
  (:goal (tower-built))
  (:metric minimize (total-cost)))
