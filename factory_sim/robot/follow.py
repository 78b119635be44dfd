"""Driving a list of points to the end: the point follower driving the 40 ms loop (`loop.py`).

The controller steers from the odometry estimate, as the real robot does between position fixes,
from the true pose, as the thesis' SimTwo runs do (the simulator reports it), or from any other
localization estimator (`localization.py`: UWB alone, or fused with the odometry). Either way the
true pose moves with what the wheels really do on the floor, so odometry errors show up as the
true path leaving the route.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import simpy

from factory_sim.config.amr import AmrConfig, OdometryErrors
from factory_sim.config.uwb import UwbConfig

from .body import AmrBody
from .controller import PointFollower
from .drive import Pose
from .localization import Estimator, localization_for, localization_rmse
from .loop import STOP, ControlLoop, PoseTrack
from .route import cross_track_error


@dataclass(frozen=True)
class DriveResult:
    """One drive. Pose arrays have one row per step plus the start; `wheel_commands_mps` one
    (V_l, V_r) row per step. `cross_track` compares the true path with the polyline from the start
    through the points; `final_error_m` is the true distance from the last point at the end.
    `believed_poses` are the poses the controller steered by, from `localization`."""

    reached: bool
    time_s: float
    true_poses: np.ndarray = field(repr=False)
    odometry_poses: np.ndarray = field(repr=False)
    wheel_commands_mps: np.ndarray = field(repr=False)
    distance_true_m: float
    distance_odometry_m: float
    final_error_m: float
    cross_track: dict[str, float]
    localization: str = "truth"
    believed_poses: np.ndarray | None = field(default=None, repr=False)

    @property
    def localization_rmse(self) -> dict[str, float] | None:
        """The believed poses' RMS error against the true ones (None without them)."""
        return localization_rmse(self.believed_poses, self.true_poses)

    def to_dict(self) -> dict:
        """The scalar outcome, JSON-ready (the arrays are left to plots and traces)."""
        return {"reached": self.reached, "time_s": round(self.time_s, 4),
                "steps": len(self.wheel_commands_mps),
                "distance_true_m": round(self.distance_true_m, 4),
                "distance_odometry_m": round(self.distance_odometry_m, 4),
                "final_error_m": round(self.final_error_m, 4),
                "cross_track": {k: round(v, 4) for k, v in self.cross_track.items()},
                "localization": self.localization,
                "localization_rmse": self.localization_rmse}


def drive_points(cfg: AmrConfig, start_pose: Pose, points: Sequence[Sequence[float]], *,
                 rng: np.random.Generator, use_odometry: bool = True, max_time_s: float = 600.0,
                 errors: OdometryErrors | None = None,
                 localization: str | Estimator | None = None, anchors=None,
                 segments=None, uwb: UwbConfig | None = None) -> DriveResult:
    """Follow `points` from `start_pose` until the last one is reached or `max_time_s` passes.

    `errors` replaces `cfg.odometry_errors` (``OdometryErrors()`` is a perfect robot). The
    odometry starts at the true start pose. `localization` (an estimator or its name; by
    default "odometry" or, without `use_odometry`, "truth") is what the controller steers by;
    one using UWB ranges to `anchors`, their line of sight blocked by `segments` (a scenario's,
    `world.raycast.segments_of`), ranged as `uwb` says (the shipped Pozyx by default). The result
    depends only on the inputs and `rng`.
    """
    targets = [(float(p[0]), float(p[1])) for p in points]
    env = simpy.Environment()
    body = AmrBody(None, cfg, start_pose, rng, errors=errors)
    if localization is None:
        localization = "odometry" if use_odometry else "truth"
    estimator, ranger = localization_for(localization, anchors, rng, uwb)
    loop = ControlLoop(env, body, localization=estimator, ranger=ranger, segments=segments,
                       max_steps=math.floor(max_time_s / cfg.controller.period_s + 1e-9))
    follower = PointFollower(cfg)
    commands = []

    def follow(loop: ControlLoop):
        cmd = follower.command(loop.believed, targets)
        if cmd.done:
            return STOP
        commands.append((cmd.v_left_mps, cmd.v_right_mps))
        return commands[-1]

    loop.driver = follow
    track = PoseTrack(loop)
    env.run(loop.start())
    # a run that ends at `max_time_s` may stand on the last point all the same
    reached = follower.command(loop.believed, targets).done
    truth = np.array(track.true)
    return DriveResult(
        reached=reached,
        time_s=len(commands) * cfg.controller.period_s,
        true_poses=truth,
        odometry_poses=np.array(track.odometry),
        wheel_commands_mps=np.array(commands, dtype=float).reshape(-1, 2),
        distance_true_m=float(np.hypot(*np.diff(truth[:, :2], axis=0).T).sum()),
        distance_odometry_m=body.odometry.distance_m,
        final_error_m=math.dist(loop.pose[:2], targets[-1]),
        cross_track=cross_track_error(np.array([start_pose[:2], *targets]), truth[:, :2]),
        localization=_name_of(localization),
        believed_poses=np.array(track.believed),
    )


def _name_of(localization) -> str:
    """An estimator's name in results: the registered name given, or its class's."""
    return localization if isinstance(localization, str) else type(localization).__name__
