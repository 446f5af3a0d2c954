; a on b -> a on the table: unstack, put-down.
(define (problem blocks-onto-table)
  (:domain blocks)
  (:objects a b - block)
  (:init (handempty) (on a b) (ontable b) (clear a))
  (:goal (ontable a)))
