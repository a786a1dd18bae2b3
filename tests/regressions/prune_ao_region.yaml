# Found by tests/test_prune.py (hypothesis): before pruned leaves kept the AO of
# the expansion they replace, --prune-dead shrank S0^AO here and assumption-1
# failed on the pruned tree while it held on the full one.
btmc: 1
name: prune-ao-region
conditions:
  c0: C0
  c1: C1
  c2: C2
  c3: C3
  c4: C4
goals: ['!c2', '!c1']
actions:
  a0:
    label: A0
    pre: ['c0']
    post: ['!c0', '!c1', '!c2']
  a1:
    label: A1
    pre: ['c2', '!c4']
    post: ['c0']
    changes: [c0, c4]
    duration: 2
  a2:
    label: A2
    post: ['!c4']
