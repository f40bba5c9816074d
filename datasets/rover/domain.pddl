; The rover of Zhang et al. (ICRA 2017), Fig. 2 and Sec. V.A: a rover on a grid collects
; resources, stores them in storage areas and makes observations.  Every action costs 1 (the
; paper's data synthesis assumes uniform costs), so no :action-costs.
; Hidden goals are cells the rover must visit: navigate marks its destination (visited ?to);
; the problem's initial state marks the start cell visited.
(define (domain rover)
  (:requirements :strips :typing)
  (:types location)
  (:predicates
    (at ?l - location)                 ; the rover is at ?l
    (adjacent ?from ?to - location)    ; 4-neighbour grid cells
    (visited ?l - location)
    (resource-at ?l - location)        ; an uncollected resource lies at ?l
    (loaded)
    (unloaded)
    (storage ?l - location)            ; ?l is a storage area, holding one resource
    (storage-empty ?l - location)
    (stored ?l - location)             ; public goal: storage area ?l is non-empty
    (observation-site ?l - location)
    (observed ?l - location))          ; public goal: ?l has been observed

  (:action navigate
    :parameters (?from ?to - location)
    :precondition (and (at ?from) (adjacent ?from ?to))
    :effect (and (not (at ?from)) (at ?to) (visited ?to)))

  (:action load
    :parameters (?l - location)
    :precondition (and (at ?l) (resource-at ?l) (unloaded))
    :effect (and (not (resource-at ?l)) (not (unloaded)) (loaded)))

  (:action unload
    :parameters (?l - location)
    :precondition (and (at ?l) (loaded) (storage ?l) (storage-empty ?l))
    :effect (and (not (loaded)) (unloaded) (not (storage-empty ?l)) (stored ?l)))

  (:action observe
    :parameters (?l - location)
    :precondition (and (at ?l) (observation-site ?l))
    :effect (observed ?l)))
