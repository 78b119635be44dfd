"""The AMR's physical side in the 40 ms loop: wheels with their slip (the encoders) and the
odometry counting them, the differential drive, the footprint's contacts with the real
obstacles, and the gas array sampling the true field at the true pose.

`loop.ControlLoop` is its one caller: it moves the body at the start of a period and settles
it at the end. A body without a scenario has nothing to touch, without a gas array nothing to
smell (a drive along points needs neither).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from factory_sim.config.amr import AmrConfig, OdometryErrors
from factory_sim.config.gas import GasArrayConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.world import scenario_space
from factory_sim.world.footprint import FootprintChecker
from factory_sim.world.plume import Leak, field_at

from .drive import DiffDrive, Pose
from .gas import GAS_ARRAYS
from .odometry import Encoders, Odometry

#: what an obstacle does to the body: nothing (it passes through, and the contact is counted:
#: the patrol's planning is judged by its collisions), stops it short (a real body, as the UDP
#: robot's), or refuses the whole step (an operator's bumper)
Contact = Literal["pass", "stop", "refuse"]

# Halvings of a step in search of where an obstacle stops the body: a step of the thesis AMR
# is at most 29 mm (0.713 m/s for 40 ms), so twelve leave it within 0.01 mm of the contact.
STOP_HALVINGS = 12


class AmrBody:
    """The robot's body at `pose`; `leak` None is clean air (the loop sets it when it starts).

    `errors` replaces the robot file's odometry errors (``OdometryErrors()`` is a perfect robot).
    `sensing` names the gas array's kind in `gas.GAS_ARRAYS`: "realistic" or "ideal".
    """

    def __init__(self, scenario: ScenarioConfig | None, amr: AmrConfig, pose: Pose,
                 encoder_rng: np.random.Generator, gas: GasArrayConfig | None = None,
                 gas_rng: np.random.Generator | None = None, leak: Leak | None = None, *,
                 errors: OdometryErrors | None = None, sensing: str = "realistic") -> None:
        self.dt = amr.controller.period_s
        self.drive = DiffDrive(amr)
        self.encoders = Encoders(amr, encoder_rng, errors)
        self.odometry = Odometry(amr, pose)
        self.checker = None if scenario is None else FootprintChecker(scenario_space(scenario),
                                                                      amr)
        self.start_contact = False if self.checker is None else self.checker.start(pose)
        self.sensors = None if gas is None else GAS_ARRAYS[sensing](gas, gas_rng)
        self.leak = leak
        self.pose = pose
        n = 0 if self.sensors is None else len(self.sensors.names)
        self.raw, self.filtered = np.zeros(n), np.zeros(n)
        self._ticks = (0, 0)

    def add_obstacles(self, obstacles) -> None:
        """Obstacles that appear where the body stands now (AGVs stopping round it)."""
        self.checker.add_obstacles(obstacles, self.pose)

    @property
    def collisions(self) -> int:
        return 0 if self.checker is None else self.checker.collisions

    def move(self, v_left_mps: float, v_right_mps: float,
             contact: Contact = "pass") -> tuple[Pose, bool]:
        """Where one period at these wheel speeds takes the body (it is not there yet), and
        whether an obstacle stopped it short of that.

        With `contact="stop"`, where the wheels would push the body into an obstacle (or deeper
        into one it was placed against) it goes only the largest share of the step that does
        not: Euler's step at a share of the wheel speeds is that share of the full step, on the
        same line and turning in proportion. With "refuse" such a step is not taken at all.
        """
        before, dt = self.pose, self.dt
        wheels = self.encoders.step(v_left_mps, v_right_mps, dt)
        self._ticks = (wheels.ticks_left, wheels.ticks_right)
        v_left, v_right = wheels.travel_left_m / dt, wheels.travel_right_m / dt
        after = self.drive.step(before, v_left, v_right, dt)
        if contact == "pass" or not self.checker.pushes_into(before, after):
            return after, False
        if contact == "refuse":
            return before, True
        clear, stopped = 0.0, 1.0
        for _ in range(STOP_HALVINGS):
            share = 0.5 * (clear + stopped)
            if self.checker.pushes_into(before, self.drive.step(before, share * v_left,
                                                                share * v_right, dt)):
                stopped = share
            else:
                clear = share
        return self.drive.step(before, clear * v_left, clear * v_right, dt), True

    def settle(self, pose: Pose, t_s: float, pressed: bool = False) -> bool:
        """The body is at `pose` at time `t_s`: the odometry counts the period's ticks, a new
        contact is counted, the gas sampled there. `pressed` says an obstacle stopped it there
        (a push is one collision however long it goes on). Returns whether the body touches
        an obstacle."""
        self.pose = pose
        self.odometry.update(*self._ticks)
        contact = False if self.checker is None else self.checker.step(pose, pressed)
        if self.sensors is not None:
            c_true = 0.0 if self.leak is None else float(
                field_at(self.leak, np.array([pose[:2]]), t_s)[0])
            self.raw, self.filtered = self.sensors.sample(c_true, self.dt)
        return contact
