"""The AMR's physical side in the 40 ms loop, shared by the batch patrol, the live session and
the UDP bridge: wheels with their slip (the encoders), the differential drive, the footprint's
contacts with the real obstacles, and the gas array sampling the true field at the true pose.
"""

from __future__ import annotations

import numpy as np

from factory_sim.config.amr import AmrConfig
from factory_sim.config.gas import GasArrayConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.world import scenario_space
from factory_sim.world.footprint import FootprintChecker
from factory_sim.world.plume import Leak, field_at

from .drive import DiffDrive, Pose
from .gas import GasArray
from .odometry import Encoders


class AmrBody:
    """The robot's body at `pose`; `leak` None is clean air (it can be set later).

    A step is `move` (where the wheels would take the body) then `settle` (the body is there:
    contacts counted, gas sampled), so a caller may keep the body where it was instead (an
    operator's bumper); `advance` is both.
    """

    def __init__(self, scenario: ScenarioConfig, amr: AmrConfig, pose: Pose,
                 encoder_rng: np.random.Generator, gas: GasArrayConfig,
                 gas_rng: np.random.Generator, leak: Leak | None = None) -> None:
        self.dt = amr.controller.period_s
        self.drive = DiffDrive(amr)
        self.encoders = Encoders(amr, encoder_rng)
        self.checker = FootprintChecker(scenario_space(scenario), amr)
        self.start_contact = self.checker.start(pose)
        self.sensors = GasArray(gas, gas_rng)
        self.leak = leak
        self.pose = pose
        n = len(self.sensors.names)
        self.raw, self.filtered = np.zeros(n), np.zeros(n)

    def add_obstacles(self, obstacles) -> None:
        """Obstacles that appear where the body stands now (AGVs stopping round it)."""
        self.checker.add_obstacles(obstacles, self.pose)

    @property
    def collisions(self) -> int:
        return self.checker.collisions

    def move(self, v_left_mps: float, v_right_mps: float) -> Pose:
        """Where one period at these wheel speeds takes the body (not yet there)."""
        dt = self.dt
        wheels = self.encoders.step(v_left_mps, v_right_mps, dt)
        return self.drive.step(self.pose, wheels.travel_left_m / dt, wheels.travel_right_m / dt,
                               dt)

    def settle(self, pose: Pose, t_s: float) -> bool:
        """The body is at `pose` at time `t_s`: count a new contact, sample the gas there.
        Returns whether the body touches an obstacle."""
        self.pose = pose
        contact = self.checker.step(pose)
        c_true = 0.0 if self.leak is None else float(
            field_at(self.leak, np.array([pose[:2]]), t_s)[0])
        self.raw, self.filtered = self.sensors.sample(c_true, self.dt)
        return contact

    def advance(self, v_left_mps: float, v_right_mps: float, t_s: float) -> bool:
        """One period: move and settle where the wheels took the body."""
        return self.settle(self.move(v_left_mps, v_right_mps), t_s)
