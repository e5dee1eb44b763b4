; The navigation part of world/asp/domain.lp as PDDL, for comparing planners: the robot's
; location and where it stands (a room's centre, facing a door, beside a door after going
; through it), doors open or closed, elevators called up or down. Action costs are the ASP
; domain's, in deciseconds, written into each problem. With a full battery the battery never
; binds on these goals, so it is left out.
(define (domain bwi-navigation)
  (:requirements :typing :action-costs)
  (:types room door point elevator floor direction)
  (:predicates
    (at ?r - room) (standing ?p - point)
    (hasdoor ?r - room ?d - door) (dooracc ?r1 - room ?d - door ?r2 - room)
    (facepoint ?d - door ?p - point) (besidepoint ?d - door ?p - point) (centre ?r - room ?p - point)
    (open ?d - door) (closed ?d - door) (openable ?d - door) (elevator-door ?d - door) (plain-door ?d - door)
    (landing ?r - room) (stop ?e - elevator ?f - floor ?r - room ?d - door)
    (goes ?e - elevator ?f - floor ?dir - direction) (heading ?f1 - floor ?f2 - floor ?dir - direction)
    (called ?e - elevator ?dir - direction) (approach-side ?d - door ?r1 - room ?r2 - room)
    (enterable ?r1 - room ?r2 - room))
  (:functions (total-cost) - number
              (approach-cost ?d - door ?r - room ?p - point) - number
              (enter-cost ?r2 - room ?r1 - room ?p - point) - number
              (gothrough-cost) (opendoor-cost) (callelevator-cost) (changefloor-cost) - number)

  (:action approach
    :parameters (?d - door ?r - room ?p - point ?f - point)
    :precondition (and (at ?r) (hasdoor ?r ?d) (standing ?p) (facepoint ?d ?f))
    :effect (and (not (standing ?p)) (standing ?f) (increase (total-cost) (approach-cost ?d ?r ?p))))

  ; a door of a location joined to this one without a door: the robot ends up on its side
  (:action approach-across
    :parameters (?d - door ?r1 - room ?r2 - room ?p - point ?f - point)
    :precondition (and (at ?r1) (approach-side ?d ?r1 ?r2) (standing ?p) (facepoint ?d ?f))
    :effect (and (not (at ?r1)) (at ?r2) (not (standing ?p)) (standing ?f)
                 (increase (total-cost) (approach-cost ?d ?r1 ?p))))

  ; into a location joined to this one without a door, to its centre
  (:action enter
    :parameters (?r1 - room ?r2 - room ?p - point ?c - point)
    :precondition (and (at ?r1) (enterable ?r1 ?r2) (standing ?p) (centre ?r2 ?c))
    :effect (and (not (at ?r1)) (at ?r2) (not (standing ?p)) (standing ?c)
                 (increase (total-cost) (enter-cost ?r2 ?r1 ?p))))

  (:action gothrough
    :parameters (?d - door ?r1 - room ?r2 - room ?f - point ?b - point)
    :precondition (and (at ?r1) (dooracc ?r1 ?d ?r2) (standing ?f) (facepoint ?d ?f) (besidepoint ?d ?b)
                       (open ?d) (plain-door ?d))
    :effect (and (not (at ?r1)) (at ?r2) (not (standing ?f)) (standing ?b) (increase (total-cost) (gothrough-cost))))

  ; elevator doors close behind the robot
  (:action gothrough-elevator
    :parameters (?d - door ?r1 - room ?r2 - room ?f - point ?b - point)
    :precondition (and (at ?r1) (dooracc ?r1 ?d ?r2) (standing ?f) (facepoint ?d ?f) (besidepoint ?d ?b)
                       (open ?d) (elevator-door ?d))
    :effect (and (not (at ?r1)) (at ?r2) (not (standing ?f)) (standing ?b) (not (open ?d)) (closed ?d)
                 (increase (total-cost) (gothrough-cost))))

  (:action opendoor
    :parameters (?d - door ?f - point)
    :precondition (and (standing ?f) (facepoint ?d ?f) (closed ?d) (openable ?d))
    :effect (and (open ?d) (not (closed ?d)) (increase (total-cost) (opendoor-cost))))

  (:action callelevator
    :parameters (?e - elevator ?dir - direction ?fl - floor ?cab - room ?d - door ?f - point ?r - room)
    :precondition (and (at ?r) (landing ?r) (standing ?f) (facepoint ?d ?f) (stop ?e ?fl ?cab ?d)
                       (goes ?e ?fl ?dir) (closed ?d))
    :effect (and (open ?d) (not (closed ?d)) (called ?e ?dir) (increase (total-cost) (callelevator-cost))))

  (:action changefloor
    :parameters (?e - elevator ?f1 - floor ?f2 - floor ?r1 - room ?r2 - room ?d1 - door ?d2 - door
                 ?dir - direction ?p - point ?c - point)
    :precondition (and (at ?r1) (stop ?e ?f1 ?r1 ?d1) (stop ?e ?f2 ?r2 ?d2) (heading ?f1 ?f2 ?dir) (called ?e ?dir)
                       (standing ?p) (centre ?r2 ?c))
    :effect (and (not (at ?r1)) (at ?r2) (not (standing ?p)) (standing ?c) (open ?d2) (not (closed ?d2))
                 (not (called ?e ?dir)) (increase (total-cost) (changefloor-cost)))))
