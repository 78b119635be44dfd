"""The schema of a LIDAR definition (`robots/hokuyo_urg04lx.yaml`): the Hokuyo URG-04LX of thesis
§4.2 (Table 4.2) and the limits the thesis' simulations put on it (§4.2.1, §6.4).

The defaults are that device, so `LidarConfig()` is the thesis LIDAR without reading a file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

# Table 4.2: "approx. 0.36° (360°/1,024 steps)". The exact step gives the device's 683 rays over
# 240° (0.36° itself would give 667).
URG_STEP_DEG = 360.0 / 1024
_RANGE = {"min": 0.0, "max": 100.0, "unit": "m"}
_MOUNT = {"min": -5.0, "max": 5.0, "unit": "m"}    # on the robot's body


@dataclass(frozen=True)
class LidarConfig:
    """A planar scanning range finder mounted on a robot.

    Accuracy is a standard deviation that is `accuracy_abs_m` below `accuracy_split_m` and
    `accuracy_rel` times the range from there on (Table 4.2: ±30 mm to 1 m, ±3 % beyond; both are
    30 mm at 1 m, so the noise grows continuously). The simulated ranges lie between
    `sim_min_range_m` and `sim_max_range_m`, which may be narrower than the device's measuring
    area (`min_range_m`, `max_range_m`), as in the thesis' simulations. The mounting pose is in
    the robot frame: x forward, y to the left, yaw counter-clockwise from the robot's heading.
    """

    name: str = "Hokuyo URG-04LX"
    fov_deg: float = field(default=240.0, metadata={"gt": 0.0, "max": 360.0, "unit": "deg"})
    # at most 3,600 rays a scan
    step_deg: float = field(default=URG_STEP_DEG,
                            metadata={"min": 0.1, "max": 360.0, "unit": "deg"})
    min_range_m: float = field(default=0.02, metadata=_RANGE)
    max_range_m: float = field(default=5.6, metadata={**_RANGE, "gt": 0.0})
    sim_min_range_m: float = field(default=0.03, metadata=_RANGE)
    sim_max_range_m: float = field(default=4.0, metadata={**_RANGE, "gt": 0.0})
    accuracy_abs_m: float = field(default=0.03, metadata={"min": 0.0, "max": 10.0, "unit": "m"})
    accuracy_rel: float = field(default=0.03, metadata={"min": 0.0, "max": 1.0, "unit": ""})
    accuracy_split_m: float = field(default=1.0, metadata=_RANGE)
    # at most 100 scans a second of simulated time
    period_s: float = field(default=0.1, metadata={"min": 0.01, "max": 10.0, "unit": "s"})
    mount_x_m: float = field(default=0.0, metadata=_MOUNT)
    mount_y_m: float = field(default=0.0, metadata=_MOUNT)
    mount_yaw_deg: float = field(default=0.0, metadata={"min": -360.0, "max": 360.0, "unit": "deg"})

    def validate(self) -> None:
        if self.step_deg > self.fov_deg:
            raise ValueError(f"step_deg {self.step_deg} is wider than fov_deg {self.fov_deg}")
        if not self.min_range_m < self.max_range_m:
            raise ValueError(f"min_range_m {self.min_range_m} must be below max_range_m "
                             f"{self.max_range_m}")
        if not (self.min_range_m <= self.sim_min_range_m < self.sim_max_range_m
                <= self.max_range_m):
            raise ValueError(
                f"sim_min_range_m {self.sim_min_range_m} and sim_max_range_m "
                f"{self.sim_max_range_m} must lie in order within the measuring area "
                f"[{self.min_range_m}, {self.max_range_m}] m")

    @property
    def n_rays(self) -> int:
        """Rays per scan: one every `step_deg` across the field of view, both ends included."""
        return math.floor(self.fov_deg / self.step_deg + 1e-9) + 1

    def beam_angles_rad(self) -> tuple[float, ...]:
        """Beam directions in the sensor frame, symmetric about its forward axis, clockwise-most
        (right-hand) first, as the device reports them."""
        half = (self.n_rays - 1) / 2
        return tuple(math.radians((i - half) * self.step_deg) for i in range(self.n_rays))
