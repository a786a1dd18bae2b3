; Two blocks on the table; goal: a on b.
(define (problem blocks-2)
  (:domain blocksworld)
  (:objects a b - block)
  (:init (clear a) (clear b) (ontable a) (ontable b) (handempty))
  (:goal (and (on a b))))
