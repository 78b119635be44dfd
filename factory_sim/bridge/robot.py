"""The simulated AMR behind the bridge, as SimTwo stood in for the real one (thesis Fig. 4.3b):
wheel speeds in, one 40 ms step, pose, gas readings and scans out.

It is the patrol's body without its mind: the wheels and encoders move the true pose, the gas
array samples the plume there, the LIDAR sweeps on its own clock, and walls, obstacles and the
floor's fence stop the body as they would stop the real robot (each push is one collision).
Everything random comes from one seed, so the same commands give the same run.
"""

from __future__ import annotations

import math

import numpy as np

from factory_sim.config.amr import AmrConfig
from factory_sim.config.gas import GasArrayConfig, PlumeConfig
from factory_sim.config.lidar import LidarConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.missions.patrol import load_gas_array, load_lidar
from factory_sim.robot import Pose
from factory_sim.robot.body import AmrBody
from factory_sim.robot.lidar import Lidar, Scan
from factory_sim.world.plume import Leak, make_plume
from factory_sim.world.raycast import segments_of

from .protocol import NO_RETURN_MM, ScanMsg


def wheel_limit_mps(amr: AmrConfig) -> float:
    """The fastest wheel speed the bridge obeys: V0 + omega_max * b / 2, the most the thesis'
    point follower ever asks of a wheel (0.713 m/s for the thesis AMR). The robot file states
    no motor limit, and the controller's envelope is what the robot was built and tuned for."""
    c = amr.controller
    return c.v0_mps + 0.5 * c.max_turn_rate_radps * amr.wheel_base_m


def scan_message(seq: int, scan: Scan) -> ScanMsg:
    """A scan as the SCAN datagram carries it: millimetres, 0 for no return. The beams are
    evenly spaced, so the first angle and the step describe them all."""
    metres = np.where(scan.hit, scan.ranges_m, 0.0)
    mm = np.clip(np.rint(metres * 1000.0), 1, 65535).astype(np.uint16)
    mm[~scan.hit] = NO_RETURN_MM
    angles = scan.angles_rad
    step = float(angles[1] - angles[0]) if len(angles) > 1 else 0.0
    return ScanMsg(seq, scan.time_s, float(angles[0]), step, scan.offset_m, mm)


class SimulatedRobot:
    """The AMR on `scenario`, stepped one control period at a time by `step`.

    `leak` is (x, y) or None for clean air. With `lidar` given, `scan` returns a sweep at the
    first step at or after each LIDAR period (0.1 s), taken from that step's pose, so a client
    pairs it with the STATE of the same time without interpolating.
    """

    def __init__(self, scenario: ScenarioConfig, amr: AmrConfig, *,
                 leak: tuple[float, float] | None, leak_time_s: float, seed: int = 0,
                 gas: GasArrayConfig | None = None, lidar: LidarConfig | None = None,
                 scans: bool = False) -> None:
        encoder_rng, lidar_rng, gas_rng = np.random.default_rng(seed).spawn(3)
        self.dt = amr.controller.period_s
        self.max_wheel_mps = wheel_limit_mps(amr)
        pose = (float(scenario.start[0]), float(scenario.start[1]),
                math.radians(scenario.start_heading_deg))
        the_leak = None if leak is None else Leak(leak, leak_time_s, make_plume(PlumeConfig()))
        self._body = AmrBody(scenario, amr, pose, encoder_rng, gas or load_gas_array(), gas_rng,
                             the_leak)
        self._lidar = Lidar(lidar or load_lidar(), lidar_rng) if scans else None
        self._segments = segments_of(scenario)
        self._next_scan = 0.0
        self.contact = self._body.start_contact
        self.applied = (0.0, 0.0)
        self.steps = 0

    @property
    def t_s(self) -> float:
        return self.steps * self.dt

    @property
    def collisions(self) -> int:
        return self._body.collisions

    @property
    def pose(self) -> Pose:
        return self._body.pose

    @property
    def gas_pct(self) -> np.ndarray:
        """The filtered readings of the gas sensors."""
        return self._body.filtered

    def step(self, v_left_mps: float, v_right_mps: float) -> None:
        """One control period at these wheel speeds: move until anything stops the body,
        count the contact, sample the gas."""
        self.steps += 1
        self.applied = (v_left_mps, v_right_mps)
        self.contact = self._body.advance_solid(v_left_mps, v_right_mps, self.t_s)

    def scan(self) -> Scan | None:
        """The LIDAR sweep due at this step, or None (no LIDAR, or not yet time)."""
        if self._lidar is None or self.t_s < self._next_scan - 1e-9:
            return None
        while self._next_scan <= self.t_s + 1e-9:
            self._next_scan += self._lidar.cfg.period_s
        return self._lidar.scan(self._segments, self.pose, self.t_s)
