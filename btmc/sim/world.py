"""The Pymunk world every simulation runs in, and the registries that bind it.

A world is a 2-D :class:`pymunk.Space` (top view, no gravity) with a robot:
a *dynamic* circle body that is velocity-controlled (each physics substep its
velocity moves towards the commanded one under an acceleration limit, so
walls and the door still stop it).  On top of this generic part a world
module (:mod:`btmc.sim.worlds.pick_place`) adds its entities and registers
three kinds of named functions, which is all a model's ``simulation:``
binding may name (docs/simulation.md):

* **predicates** ``f(world, **args) -> bool``: a condition of the model as a
  predicate on the continuous state (Definition 5 of the paper: a condition's
  success region ``S_j`` is a set of continuous states);
* **controllers**: classes whose instances drive the robot while the action
  node is selected (``f_i`` of Definition 1);
* **events** ``f(world, **args) -> bool``: the continuous version of a
  disturbance (an object slips, a door closes); they return False when they
  cannot apply in the current configuration.

The planner is deliberately simple and honest: a visibility graph over the
world's waypoints (the two sides of each doorway), an edge being free when a
swept-circle segment query against walls and door hits nothing.  A *free
path* condition is exactly "this planner finds a path".
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from typing import Callable

import pymunk

# Collision categories (pymunk.ShapeFilter bits).
WALL, DOOR, ROBOT, OBJECT = 1, 2, 4, 8
OBSTACLES = WALL | DOOR
NO_COLLISION = pymunk.ShapeFilter(categories=0, mask=0)

REQUIRED = object()


# ---------------------------------------------------------------------------
# Registries of named world functions
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Param:
    """One argument of a world function: ``kind`` is ``number``,
    ``positive``, ``bool``, ``choice`` (one of ``choices``), ``point``
    (``[x, y]``), ``rect`` (``[x0, y0, x1, y1]``) or ``rects`` (a list of
    rects); ``nullable`` accepts ``null``."""

    kind: str
    default: object = REQUIRED
    choices: tuple = ()
    nullable: bool = False
    help: str = ""


@dataclass(frozen=True)
class Entry:
    """A registered predicate, controller or event."""

    name: str
    fn: Callable
    params: dict
    doc: str


@dataclass
class Registry:
    """The named functions a world offers to bindings."""

    predicates: dict = field(default_factory=dict)
    controllers: dict = field(default_factory=dict)
    events: dict = field(default_factory=dict)

    def _register(self, table: dict, name: str, params: dict):
        def deco(fn):
            doc = (fn.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
            table[name] = Entry(name, fn, params, " ".join(doc.split()))
            return fn
        return deco

    def predicate(self, name: str, **params: Param):
        return self._register(self.predicates, name, params)

    def controller(self, name: str, **params: Param):
        return self._register(self.controllers, name, params)

    def event(self, name: str, **params: Param):
        return self._register(self.events, name, params)

    def table(self, kind: str) -> dict:
        return {"predicate": self.predicates, "controller": self.controllers,
                "event": self.events}[kind]


# ---------------------------------------------------------------------------
# Geometry helpers (plain geometry: no Poly, whose convex hull would lie)
# ---------------------------------------------------------------------------

def dist(a, b) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def in_rect(p, r, margin: float = 0.0) -> bool:
    """``p`` inside rect ``(x0, y0, x1, y1)`` shrunk by ``margin``."""
    return r[0] + margin <= p[0] <= r[2] - margin and r[1] + margin <= p[1] <= r[3] - margin


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


def limit(vx: float, vy: float, vmax: float) -> tuple[float, float]:
    n = math.hypot(vx, vy)
    if n > vmax > 0:
        return vx * vmax / n, vy * vmax / n
    return vx, vy


def rounded(x: float, nd: int = 3) -> float:
    """A float for the trace: rounded, and never ``-0.0``."""
    v = round(float(x), nd)
    return 0.0 if v == 0 else v


# ---------------------------------------------------------------------------
# Controllers
# ---------------------------------------------------------------------------

class Controller:
    """An action's continuous controller ``f_i`` (Definition 1).  It runs
    while its action node is selected: :meth:`on_tick` once per BT tick
    (planning, decisions), :meth:`on_substep` every physics substep
    (P-control, timers).  A new instance starts each time the node is
    selected anew (after another node, a completion or a disturbance)."""

    def __init__(self, world, **args):
        self.args = args
        self.timer = 0.0

    def on_tick(self, world) -> None:
        pass

    def on_substep(self, world, h: float) -> None:
        world.stop()


# ---------------------------------------------------------------------------
# The world
# ---------------------------------------------------------------------------

class World:
    """A Pymunk space with a velocity-controlled robot (Definition 1: the
    state ``x`` the tree is ticked on, ``x_{k+1} = f_i(x_k)``).

    Subclasses add entities and call :meth:`add_wall`; controllers write
    :attr:`cmd` (the commanded velocity) and :attr:`heading_cmd` every
    substep, :meth:`step` advances physics.
    """

    robot_radius = 0.3
    robot_mass = 20.0
    accel = 3.0            # m/s^2, the velocity controller's acceleration limit
    turn_gain = 6.0        # rad/s per rad of heading error
    turn_max = 6.0         # rad/s
    query_radius = 0.2     # swept radius of the planner's segment queries
    waypoint_tol = 0.25    # m: a waypoint counts as reached within this
    dt = 1.0               # s: the BT tick period (set by the loop)

    def __init__(self):
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.damping = 0.05      # loose objects come to rest quickly (floor friction)
        self.robot = pymunk.Body(self.robot_mass,
                                 pymunk.moment_for_circle(self.robot_mass, 0, self.robot_radius))
        self.robot_shape = pymunk.Circle(self.robot, self.robot_radius)
        self.robot_shape.filter = pymunk.ShapeFilter(group=1, categories=ROBOT)
        self.robot_shape.friction = 0.0
        self.space.add(self.robot, self.robot_shape)
        self.cmd = (0.0, 0.0)
        self.heading_cmd: float | None = None
        self.waypoints: list[tuple[float, float]] = []
        self.walls: list[pymunk.Segment] = []
        self._clear_cache: dict = {}

    # -- building ---------------------------------------------------------
    def add_wall(self, a, b, radius: float = 0.05, category: int = WALL) -> pymunk.Segment:
        seg = pymunk.Segment(self.space.static_body, a, b, radius)
        seg.filter = pymunk.ShapeFilter(categories=category)
        seg.friction = 0.0
        self.space.add(seg)
        if category == WALL:
            self.walls.append(seg)
        return seg

    # -- the robot ---------------------------------------------------------
    @property
    def robot_pos(self) -> tuple[float, float]:
        p = self.robot.position
        return (p.x, p.y)

    def place_robot(self, x: float, y: float, heading: float = 0.0) -> None:
        self.robot.position = (x, y)
        self.robot.angle = heading
        self.robot.velocity = (0.0, 0.0)
        self.robot.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.robot)
        self.cmd, self.heading_cmd = (0.0, 0.0), None
        self._clear_cache.clear()

    def stop(self) -> None:
        self.cmd = (0.0, 0.0)

    def drive_towards(self, target, speed: float, gain: float = 3.0, stop_at: float = 0.0,
                      final: bool = True) -> float:
        """P-control with a speed limit: command a velocity towards ``target``
        (stopping ``stop_at`` short of it when ``final``); face the motion.
        Returns the remaining distance."""
        x, y = self.robot_pos
        dx, dy = target[0] - x, target[1] - y
        d = math.hypot(dx, dy)
        if d < 1e-9:
            self.cmd = (0.0, 0.0)
            return 0.0
        v = speed if not final else min(speed, gain * max(0.0, d - stop_at))
        self.cmd = (dx / d * v, dy / d * v)
        self.heading_cmd = math.atan2(dy, dx)
        return d

    def follow(self, path, speed: float, stop_at: float = 0.0) -> float:
        """Drive along ``path`` (a list of points, the last the target):
        waypoints are passed at full speed, the last approached under
        P-control.  Returns the distance to the current waypoint."""
        if not path:
            self.cmd = (0.0, 0.0)
            return 0.0
        while len(path) > 1 and dist(self.robot_pos, path[0]) < self.waypoint_tol:
            path.pop(0)
        return self.drive_towards(path[0], speed, stop_at=stop_at if len(path) == 1 else 0.0,
                                  final=len(path) == 1)

    def _apply_commands(self, h: float) -> None:
        v = self.robot.velocity
        dvx, dvy = limit(self.cmd[0] - v.x, self.cmd[1] - v.y, self.accel * h)
        self.robot.velocity = (v.x + dvx, v.y + dvy)
        if self.heading_cmd is None:
            self.robot.angular_velocity = 0.0
        else:
            err = wrap_angle(self.heading_cmd - self.robot.angle)
            self.robot.angular_velocity = clamp(self.turn_gain * err, -self.turn_max, self.turn_max)

    def step(self, h: float) -> None:
        """One physics substep of ``h`` seconds."""
        self._apply_commands(h)
        self.before_step(h)
        self.space.step(h)
        self.after_step(h)
        self._clear_cache.clear()

    def before_step(self, h: float) -> None:
        """Hook: other agents' kinematics."""

    def after_step(self, h: float) -> None:
        """Hook: timers, deliveries."""

    # -- the planner -------------------------------------------------------
    def clear(self, a, b) -> bool:
        """No wall or door within :attr:`query_radius` of segment ``a-b``."""
        key = (a, b)
        hit = self._clear_cache.get(key)
        if hit is None:
            q = pymunk.ShapeFilter(mask=OBSTACLES)
            hit = self.space.segment_query_first(a, b, self.query_radius, q) is None
            self._clear_cache[key] = hit
        return hit

    def plan(self, start, goal) -> list[tuple[float, float]] | None:
        """Shortest path ``start -> waypoints... -> goal`` in the visibility
        graph over :attr:`waypoints` (edges checked with :meth:`clear`), as
        the list of points after ``start``; ``None`` when there is none."""
        start, goal = tuple(start), tuple(goal)
        if self.clear(start, goal):
            return [goal]
        nodes = [start] + list(self.waypoints) + [goal]
        n, target = len(nodes), len(nodes) - 1
        best = {0: 0.0}
        prev: dict[int, int] = {}
        heap = [(0.0, 0)]
        done = set()
        while heap:
            d, i = heapq.heappop(heap)
            if i in done:
                continue
            if i == target:
                out, j = [], i
                while j != 0:
                    out.append(nodes[j])
                    j = prev[j]
                return out[::-1]
            done.add(i)
            for j in range(1, n):
                if j in done or j == i:
                    continue
                nd = d + dist(nodes[i], nodes[j])
                if nd < best.get(j, math.inf) and self.clear(nodes[i], nodes[j]):
                    best[j], prev[j] = nd, i
                    heapq.heappush(heap, (nd, j))
        return None

    def obstacle_clearance(self, p) -> float:
        """Distance from ``p`` to the nearest wall or door surface."""
        q = pymunk.ShapeFilter(mask=OBSTACLES)
        info = self.space.point_query_nearest(tuple(p), 100.0, q)
        return math.inf if info is None else info.distance

    # -- what a world module provides --------------------------------------
    def configure(self, config: dict) -> None:           # pragma: no cover - abstract
        raise NotImplementedError

    def sample(self, rng) -> dict:                         # pragma: no cover - abstract
        raise NotImplementedError

    def trail_point(self):
        """A second point whose path the PNG draws (an object), or None."""
        return None

    def data(self) -> dict:
        """Measured quantities recorded in the trace (``steps[i].world``)."""
        x, y = self.robot_pos
        return {"robot": [rounded(x), rounded(y), rounded(wrap_angle(self.robot.angle))]}

    def scene(self) -> list[tuple]:
        """Static drawing primitives (see :mod:`btmc.sim.draw`)."""
        return []

    def dynamic(self) -> list[tuple]:
        """Drawing primitives of the moving parts, now."""
        return []
