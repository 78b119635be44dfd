"""Where the AMR believes it is: localization estimators behind one interface, chosen by name.

`ControlLoop` calls its estimator once a control period, after the body has settled, with the
period's odometry increment (each wheel's travel as the encoders count it, nominal geometry)
and the UWB ranges measured during the period, in time order. The estimator's `pose` is what
the controller, the mapper and the search then use; its `covariance` says how sure it is (None:
it does not say).

- `truth`: the simulator's pose, as the thesis' SimTwo runs reported it.
- `odometry`: dead reckoning from the encoders alone (`odometry.Odometry`); it drifts.
- `uwb`: the Pozyx firmware's fix, a least-squares multilateration on the latest range of each
  anchor. A fix is a position; the heading is the odometry's, as on the thesis robot, whose
  "Pozyx just informs the magnitude value of the robot's pose" (§4.1.3).
- `ekf`: an extended Kalman filter on (x, y, theta): the odometry increments predict, each range
  updates, and a range whose innovation is improbable (Mahalanobis gate) is refused, which is
  how a late non-line-of-sight range is kept out.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from factory_sim.config.shipped import load_uwb
from factory_sim.config.uwb import UwbConfig
from factory_sim.registry import Registry

from .drive import Pose, wrap_angle
from .uwb import Range, UwbRanger

if TYPE_CHECKING:
    from .body import AmrBody

#: the range noise the filter assumes at the least, so that noiseless ranges (sigma_m 0) cannot
#: shrink its covariance to a singular matrix
MIN_FILTER_SIGMA_M = 1e-3
#: Gauss-Newton steps refining the linear multilateration: from the linear solution two steps
#: reach the least-squares fix to well under a millimetre
GAUSS_NEWTON_STEPS = 2


@dataclass(frozen=True)
class Estimate:
    """A pose and, for a filter, its 3 x 3 covariance over (x, y, theta)."""

    pose: Pose
    covariance: np.ndarray | None = None


class Estimator(Protocol):
    """A localization estimator. `uses_ranges` says it needs UWB ranging on the loop.

    `begin(body)` is called once, when the loop is made, with the body at its start pose (which
    the robot knows). `update(increment, ranges, t0_s, t1_s)` is called at the end of each period
    [t0_s, t1_s] with the wheels' travel (left, right) in metres and the period's ranges.
    """

    uses_ranges: bool

    def begin(self, body: AmrBody) -> None: ...

    def update(self, increment: tuple[float, float], ranges: Sequence[Range], t0_s: float,
               t1_s: float) -> Estimate: ...

    @property
    def pose(self) -> Pose: ...

    @property
    def covariance(self) -> np.ndarray | None: ...


EstimatorFactory = Callable[[UwbConfig | None], Estimator]
#: localization estimators by name: a factory taking the UWB configuration (None without UWB)
ESTIMATORS: Registry[EstimatorFactory] = Registry("localization estimator")


def make_estimator(localization: str | Estimator, uwb: UwbConfig | None) -> Estimator:
    """The estimator `localization` names (built for `uwb`), or the estimator given."""
    if isinstance(localization, str):
        return ESTIMATORS.get(localization)(uwb)
    return localization


def localization_for(localization: str | Estimator, anchors, rng: np.random.Generator,
                     uwb: UwbConfig | None = None) -> tuple[Estimator, UwbRanger | None]:
    """The estimator for a run and, when it uses ranges, the UWB ranger to `anchors` (the
    shipped Pozyx unless `uwb` is given) with a generator spawned from `rng`. Spawning leaves
    `rng`'s own stream alone, so a run without UWB draws exactly what it drew before."""
    if uwb is None and localization in ("uwb", "ekf"):
        uwb = load_uwb()
    estimator = make_estimator(localization, uwb)
    if not estimator.uses_ranges:
        return estimator, None
    if anchors is None:
        raise ValueError(f"localization {localization!r} needs UWB anchors (a scenario's)")
    return estimator, UwbRanger(uwb or UwbConfig(), anchors, rng.spawn(1)[0])


