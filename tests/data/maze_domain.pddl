; Reference maze domain for GRAIL's tests, in the spirit of the paper's Fig. 6A.
; Test data only: the domain GRAIL uses at run time is written by an LLM.
;
; Vocabulary (shared with the problem generator grail/pddl/maze.py and the domain prompt):
;   (at ?c)                  the robot is in cell ?c
;   (open ?c) / (blocked ?c) the cell can / cannot be entered
;   (adjacent ?from ?to ?dir) ?to is the neighbour of ?from in direction ?dir
;   (facing ?dir)            the robot faces ?dir (one of up right down left)
;
; Choice noted: as in Fig. 6A, the turns are parameter-free actions whose effect is a set of
; conditional effects over the four directions (this exercises :conditional-effects and
; :disjunctive-preconditions in the planner and the validator).
(define (domain simple_maze)
  (:requirements :strips :typing :disjunctive-preconditions :conditional-effects)
  (:types cell direction)
  (:constants up right down left - direction)
  (:predicates
    (at ?c - cell)
    (open ?c - cell)
    (blocked ?c - cell)
    (adjacent ?from - cell ?to - cell ?dir - direction)
    (facing ?dir - direction))

  ; Move one cell forward, into the open neighbour in the facing direction.
  (:action move
    :parameters (?from - cell ?to - cell ?dir - direction)
    :precondition (and (at ?from) (facing ?dir) (adjacent ?from ?to ?dir) (open ?to))
    :effect (and (at ?to) (not (at ?from))))

  ; Turn 90 degrees clockwise: up -> right -> down -> left -> up.
  (:action turnright
    :parameters ()
    :precondition (or (facing up) (facing right) (facing down) (facing left))
    :effect (and
      (when (facing up) (and (facing right) (not (facing up))))
      (when (facing right) (and (facing down) (not (facing right))))
      (when (facing down) (and (facing left) (not (facing down))))
      (when (facing left) (and (facing up) (not (facing left))))))

  ; Turn 90 degrees counter-clockwise: up -> left -> down -> right -> up.
  (:action turnleft
    :parameters ()
    :precondition (or (facing up) (facing right) (facing down) (facing left))
    :effect (and
      (when (facing up) (and (facing left) (not (facing up))))
      (when (facing left) (and (facing down) (not (facing left))))
      (when (facing down) (and (facing right) (not (facing down))))
      (when (facing right) (and (facing up) (not (facing right))))))
)
