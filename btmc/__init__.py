"""btmc: a model checker for backward chained Behavior Trees.

The pipeline follows the data (docs/design.md): model file (:mod:`btmc.model`)
-> tree by Algorithm 1 (:mod:`btmc.backchain`, :mod:`btmc.tree`) -> ACC and
And-Or tree (:mod:`btmc.analysis`) -> Z3 encoding (:mod:`btmc.encode`) ->
checks (:mod:`btmc.checks`) -> closed-loop engines (:mod:`btmc.mc`) -> traces
(:mod:`btmc.trace`) -> simulation and replay (:mod:`btmc.sim`).
"""

__version__ = "0.1.0"
