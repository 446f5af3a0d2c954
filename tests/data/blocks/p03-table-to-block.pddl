; a and b on the table -> a on b: pick-up, stack.
(define (problem blocks-table-to-block)
  (:domain blocks)
  (:objects a b - block)
  (:init (handempty) (ontable a) (ontable b) (clear a) (clear b))
  (:goal (on a b)))
