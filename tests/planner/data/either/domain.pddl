; A small delivery domain typed as IPC domains write it, for the tests of `either` types and of
; types with two parents (planner/pddl/model.hpp): written for explica's tests.
;   hub  - (either depot airport)    a hub is a depot and an airport
;   port - depot, port - airport     listed twice: a port is both too
;   base - (either depot airport)    a constant of an either type belongs to both
(define (domain either-delivery)
  (:requirements :strips :typing)
  (:types truck plane - vehicle
          depot airport - place
          hub - (either depot airport)
          port - depot
          port - airport
          parcel letter - item)
  (:constants base - (either depot airport))
  (:predicates (at ?x - (either vehicle item) ?p - place)
               (in ?i - item ?v - vehicle)
               (road ?a ?b - depot)
               (runway ?a - airport)
               (inspected ?v - vehicle ?p - place)
               (fuelled ?p - airport)
               (parked ?t - truck)
               (hangared ?p - plane))
  (:action drive
    :parameters (?t - truck ?a ?b - depot)
    :precondition (and (at ?t ?a) (road ?a ?b))
    :effect (and (not (at ?t ?a)) (at ?t ?b)))
  (:action fly
    :parameters (?p - plane ?a ?b - airport)
    :precondition (and (at ?p ?a) (runway ?b))
    :effect (and (not (at ?p ?a)) (at ?p ?b)))
  (:action load
    :parameters (?i - item ?v - (either truck plane) ?p - place)
    :precondition (and (at ?i ?p) (at ?v ?p))
    :effect (and (not (at ?i ?p)) (in ?i ?v)))
  (:action unload
    :parameters (?i - item ?v - (either truck plane) ?p - place)
    :precondition (and (in ?i ?v) (at ?v ?p))
    :effect (and (not (in ?i ?v)) (at ?i ?p)))
  ; Parameterless of preconditions, so their ground operators are exactly the typed bindings.
  (:action inspect
    :parameters (?v - (either truck plane) ?p - (either depot airport))
    :precondition ()
    :effect (inspected ?v ?p))
  (:action refuel
    :parameters (?p - airport)
    :precondition ()
    :effect (fuelled ?p))
  (:action park
    :parameters (?t - truck)
    :precondition ()
    :effect (parked ?t))
  (:action hangar
    :parameters (?p - plane)
    :precondition ()
    :effect (hangared ?p)))
