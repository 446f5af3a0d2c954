; Written for GRAIL's tests: seven parameters constrained only by a fluent (link, which walk deletes),
; over 15 objects: 15^7 = 170,859,375 bindings to a grounder that binds them over the object product.
(define (domain fluent-chain)
  (:requirements :strips)
  (:predicates (link ?a ?b) (reached ?x))
  (:action walk
    :parameters (?a ?b ?c ?d ?e ?f ?g)
    :precondition (and (link ?a ?b) (link ?b ?c) (link ?c ?d) (link ?d ?e) (link ?e ?f) (link ?f ?g))
    :effect (and (reached ?g) (not (link ?a ?b))))
)
