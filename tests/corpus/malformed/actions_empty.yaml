btmc: 1
name: corpus-base
conditions:
  a: A
  b: B
  c: C
constraints:
  - a -> !c
goals: [a]
actions: {}
disturbances:
  lose_b:
    when: b & !a
    effect: ['!b']
