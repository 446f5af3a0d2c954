; a on b, c on d -> a on c: unstack, stack.
(define (problem blocks-tower-to-tower)
  (:domain blocks)
  (:objects a b c d - block)
  (:init (handempty) (on a b) (ontable b) (on c d) (ontable d) (clear a) (clear c))
  (:goal (on a c)))
