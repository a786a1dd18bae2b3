"""Random models for differential tests (hypothesis strategies).

Covers every feature of the format: constraints with every operator,
negative literals, effects, changes, durations 1-3, disturbances, recursion
in the action library (an action needing what an ancestor achieves), dead
nodes and deadlocks (constraints that completions cannot satisfy under the
strict frame rule).  ``to_yaml`` writes a generated model as a model file, so
a failing example can be saved as a regression test.
"""

from __future__ import annotations

from hypothesis import strategies as st

from btmc.formula import And, Iff, Implies, Lit, Not, Or, Var, to_text
from btmc.model import Action, Constraint, Disturbance, Model


def _formula(names, depth):
    leaf = st.sampled_from(names).map(Var)
    if depth == 0:
        return leaf
    sub = _formula(names, depth - 1)
    return st.one_of(
        leaf,
        sub.map(Not),
        st.lists(sub, min_size=2, max_size=3).map(And),
        st.lists(sub, min_size=2, max_size=3).map(Or),
        st.tuples(sub, sub).map(lambda p: Implies(*p)),
        st.tuples(sub, sub).map(lambda p: Iff(*p)),
    )


def _lits(names, min_size, max_size):
    return st.lists(st.tuples(st.sampled_from(names), st.booleans()), min_size=min_size,
                    max_size=max_size, unique_by=lambda t: t[0]).map(
        lambda xs: tuple(Lit(c, p) for c, p in xs))


@st.composite
def models(draw, max_conditions=8, max_actions=6, disturbances=True):
    n = draw(st.integers(2, max_conditions))
    names = ["c%d" % i for i in range(n)]
    constraints = tuple(Constraint(to_text(f), f, 10 + i) for i, f in
                        enumerate(draw(st.lists(_formula(names, 2), max_size=3))))
    actions = []
    for i in range(draw(st.integers(1, max_actions))):
        pre = draw(_lits(names, 0, 3))
        forced = draw(_lits(names, 1, 3))
        n_post = draw(st.integers(1, len(forced)))
        post, effects = forced[:n_post], forced[n_post:]
        changes = tuple(draw(st.lists(st.sampled_from(names), max_size=3, unique=True)))
        actions.append(Action("a%d" % i, "A%d" % i, pre, post, effects, changes,
                              draw(st.integers(1, 3)), 20 + i))
    goals = draw(_lits(names, 1, 3))
    dist = ()
    if disturbances:
        dist = tuple(Disturbance("e%d" % i, to_text(f), f, eff, 40 + i) for i, (f, eff) in enumerate(
            draw(st.lists(st.tuples(_formula(names, 1), _lits(names, 1, 2)), max_size=2))))
    return Model(name="random", conditions={c: c.upper() for c in names}, goals=goals,
                 actions=tuple(actions), constraints=constraints, disturbances=dist,
                 path="<random>")


def to_yaml(model: Model) -> str:
    """The model as a model file (format version 1)."""
    def lits(xs):
        return "[" + ", ".join("'%s'" % str(l) for l in xs) + "]"
    out = ["btmc: 1", "name: %s" % model.name, "conditions:"]
    out += ["  %s: %s" % (c, label) for c, label in model.conditions.items()]
    if model.constraints:
        out.append("constraints:")
        out += ["  - '%s'" % c.text for c in model.constraints]
    out.append("goals: %s" % lits(model.goals))
    out.append("actions:")
    for a in model.actions:
        out += ["  %s:" % a.id, "    label: %s" % a.label, "    pre: %s" % lits(a.pre),
                "    post: %s" % lits(a.post), "    effects: %s" % lits(a.effects),
                "    changes: [%s]" % ", ".join(a.changes), "    duration: %d" % a.duration]
    if model.disturbances:
        out.append("disturbances:")
        for e in model.disturbances:
            out += ["  %s:" % e.id, "    when: '%s'" % e.when_text, "    effect: %s" % lits(e.effect)]
    return "\n".join(out) + "\n"


@st.composite
def chained_models(draw, max_conditions=8, max_actions=6):
    """Models biased towards deep backward chaining: every goal and most
    preconditions are objectives of some action (so the trees have options,
    left siblings, ACCs and recursion), with constraints, effects, changes and
    disturbances drawn as in :func:`models`."""
    base = draw(models(max_conditions, max_actions))
    names = list(base.conditions)
    posts = [a.post[0] for a in base.actions]
    goals = tuple(draw(st.lists(st.sampled_from(posts), min_size=1, max_size=2, unique=True)))
    actions = []
    for a in base.actions:
        extra = draw(st.lists(st.sampled_from(posts), max_size=2, unique=True))
        pre = tuple(dict.fromkeys(a.pre + tuple(l for l in extra if l.cond not in {x.cond for x in a.post})))
        pre = tuple(l for l in pre if l.negated() not in pre)
        actions.append(Action(a.id, a.label, pre, a.post, a.effects, a.changes, a.duration, a.line))
    return Model(name="chained", conditions=base.conditions, goals=goals, actions=tuple(actions),
                 constraints=base.constraints, disturbances=base.disturbances, path="<random>")
