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
            xy = multilaterate([r.anchor_xy for r in latest], [r.range_m for r in latest])
            if xy is not None:
                self._xy = xy
        return Estimate(self.pose)


def multilaterate(anchors, ranges) -> tuple[float, float] | None:
    """The position whose distances to `anchors` ((N, 2) metres) best fit `ranges` (N) in
    least squares, or None when the anchors lie on a line.

    Subtracting the first anchor's circle from the others' gives a linear system (exact for
    exact ranges); Gauss-Newton on the ranges themselves then weights every anchor alike, as
    the linear form does not. Two unknowns: the normal equations are written out on floats.
    """
    pts = np.asarray(anchors, dtype=float).reshape(-1, 2).tolist()
    rs = np.asarray(ranges, dtype=float).ravel().tolist()
    (x0, y0), r0 = pts[0], rs[0]
    rows = [(2.0 * (x - x0), 2.0 * (y - y0),
             r0 * r0 - r * r + x * x + y * y - x0 * x0 - y0 * y0)
            for (x, y), r in zip(pts[1:], rs[1:], strict=True)]
    xy = _normal_solve(rows)
    if xy is None:
        return None
    for _ in range(GAUSS_NEWTON_STEPS):
        rows = []
        for (ax, ay), r in zip(pts, rs, strict=True):
            dx, dy = xy[0] - ax, xy[1] - ay
            dist = math.hypot(dx, dy)
            if dist < 1e-9:
                return xy
            rows.append((dx / dist, dy / dist, r - dist))
        step = _normal_solve(rows)
        if step is None:
            break
        xy = (xy[0] + step[0], xy[1] + step[1])
    return xy


def _normal_solve(rows) -> tuple[float, float] | None:
    """The least-squares (u, v) of the equations a u + b v = c given as rows (a, b, c), from
    the normal equations (well conditioned for anchors that span the floor); None when they
    are singular."""
    saa = sab = sbb = sac = sbc = 0.0
    for a, b, c in rows:
        saa += a * a
        sab += a * b
        sbb += b * b
        sac += a * c
        sbc += b * c
    det = saa * sbb - sab * sab
    if det <= 1e-12 * max(saa * sbb, 1e-300):
        return None
    return ((sbb * sac - sab * sbc) / det, (saa * sbc - sab * sac) / det)


