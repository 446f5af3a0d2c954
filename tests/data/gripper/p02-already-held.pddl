; The robot already holds ball1: move, drop (2 steps); no pick is needed.
(define (problem gripper-already-held)
  (:domain gripper)
  (:objects rooma roomb - room ball1 - ball left right - gripper)
  (:init (at-robby rooma) (carry ball1 left) (free right))
  (:goal (at ball1 roomb)))
