btmc: 1
name: bools
conditions: {'on': On, 'no': No, 'yes': Yes, 'null': Null, 'off': Off}
goals: [on, off]
actions:
  x: {pre: [no, '!yes'], post: [on]}
  y: {pre: [null], post: [off]}
