# Mutexes of the 4-operator blocksworld (domain.pddl), for
#   btmc import pddl domain.pddl PROBLEM --mutex mutex.yaml
# Format: docs/pddl.md, "Mutex files".  Lifted atoms (on ?x ?y); distinct
# variables bind distinct blocks.
#
# Soundness: the conjunction of these formulas holds in the initial state of
# every well-formed blocksworld problem (blocks stacked in towers on the table,
# hand empty) and is an inductive invariant of the domain: every ground action
# (also (stack a a) and (unstack a a) of the naive grounding), applied in a
# state satisfying all of them and its precondition, gives a state satisfying
# all of them.  tests/test_pddl_mutex.py checks this exhaustively for 2 blocks
# and with Z3 for 3 and 4 blocks.  So no reachable state is removed; what the
# constraints remove are the states no run can reach (a block on itself, a
# held block that is clear, ...), which otherwise show up as spurious
# counterexamples.  Removing one line keeps the rest sound (each is an
# invariant), but the inductive argument needs them together.
#
# Not expressible here (it needs "for some block"): "the hand is empty or
# holds a block", "every block is on the table, on a block, or held".
constraints:
  # The hand: holding excludes an empty hand, and holds at most one block.
  - "(holding ?x) -> !(handempty)"
  - "!((holding ?x) & (holding ?y))"
  # A held block is nowhere else: not clear (pick-up and unstack delete it),
  # not on the table, not on a block, and nothing is on it.
  - "(holding ?x) -> !(clear ?x)"
  - "(holding ?x) -> !(ontable ?x)"
  - "(holding ?x) -> !(on ?x ?y)"
  - "(holding ?x) -> !(on ?y ?x)"
  # A block on the table is on no block; a block is on at most one block and
  # carries at most one block; a block with a block on it is not clear.
  - "(ontable ?x) -> !(on ?x ?y)"
  - "!((on ?x ?y) & (on ?x ?z))"
  - "!((on ?y ?x) & (on ?z ?x))"
  - "(on ?x ?y) -> !(clear ?y)"
  # No block on itself, no two-block cycle.
  - "!(on ?x ?x)"
  - "(on ?x ?y) -> !(on ?y ?x)"