@ESTIMATORS.register("truth")
class TruthEstimator:
    """The true pose, read live from the body."""

    uses_ranges = False
    covariance = None

    def __init__(self, _uwb: UwbConfig | None = None) -> None:
        self._body = None

    def begin(self, body: AmrBody) -> None:
        self._body = body

    @property
    def pose(self) -> Pose:
        return self._body.pose

    def update(self, increment, ranges, t0_s, t1_s) -> Estimate:
        return Estimate(self.pose)


@ESTIMATORS.register("odometry")
class OdometryEstimator(TruthEstimator):
    """The body's own dead reckoning, read live (it counts the ticks as the body settles)."""

    @property
    def pose(self) -> Pose:
        return self._body.odometry.pose


@ESTIMATORS.register("uwb")
class Multilateration:
    """The latest range of each anchor, solved for a position by least squares once three or
    more anchors have answered; until then, and for the heading, the odometry."""

    uses_ranges = True
    covariance = None

    def __init__(self, _uwb: UwbConfig | None = None) -> None:
        self._body = None
        self._latest: dict[int, Range] = {}
        self._xy: tuple[float, float] | None = None

    def begin(self, body: AmrBody) -> None:
        self._body = body

    @property
    def pose(self) -> Pose:
        odo = self._body.odometry.pose
        return odo if self._xy is None else (*self._xy, odo[2])

    def update(self, increment, ranges, t0_s, t1_s) -> Estimate:
        for r in ranges:
            self._latest[r.anchor] = r
        if ranges and len(self._latest) >= 3:
            latest = list(self._latest.values())
            xy = multilaterate(np.array([r.anchor_xy for r in latest]),
                               np.array([r.range_m for r in latest]))
            if xy is not None:
                self._xy = xy
        return Estimate(self.pose)


def multilaterate(anchors: np.ndarray, ranges: np.ndarray) -> tuple[float, float] | None:
    """The position whose distances to `anchors` (N, 2) best fit `ranges` (N,) in least
    squares, or None when the anchors lie on a line.

    Subtracting the first anchor's circle from the others' gives a linear system (exact for
    exact ranges); Gauss-Newton on the ranges themselves then weights every anchor alike, as
    the linear form does not.
    """
    a0, r0 = anchors[0], ranges[0]
    A = 2.0 * (anchors[1:] - a0)
    b = r0 ** 2 - ranges[1:] ** 2 + (anchors[1:] ** 2).sum(axis=1) - (a0 ** 2).sum()
    xy, _res, rank, _sv = np.linalg.lstsq(A, b, rcond=None)
    if rank < 2:
        return None
    for _ in range(GAUSS_NEWTON_STEPS):
        diff = xy - anchors
        dist = np.hypot(diff[:, 0], diff[:, 1])
        if dist.min() < 1e-9:
            break
        J = diff / dist[:, None]
        step, *_ = np.linalg.lstsq(J, ranges - dist, rcond=None)
        xy = xy + step
    return float(xy[0]), float(xy[1])


