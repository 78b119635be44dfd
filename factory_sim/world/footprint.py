"""Collisions of the robot's real body with the real obstacles, counted by pymunk.

The planner keeps the robot's centre a dilation radius away from what its LIDAR has mapped, but
the map can lag, miss or misplace an obstacle; only the true rectangle at the true pose against
the scenario's true geometry says whether the robot actually touched something.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import pymunk

from factory_sim.config.amr import AmrConfig
from factory_sim.config.scenario import ObstacleConfig
from factory_sim.world.occupancy import TOUCH_M
from factory_sim.world.space import add_obstacles

Pose = tuple[float, float, float]


def rectangle(pose: Pose, length_m: float, width_m: float) -> tuple[tuple[float, float], ...]:
    """The corners, counter-clockwise, of a `length_m` x `width_m` body (length along the
    heading) centred at `pose`."""
    x, y, heading = pose
    c, s = math.cos(heading), math.sin(heading)
    hl, hw = length_m / 2, width_m / 2
    return tuple((x + c * u - s * v, y + s * u + c * v)
                 for u, v in ((-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)))


class FootprintChecker:
    """The AMR's `length_m` x `width_m` rectangle (length along the heading), queried against a
    space of static obstacles such as `scenario_space`.

    `step` counts collision episodes: entering contact counts once however many 40 ms steps the
    contact lasts, so a robot scraping along a wall is one collision, not dozens.
    """

    def __init__(self, space: pymunk.Space, amr_cfg: AmrConfig) -> None:
        self._space = space
        self._body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self._shape = pymunk.Poly(self._body,
                                  rectangle((0.0, 0.0, 0.0), amr_cfg.length_m, amr_cfg.width_m))
        self._touching = False
        self.collisions = 0

    def hits(self, pose: Pose) -> bool:
        """Whether the footprint at `pose` (x, y, heading rad) overlaps any obstacle."""
        return bool(self._query(pose))

    def overlaps(self, pose: Pose) -> dict[pymunk.Shape, float]:
        """The obstacles the footprint at `pose` overlaps, each with how far (m) pymunk finds
        the footprint reaching into it."""
        return {info.shape: max((-p.distance for p in info.contact_point_set.points),
                                default=0.0)
                for info in self._query(pose)}

    def pushes_into(self, before: Pose, after: Pose) -> bool:
        """Whether moving from `before` to `after` pushes the body into an obstacle: one it was
        clear of, or deeper into one it already overlapped, so that a robot placed against the
        floor's fence may turn or back away from it but not go through it."""
        was = self.overlaps(before)
        return any(shape not in was or depth > was[shape] + TOUCH_M
                   for shape, depth in self.overlaps(after).items())

    def _query(self, pose: Pose):
        self._body.position = (float(pose[0]), float(pose[1]))
        self._body.angle = float(pose[2])
        # The body is not simulated, so the shape's cached bounding box follows it only here.
        self._shape.cache_bb()
        return self._space.shape_query(self._shape)

    def add_obstacles(self, obstacles: Iterable[ObstacleConfig], pose: Pose) -> None:
        """Obstacles that appear while the robot stands at `pose` (AGVs stopping): one that
        appears on the robot is not a collision of the robot's making, leaving it and coming
        back is."""
        add_obstacles(self._space, obstacles)
        self.start(pose)

    def start(self, pose: Pose) -> bool:
        """Take the initial pose: a robot placed in contact has not collided, but leaving and
        re-entering contact later counts. Returns whether it starts in contact."""
        self._touching = self.hits(pose)
        return self._touching

    def step(self, pose: Pose, pressed: bool = False) -> bool:
        """`hits(pose)`, counting a new collision when the robot was clear the step before.

        `pressed` says an obstacle stopped the body short of `pose` this step: that is contact
        too, although the body it left at `pose` is just clear.
        """
        hit = pressed or self.hits(pose)
        if hit and not self._touching:
            self.collisions += 1
        self._touching = hit
        return hit
