"""An AGV's body on the floor: a rectangle about the point the floor model moves.

The floor model moves an AGV's drive axle along the guide lines: a dock is where the axle stands
when the tools, `tool_offset_m` ahead of it, touch the part. So the body reaches `tool_offset_m`
ahead of that point and the rest of its length behind it. The traffic manager derives its
conflicts from these bodies and the audit checks them, each in its own way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from factory_sim.config.robot import AgvConfig


@dataclass(frozen=True)
class AgvBody:
    """A rectangle `front_m` ahead of and `rear_m` behind the axle, `width_m` across."""

    front_m: float
    rear_m: float
    width_m: float

    @classmethod
    def of(cls, agv: AgvConfig) -> AgvBody:
        front = min(agv.tool_offset_m, agv.length_m)
        return cls(front, agv.length_m - front, agv.width_m)

    @property
    def reach_m(self) -> float:
        """The farthest any point of the body gets from the axle: what turning in place sweeps."""
        return math.hypot(max(self.front_m, self.rear_m), self.width_m / 2)

    def corners(self, x, y, heading):
        """The four corners (…, 4, 2) of the body at axle (x, y) facing `heading` (radians);
        every argument may be an array of poses."""
        c, s = np.cos(heading), np.sin(heading)
        half = self.width_m / 2
        along = np.array([self.front_m, self.front_m, -self.rear_m, -self.rear_m])
        across = np.array([half, -half, -half, half])
        c, s = np.asarray(c)[..., None], np.asarray(s)[..., None]
        xs = np.asarray(x)[..., None] + along * c - across * s
        ys = np.asarray(y)[..., None] + along * s + across * c
        return np.stack([xs, ys], axis=-1)
