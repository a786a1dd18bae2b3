btmc: 1
name: corpus-base
conditions:
  a: A
  b: B
  c: C
constraints:
  - a -> !c
goals: [a]
actions:
  get_a:
    <<: &slow {pre: [b], duration: 7, label: Slow}
    label: Get A
    post: [a]
    effects: ['!c']
    changes: [c]
    duration: 2
  get_b:
    <<: *slow
    pre: []
    post: [b]
disturbances:
  lose_b:
    when: b & !a
    effect: ['!b']
