"""Simulated wheel encoders and dead reckoning (thesis §4.1.3 and §6.3).

The stepper motors turn each wheel exactly as commanded, so the encoders count the commanded
rotation; what the real wheel does with that rotation on the floor is where the errors live. A
wheel whose real diameter differs from the nominal one (systematic error) or that slips (non-
systematic error) moves the robot by a different distance than the odometry, which converts ticks
with the nominal geometry, believes. That is why dead reckoning drifts.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from factory_sim.config.amr import AmrConfig, OdometryErrors

from .drive import Pose, wrap_angle

_NOISE_BLOCK = 4096


class WheelStep(NamedTuple):
    """One control step of both wheels: encoder ticks and true ground travel in metres."""

    ticks_left: int
    ticks_right: int
    travel_left_m: float
    travel_right_m: float


class Encoders:
    """Both wheels' contact with the floor and their incremental encoders.

    `errors` overrides `cfg.odometry_errors`; slip noise is drawn from `rng` in blocks, so a run is
    reproducible from its generator. Fractional pulses are carried from step to step, so the tick
    total never lags the true rotation by a whole pulse.
    """

    def __init__(self, cfg: AmrConfig, rng: np.random.Generator,
                 errors: OdometryErrors | None = None) -> None:
        errors = cfg.odometry_errors if errors is None else errors
        radius = 0.5 * cfg.wheel_diameter_m
        self._pulses_per_m = cfg.encoder_pulses_per_rev / (2.0 * math.pi * radius)
        self._real_left = errors.left_diameter_ratio
        self._real_right = errors.right_diameter_ratio
        self._slip = errors.slip_std_m_per_sqrt_m
        self._rng = rng
        self._noise = np.empty(0)
        self._next = 0
        self._pulses = [0.0, 0.0]
        self.total_ticks = [0, 0]

    def step(self, v_left_mps: float, v_right_mps: float, dt_s: float) -> WheelStep:
        """Turn the wheels for `dt_s` at commanded surface speeds (nominal geometry)."""
        rolled_left = v_left_mps * dt_s
        rolled_right = v_right_mps * dt_s
        ticks_left = self._count(0, rolled_left)
        ticks_right = self._count(1, rolled_right)
        travel_left = rolled_left * self._real_left
        travel_right = rolled_right * self._real_right
        if self._slip > 0.0:
            travel_left += self._slip * math.sqrt(abs(travel_left)) * self._normal()
            travel_right += self._slip * math.sqrt(abs(travel_right)) * self._normal()
        return WheelStep(ticks_left, ticks_right, travel_left, travel_right)

    def _count(self, wheel: int, rolled_m: float) -> int:
        before = math.floor(self._pulses[wheel])
        self._pulses[wheel] += rolled_m * self._pulses_per_m
        ticks = math.floor(self._pulses[wheel]) - before
        self.total_ticks[wheel] += ticks
        return ticks

    def _normal(self) -> float:
        if self._next == len(self._noise):
            self._noise = self._rng.standard_normal(_NOISE_BLOCK)
            self._next = 0
        self._next += 1
        return float(self._noise[self._next - 1])


class Odometry:
    """Dead reckoning from encoder ticks with the nominal geometry, by Euler's method (Eq. 4.10).

    `distance_m` is what the thesis reports as distance travelled (§6.3): the mean of the two
    wheels' rolled distances, each pulse worth 2*pi*r/360. Pulses are signed, so this is the
    distance the centre rolled forwards; a wheel running backwards in a tight turn does not add
    to it.
    """

    def __init__(self, cfg: AmrConfig, start_pose: Pose = (0.0, 0.0, 0.0)) -> None:
        self._m_per_tick = math.pi * cfg.wheel_diameter_m / cfg.encoder_pulses_per_rev
        self._wheel_base = cfg.wheel_base_m
        self.pose: Pose = start_pose
        self.distance_m = 0.0
        self.increment = (0.0, 0.0)   # the last update's travel of each wheel, metres

    @property
    def wheel_base_m(self) -> float:
        return self._wheel_base

    def update(self, ticks_left: int, ticks_right: int) -> Pose:
        """Advance the estimate by one step's ticks and return it."""
        d_left = ticks_left * self._m_per_tick
        d_right = ticks_right * self._m_per_tick
        self.increment = (d_left, d_right)
        x, y, theta = self.pose
        ds = 0.5 * (d_left + d_right)
        self.pose = (x + ds * math.cos(theta), y + ds * math.sin(theta),
                     wrap_angle(theta + (d_right - d_left) / self._wheel_base))
        self.distance_m += ds
        return self.pose
