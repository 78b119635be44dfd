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

# Halvings of a step in search of where an obstacle stops the body: a step of the thesis AMR
# is at most 29 mm (0.713 m/s for 40 ms), so twelve leave it within 0.01 mm of the contact.
STOP_HALVINGS = 12


class AmrBody:
    """The robot's body at `pose`; `leak` None is clean air (it can be set later).

    A step is `move` (where the wheels would take the body) then `settle` (the body is there:
    contacts counted, gas sampled), so a caller may keep the body where it was instead (an
    operator's bumper); `advance` is both. The patrol's body passes through what it hits (its
    collisions are what its planning is judged by); `advance_solid` is a body that obstacles
    stop, as a real one is stopped.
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
        return self.drive.step(self.pose, *self._ground_speeds(v_left_mps, v_right_mps),
                               self.dt)

    def _ground_speeds(self, v_left_mps: float, v_right_mps: float) -> tuple[float, float]:
        """The speeds the wheels really roll at this period, their slip drawn."""
        wheels = self.encoders.step(v_left_mps, v_right_mps, self.dt)
        return wheels.travel_left_m / self.dt, wheels.travel_right_m / self.dt

    def settle(self, pose: Pose, t_s: float, pressed: bool = False) -> bool:
        """The body is at `pose` at time `t_s`: count a new contact, sample the gas there.
        `pressed` says an obstacle stopped it there. Returns whether the body touches one."""
        self.pose = pose
        contact = self.checker.step(pose, pressed)
        c_true = 0.0 if self.leak is None else float(
            field_at(self.leak, np.array([pose[:2]]), t_s)[0])
        self.raw, self.filtered = self.sensors.sample(c_true, self.dt)
        return contact

    def advance(self, v_left_mps: float, v_right_mps: float, t_s: float) -> bool:
        """One period: move and settle where the wheels took the body."""
        return self.settle(self.move(v_left_mps, v_right_mps), t_s)

    def advance_solid(self, v_left_mps: float, v_right_mps: float, t_s: float) -> bool:
        """One period of a body that obstacles and the floor's fence stop.

        Where the wheels would push the body into an obstacle (or deeper into one it was
        placed against), it goes only the largest share of the step that does not: Euler's
        step at a share of the wheel speeds is that share of the full step, on the same line
        and turning in proportion. The push is a collision, counted once however long it goes
        on. Returns whether the body is in contact.
        """
        before, dt = self.pose, self.dt
        v_left, v_right = self._ground_speeds(v_left_mps, v_right_mps)
        after = self.drive.step(before, v_left, v_right, dt)
        if not self.checker.pushes_into(before, after):
            return self.settle(after, t_s)
        clear, stopped = 0.0, 1.0
        for _ in range(STOP_HALVINGS):
            share = 0.5 * (clear + stopped)
            if self.checker.pushes_into(before, self.drive.step(before, share * v_left,
                                                                share * v_right, dt)):
                stopped = share
            else:
                clear = share
        return self.settle(self.drive.step(before, clear * v_left, clear * v_right, dt), t_s,
                           pressed=True)
