"""The kit's five reflective line sensors over the printed field.

Each sensor reads the fraction of its 6 mm spot that lies on black. The spot is sampled at
points spread evenly over its area (a sunflower pattern), and a point is black when it lies in
any printed line: a centreline segment widened to the line width, with square ends so that the
rectangle's corners are filled as on the print.
"""

from __future__ import annotations

import math

import numpy as np

from factory_sim.config.layout import LayoutConfig
from factory_sim.robot.drive import Pose
from factory_sim.routes.walker import SENSOR_AHEAD_M

SENSOR_PITCH_M = 0.016    # [RAF_LITE_FACTS: SimTwo model]
SENSOR_COUNT = 5
SPOT_DIAMETER_M = 0.006   # [RAF_LITE_FACTS: SimTwo model]
SPOT_SAMPLES = 96

#: sensor positions in the robot frame (x ahead, y left), IR1 (leftmost) first
SENSOR_XY = np.array([(SENSOR_AHEAD_M, SENSOR_PITCH_M * (2 - i)) for i in range(SENSOR_COUNT)])


def _spot_pattern(n: int, radius_m: float) -> np.ndarray:
    """n points spread evenly over a disc: equal areas, no grid to alias with the lines."""
    k = np.arange(n) + 0.5
    r = radius_m * np.sqrt(k / n)
    a = k * math.pi * (3.0 - math.sqrt(5.0))
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


#: every sample point of every spot in the robot frame, sensor by sensor
_SAMPLES = (SENSOR_XY[:, None, :] + _spot_pattern(SPOT_SAMPLES, SPOT_DIAMETER_M / 2)[None]
            ).reshape(-1, 2)
#: how far from the middle of the sensor bar its farthest sample reaches
_BAR_RADIUS_M = 2 * SENSOR_PITCH_M + SPOT_DIAMETER_M / 2


class LineField:
    """The printed lines of a layout, as strips a point is tested against."""

    def __init__(self, layout: LayoutConfig):
        half = layout.line_width_m / 2
        starts, dirs, lengths = [], [], []
        for line in layout.lines:
            for a, b in zip(line.points, line.points[1:], strict=False):
                length = math.dist(a, b)
                u = ((b[0] - a[0]) / length, (b[1] - a[1]) / length)
                starts.append((a[0] - u[0] * half, a[1] - u[1] * half))
                dirs.append(u)
                lengths.append(length + 2 * half)
        self.start = np.array(starts)
        self.dir = np.array(dirs)
        self.length = np.array(lengths)
        self.half_width_m = half

    def black(self, points: np.ndarray, segments: np.ndarray | slice = slice(None)) -> np.ndarray:
        """For each point (N x 2), whether it lies on a printed line (of `segments` only)."""
        start, u, length = self.start[segments], self.dir[segments], self.length[segments]
        d = points[:, None, :] - start[None]
        along = d[..., 0] * u[None, :, 0] + d[..., 1] * u[None, :, 1]
        across = d[..., 1] * u[None, :, 0] - d[..., 0] * u[None, :, 1]
        inside = (along >= 0) & (along <= length[None]) & (np.abs(across) <= self.half_width_m)
        return inside.any(axis=1)

    def near(self, point, radius_m: float) -> np.ndarray:
        """Indices of the segments that pass within `radius_m` of `point`."""
        d = np.asarray(point) - self.start
        along = np.clip(d[:, 0] * self.dir[:, 0] + d[:, 1] * self.dir[:, 1], 0.0, self.length)
        gap = d - along[:, None] * self.dir
        return np.flatnonzero(np.hypot(gap[:, 0], gap[:, 1]) <= radius_m + self.half_width_m)

    def read(self, pose: Pose) -> np.ndarray:
        """The five sensors' black fractions (0 white .. 1 black) for a robot at `pose`."""
        x, y, theta = pose
        c, s = math.cos(theta), math.sin(theta)
        near = self.near((x + c * SENSOR_AHEAD_M, y + s * SENSOR_AHEAD_M), _BAR_RADIUS_M)
        if near.size == 0:
            return np.zeros(SENSOR_COUNT)
        world = np.empty_like(_SAMPLES)
        world[:, 0] = x + c * _SAMPLES[:, 0] - s * _SAMPLES[:, 1]
        world[:, 1] = y + s * _SAMPLES[:, 0] + c * _SAMPLES[:, 1]
        return self.black(world, near).reshape(SENSOR_COUNT, SPOT_SAMPLES).mean(axis=1)
