; a on b, c on the table -> a on c: unstack, stack.
(define (problem blocks-tower-to-block)
  (:domain blocks)
  (:objects a b c - block)
  (:init (handempty) (on a b) (ontable b) (ontable c) (clear a) (clear c))
  (:goal (on a c)))
