btmc: 1
name: corpus-base
conditions:
  a: A
  b: B   c: C
constraints:
  - a -> !c
goals: [a]
actions:
  get_a:
    label: Get A
    pre: [x]
    post: [a]
    effects: ['!c']
    changes: [c]
    duration: 2
  get_b:
    post: [b]
disturbances:
  lose_b:
    when: b & !a
    effect: ['!b']
