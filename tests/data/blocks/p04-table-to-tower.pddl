; a on b, c on the table -> c on a: pick-up, stack.
(define (problem blocks-table-to-tower)
  (:domain blocks)
  (:objects a b c - block)
  (:init (handempty) (on a b) (ontable b) (ontable c) (clear a) (clear c))
  (:goal (on c a)))
