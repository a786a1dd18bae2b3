; The Sussman anomaly: c is on a, a and b are on the table;
; goal: a on b and b on c (neither subgoal can be achieved first and kept).
(define (problem sussman)
  (:domain blocksworld)
  (:objects a b c - block)
  (:init (on c a) (ontable a) (ontable b) (clear c) (clear b) (handempty))
  (:goal (and (on a b) (on b c))))
