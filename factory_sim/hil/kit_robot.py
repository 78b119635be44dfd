"""The kit AGV's body: two DC motors without encoders on a differential drive, at 40 ms steps.

A motor is driven by a PWM duty and turns at duty / 255 of its no-load speed, the calibration
the firmware uses the other way round. The non-systematic errors of the thesis' §6.1 are
configurable: `slip` is the mean fraction of a wheel's speed lost to the floor, drawn afresh for
each wheel and step (uniform on 0 .. 2 x slip), and `mismatch` makes the right motor that much
faster than the left (negative: slower), half each way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from factory_sim.config.robot import AgvConfig
from factory_sim.robot.drive import DiffDrive, Pose

STEP_S = 0.040            # the kit's and SimTwo's HiL period
PWM_MAX = 255
NO_LOAD_MPS = 0.9         # at PWM 255 and 7.4 V [RAF_LITE_FACTS: derived], as firmware/src/config.h


#: the largest slip and motor mismatch modelled, fractions: a wheel losing up to all of its
#: speed (2 x slip), a motor half again as fast as the other
MAX_SLIP = MAX_MISMATCH = 0.5


@dataclass(frozen=True)
class WheelErrors:
    """The floor's and the motors' errors; zero is the ideal robot."""

    slip: float = 0.0
    mismatch: float = 0.0

    def __post_init__(self):
        if not 0.0 <= self.slip <= MAX_SLIP:
            raise ValueError(f"slip: {self.slip} is not a fraction in 0 .. {MAX_SLIP}")
        if not -MAX_MISMATCH <= self.mismatch <= MAX_MISMATCH:
            raise ValueError(f"mismatch: {self.mismatch} is not a fraction in -{MAX_MISMATCH} "
                             f".. {MAX_MISMATCH}")


class KitRobot:
    """Where the robot is, and how its wheels move it for one step."""

    def __init__(self, agv: AgvConfig, pose: Pose, errors: WheelErrors,
                 rng: np.random.Generator):
        # the kit's drive is the AMR's differential drive with the kit's track
        self.drive = DiffDrive(SimpleNamespace(wheel_base_m=agv.track_m,
                                               controller=SimpleNamespace(convention="physical")))
        self.tool_offset_m = agv.tool_offset_m
        self.pose = pose
        self.errors = errors
        self.rng = rng
        self.distance_m = 0.0

    def wheel_speeds(self, left_pwm: int, right_pwm: int) -> tuple[float, float]:
        """Ground speeds (m/s) the two motors give this step, slip and mismatch included."""
        e = self.errors
        left = left_pwm / PWM_MAX * NO_LOAD_MPS * (1.0 - e.mismatch / 2)
        right = right_pwm / PWM_MAX * NO_LOAD_MPS * (1.0 + e.mismatch / 2)
        if e.slip:
            lost = self.rng.uniform(0.0, 2.0 * e.slip, 2)
            left, right = left * (1.0 - lost[0]), right * (1.0 - lost[1])
        return left, right

    def next_pose(self, left_pwm: int, right_pwm: int) -> Pose:
        """The pose after one step, if nothing stops the robot."""
        return self.drive.step(self.pose, *self.wheel_speeds(left_pwm, right_pwm), STEP_S)

    def move_to(self, pose: Pose) -> None:
        self.distance_m += math.dist(self.pose[:2], pose[:2])
        self.pose = pose

    def tool_point(self, pose: Pose | None = None) -> tuple[float, float]:
        """The front tools (microswitch, magnet, RFID reader), ahead of the axle."""
        x, y, theta = self.pose if pose is None else pose
        return (x + self.tool_offset_m * math.cos(theta), y + self.tool_offset_m * math.sin(theta))
