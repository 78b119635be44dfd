"""The robot's forward camera for remote operation (thesis §5.3.1, §6.5), rendered from the world.

The real robot streamed its Raspberry Pi camera; here the view is ray cast from the true pose
against the same obstacle edges the LIDAR sees: one distance per image column, which the browser
draws as walls (nearer is taller). The leak, once it has started, shows as the thesis' red
cylinder (Fig. 4.22b) when it lies in the field of view and nothing stands in front of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from factory_sim.world.raycast import cast

#: the Raspberry Pi camera module v2's horizontal field of view
FOV_DEG = 62.2
COLUMNS = 96
#: the view's depth: beyond this a column is drawn as open floor
RANGE_M = 12.0


@dataclass(frozen=True)
class View:
    """Distances along each column's ray (inf: nothing within range), left column first, and
    the leak's bearing from the view's centre (radians, left positive) and distance when seen."""

    ranges_m: np.ndarray
    leak: tuple[float, float] | None


def column_angles(fov_deg: float = FOV_DEG, columns: int = COLUMNS) -> np.ndarray:
    """Each column's ray angle from the heading, left (positive) to right."""
    half = math.radians(fov_deg) / 2
    return np.linspace(half, -half, columns)


def forward_view(segments: np.ndarray, pose, leak_xy=None, *, fov_deg: float = FOV_DEG,
                 columns: int = COLUMNS, range_m: float = RANGE_M) -> View:
    """What the camera at `pose` sees of the obstacle `segments` and of a leak at `leak_xy`."""
    x, y, theta = pose
    angles = column_angles(fov_deg, columns)
    ranges = cast(segments, (x, y), theta + angles, range_m, fast=False)
    leak = None
    if leak_xy is not None:
        dx, dy = leak_xy[0] - x, leak_xy[1] - y
        bearing = math.remainder(math.atan2(dy, dx) - theta, math.tau)
        distance = math.hypot(dx, dy)
        if abs(bearing) <= math.radians(fov_deg) / 2:
            wall = cast(segments, (x, y), [theta + bearing], range_m, fast=False)[0]
            if distance < wall:
                leak = (bearing, distance)
    return View(ranges, leak)
