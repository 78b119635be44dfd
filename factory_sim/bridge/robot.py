"""The simulated AMR behind the bridge, as SimTwo stood in for the real one (thesis Fig. 4.3b):
wheel speeds in, one 40 ms step, pose, gas readings and scans out.

It is the patrol's body without its mind, on the patrol's loop (`robot.loop`) with the wheels
driven from outside: the wheels and encoders move the true pose, the gas array samples the plume
there, the LIDAR sweeps on its own clock, and walls, obstacles and the floor's fence stop the
body as they would stop the real robot (each push is one collision). Everything random comes
from one seed, so the same commands give the same run.
"""

from __future__ import annotations

import math

import numpy as np
import simpy

from factory_sim.config.amr import AmrConfig
from factory_sim.config.gas import GasArrayConfig, PlumeConfig
from factory_sim.config.lidar import LidarConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.missions.patrol import load_gas_array, load_lidar
from factory_sim.robot import Pose
from factory_sim.robot.body import AmrBody
from factory_sim.robot.lidar import Lidar, Scan
from factory_sim.robot.loop import ControlLoop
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

    `leak` is (x, y) or None for clean air. With `scans`, the LIDAR sweeps every period of its
    own (0.1 s) from the true pose at that instant, and `scan` hands over the latest sweep not
    yet handed over; the sweep carries its time, so a client pairs it with the poses of the
    STATE messages around it (as `ScanMapper` does).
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
        self._body = AmrBody(scenario, amr, pose, encoder_rng, gas or load_gas_array(), gas_rng)
        self._env = simpy.Environment()
        self._loop = ControlLoop(self._env, self._body, contact="stop",
                                 lidar=Lidar(lidar or load_lidar(), lidar_rng) if scans else None,
                                 segments=segments_of(scenario))
        self._loop.driver = lambda _loop: self.applied
        self._scan: Scan | None = None
        self._loop.on_scan.append(self._sweep)
        if leak is not None:
            self._loop.start_leak(Leak(leak, leak_time_s, make_plume(PlumeConfig())))
        self.applied = (0.0, 0.0)
        self._loop.start()
        self._env.run(until=self._env.timeout(0))   # the sweep at time 0, no period begun yet

    def _sweep(self, scan: Scan) -> None:
        self._scan = scan

    @property
    def steps(self) -> int:
        return self._loop.steps

    @property
    def t_s(self) -> float:
        return self._loop.t_s

    @property
    def contact(self) -> bool:
        """Whether the body touches an obstacle."""
        return self._loop.in_contact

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
        self.applied = (v_left_mps, v_right_mps)
        self._loop.step()

    def scan(self) -> Scan | None:
        """The latest LIDAR sweep not yet handed over, or None."""
        scan, self._scan = self._scan, None
        return scan
