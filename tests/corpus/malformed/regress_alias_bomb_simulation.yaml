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
simulation:
  lol0: &l0 [x, x, x, x, x, x, x, x, x]
  lol1: &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0]
  lol2: &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1]
  lol3: &l3 [*l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2]
  lol4: &l4 [*l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3]
  lol5: &l5 [*l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4]
  lol6: &l6 [*l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5]
  lol7: &l7 [*l6, *l6, *l6, *l6, *l6, *l6, *l6, *l6, *l6]
  lol8: &l8 [*l7, *l7, *l7, *l7, *l7, *l7, *l7, *l7, *l7]
  lol9: &l9 [*l8, *l8, *l8, *l8, *l8, *l8, *l8, *l8, *l8]