@ESTIMATORS.register("ekf")
class RangeEkf:
    """An EKF on (x, y, theta) with the odometry's Euler model (Eq. 4.10) and range updates.

    A period's ranges were measured at their own instants: the increment is split at them (the
    wheel speeds are constant over a period, so the motion is spread evenly in time) and each
    range updates the state predicted to its instant. `accepted` and `rejected` count the
    ranges the gate let through and refused.
    """

    uses_ranges = True

    def __init__(self, uwb: UwbConfig | None = None) -> None:
        self.cfg = (uwb or UwbConfig()).ekf
        sigma = max((uwb or UwbConfig()).filter_sigma_m, MIN_FILTER_SIGMA_M)
        self._r = sigma * sigma
        self._gate = math.inf if self.cfg.gate_chi2 is None else self.cfg.gate_chi2
        self.x = np.zeros(3)
        self.P = np.zeros((3, 3))
        self.accepted = self.rejected = 0
        self._wheel_base = 1.0

    def begin(self, body: AmrBody) -> None:
        self.x = np.array(body.pose, dtype=float)
        self._wheel_base = body.odometry.wheel_base_m
        s, h = self.cfg.initial_sigma_m, math.radians(self.cfg.initial_sigma_deg)
        self.P = np.diag([s * s, s * s, h * h])

    @property
    def pose(self) -> Pose:
        return (float(self.x[0]), float(self.x[1]), float(self.x[2]))

    @property
    def covariance(self) -> np.ndarray:
        return self.P

    def update(self, increment, ranges, t0_s, t1_s) -> Estimate:
        span = t1_s - t0_s
        done = 0.0
        for r in ranges:
            f = min(max((r.t_s - t0_s) / span, 0.0), 1.0) if span > 0 else 1.0
            self._predict(increment, f - done)
            done = f
            self._correct(r)
        self._predict(increment, 1.0 - done)
        return Estimate(self.pose, self.P)

    def _predict(self, increment, share: float) -> None:
        """Move the state by `share` of the period's wheel travel, growing the covariance by the
        wheels' noise mapped through the motion."""
        if share <= 0.0:
            return
        dl, dr = share * increment[0], share * increment[1]
        if dl == 0.0 and dr == 0.0:
            return
        cfg, b = self.cfg, self._wheel_base
        ds, dth = 0.5 * (dl + dr), (dr - dl) / b
        x, y, th = self.x
        c, s = math.cos(th), math.sin(th)
        self.x = np.array([x + ds * c, y + ds * s, wrap_angle(th + dth)])
        F = np.array([[1.0, 0.0, -ds * s], [0.0, 1.0, ds * c], [0.0, 0.0, 1.0]])
        G = np.array([[0.5 * c, 0.5 * c], [0.5 * s, 0.5 * s], [-1.0 / b, 1.0 / b]])
        k2, q2 = cfg.wheel_noise_m_per_sqrt_m ** 2, cfg.wheel_scale_std ** 2
        wheel_var = np.array([k2 * abs(dl) + q2 * dl * dl, k2 * abs(dr) + q2 * dr * dr])
        self.P = F @ self.P @ F.T + (G * wheel_var) @ G.T

    def _correct(self, r: Range) -> None:
        """One range: the innovation against the predicted distance, gated, then the update."""
        dx, dy = self.x[0] - r.anchor_xy[0], self.x[1] - r.anchor_xy[1]
        predicted = math.hypot(dx, dy)
        if predicted < 1e-9:
            return   # on the anchor: the range says nothing about the direction
        H = np.array([dx / predicted, dy / predicted, 0.0])
        PH = self.P @ H
        S = float(H @ PH) + self._r
        nu = r.range_m - predicted
        if nu * nu / S > self._gate:
            self.rejected += 1
            return
        self.accepted += 1
        K = PH / S
        self.x = self.x + K * nu
        self.x[2] = wrap_angle(self.x[2])
        P = self.P - np.outer(K, PH)
        self.P = 0.5 * (P + P.T)


def pose_errors(estimated: np.ndarray, true: np.ndarray) -> tuple[float, float]:
    """Root-mean-square position (m) and heading (rad, the short way round) error of the
    estimated poses (N, 3) against the true ones."""
    est, tru = np.asarray(estimated, float), np.asarray(true, float)
    d = est[:, :2] - tru[:, :2]
    heading = np.remainder(est[:, 2] - tru[:, 2] + math.pi, math.tau) - math.pi
    return (float(np.sqrt(np.mean(np.einsum("ij,ij->i", d, d)))),
            float(np.sqrt(np.mean(heading ** 2))))


def localization_rmse(believed, true) -> dict[str, float] | None:
    """`pose_errors` for a result's JSON: position in metres, heading in degrees, rounded;
    None without believed poses."""
    if believed is None:
        return None
    position, heading = pose_errors(believed, true)
    return {"position_m": round(position, 4), "heading_deg": round(math.degrees(heading), 3)}