@ESTIMATORS.register("ekf")
class RangeEkf:
    """An EKF on (x, y, theta) with the odometry's Euler model (Eq. 4.10) and range updates.

    A period's ranges were measured at their own instants: the increment is split at them (the
    wheel speeds are constant over a period, so the motion is spread evenly in time) and each
    range updates the state predicted to its instant. Two tests keep late (NLOS) ranges out: the
    gate refuses a range whose innovation is improbable on its own, and each anchor's recent
    normalised innovations are averaged (an exponential mean), so an anchor whose ranges run
    long by less than the gate, as one behind a machine does, is refused until they no longer
    do. `accepted` and `rejected` count the ranges taken and refused.

    The algebra is written out on floats: a 3 x 3 matrix is too small for numpy to pay, and the
    filter must cost well under the 40 ms loop's share of a patrol's wall time.
    """

    uses_ranges = True

    def __init__(self, uwb: UwbConfig | None = None) -> None:
        uwb = uwb or UwbConfig()
        self.cfg = uwb.ekf
        sigma = max(uwb.filter_sigma_m, MIN_FILTER_SIGMA_M)
        self._r = sigma * sigma
        self._gate = math.inf if self.cfg.gate_chi2 is None else self.cfg.gate_chi2
        self._bias_limit = (math.inf if self.cfg.nlos_innovation_limit is None
                            else self.cfg.nlos_innovation_limit)
        self._s = [0.0, 0.0, 0.0]
        self._p = [[0.0] * 3 for _ in range(3)]
        self.innovation_mean: dict[int, float] = {}
        self.accepted = self.rejected = 0
        self._wheel_base = 1.0

    def begin(self, body: AmrBody) -> None:
        self.x = np.array(body.pose, dtype=float)
        self._wheel_base = body.odometry.wheel_base_m
        s, h = self.cfg.initial_sigma_m, math.radians(self.cfg.initial_sigma_deg)
        self.P = np.diag([s * s, s * s, h * h])

    @property
    def x(self) -> np.ndarray:
        return np.array(self._s)

    @x.setter
    def x(self, value) -> None:
        self._s = [float(v) for v in value]

    @property
    def P(self) -> np.ndarray:
        return np.array(self._p)

    @P.setter
    def P(self, value) -> None:
        self._p = [[float(v) for v in row] for row in np.asarray(value)]

    @property
    def pose(self) -> Pose:
        return (self._s[0], self._s[1], self._s[2])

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
        """Move the state by `share` of the period's wheel travel; the covariance becomes
        F P F^T + G W G^T, F the motion's Jacobian and W the wheels' travel variances."""
        if share <= 0.0:
            return
        dl, dr = share * increment[0], share * increment[1]
        if dl == 0.0 and dr == 0.0:
            return
        cfg, base = self.cfg, self._wheel_base
        ds = 0.5 * (dl + dr)
        x, y, th = self._s
        c, s = math.cos(th), math.sin(th)
        self._s = [x + ds * c, y + ds * s, wrap_angle(th + (dr - dl) / base)]
        a, b = -ds * s, ds * c     # F = [[1, 0, a], [0, 1, b], [0, 0, 1]]
        p = self._p
        p00, p01, p02, p11, p12, p22 = p[0][0], p[0][1], p[0][2], p[1][1], p[1][2], p[2][2]
        k2, q2 = cfg.wheel_noise_m_per_sqrt_m ** 2, cfg.wheel_scale_std ** 2
        vl, vr = k2 * abs(dl) + q2 * dl * dl, k2 * abs(dr) + q2 * dr * dr
        u, w = vl + vr, (vr - vl) / base
        n00 = p00 + 2 * a * p02 + a * a * p22 + 0.25 * c * c * u
        n01 = p01 + a * p12 + b * p02 + a * b * p22 + 0.25 * c * s * u
        n02 = p02 + a * p22 + 0.5 * c * w
        n11 = p11 + 2 * b * p12 + b * b * p22 + 0.25 * s * s * u
        n12 = p12 + b * p22 + 0.5 * s * w
        n22 = p22 + u / (base * base)
        self._p = [[n00, n01, n02], [n01, n11, n12], [n02, n12, n22]]

    def _correct(self, r: Range) -> None:
        """One range: the innovation against the predicted distance, its anchor's running
        mean, the two tests, then the update P - (P H^T)(P H^T)^T / S."""
        x, y, th = self._s
        dx, dy = x - r.anchor_xy[0], y - r.anchor_xy[1]
        predicted = math.hypot(dx, dy)
        if predicted < 1e-9:
            return   # on the anchor: the range says nothing about the direction
        hx, hy = dx / predicted, dy / predicted
        p = self._p
        ph = (p[0][0] * hx + p[0][1] * hy, p[0][1] * hx + p[1][1] * hy,
              p[0][2] * hx + p[1][2] * hy)
        S = hx * ph[0] + hy * ph[1] + self._r
        nu = r.range_m - predicted
        weight = self.cfg.nlos_innovation_weight
        mean = (1 - weight) * self.innovation_mean.get(r.anchor, 0.0) + weight * nu / math.sqrt(S)
        self.innovation_mean[r.anchor] = mean
        if nu * nu / S > self._gate or mean > self._bias_limit:
            self.rejected += 1
            return
        self.accepted += 1
        k = nu / S
        self._s = [x + ph[0] * k, y + ph[1] * k, wrap_angle(th + ph[2] * k)]
        self._p = [[p[i][j] - ph[i] * ph[j] / S for j in range(3)] for i in range(3)]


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
