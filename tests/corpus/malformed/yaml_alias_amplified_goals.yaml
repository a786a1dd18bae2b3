btmc: 1
name: corpus-base
simulation:
  l0: &l0 [x, x, x, x, x, x, x, x, x]
  l1: &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0]
  l2: &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1]
  l3: &l3 [*l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2]
  l4: &l4 [*l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3]
conditions:
  a: A
  b: B
  c: C
constraints:
  - a -> !c
goals: *l4
actions:
  get_a:
    label: Get A
    pre: [b]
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
