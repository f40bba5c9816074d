(define (domain move)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types room - object ball)
  (:constants hall - room)
  (:predicates (at ?r - room) (visited ?r - room) (door ?a ?b - room) (carry ?b - ball))
  (:action go
    :parameters (?from ?to - room)
    :precondition (and (at ?from) (door ?from ?to) (not (= ?from ?to)) (not (visited ?to)))
    :effect (and (not (at ?from)) (at ?to) (visited ?to)))
  (:action grab
    :parameters (?b - ball ?r - room)
    :precondition (and (at ?r) (not (carry ?b)))
    :effect (carry ?b)))
;; ==== problem ====
(define (problem move-1) (:domain move)
  (:objects kitchen bath - room b1 - ball)
  (:init (at hall) (door hall kitchen) (door kitchen bath) (door bath hall))
  (:goal (and (visited bath) (carry b1) (not (at kitchen)))))
