"""The schema of a UWB ranging file (`robots/pozyx_uwb.yaml`): the Pozyx tag and anchors of thesis
§4.1.2 (pp. 62-64), and the Kalman filter that fuses their ranges with the odometry (`ekf:`).

The filter's tuning sits beside the ranging it was tuned for: its range noise is the device's
`sigma_m` unless `ekf.range_sigma_m` says otherwise. The defaults are the shipped file, so
`UwbConfig()` is the thesis' system without reading a file. The anchors are the floor's, not
the device's: a scenario's `uwb_anchors:` (`config/scenario.py`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

_SIGMA = {"min": 0.0, "max": 10.0, "unit": "m"}
_PROB = {"min": 0.0, "max": 1.0, "unit": ""}


@dataclass(frozen=True)
class EkfConfig:
    """The extended Kalman filter's model: odometry prediction, one range update at a time.

    Each wheel's travel per period is believed with a variance of `wheel_noise_m_per_sqrt_m`
    squared times the distance rolled (random slip) plus `wheel_scale_std` squared times its
    square (a diameter the nominal geometry gets wrong). A range whose squared innovation over
    its variance (its Mahalanobis distance, chi-square with one degree of freedom) exceeds
    `gate_chi2` is refused as an outlier; no `gate_chi2` takes every range. A blocked anchor's
    ranges run long by less than the gate catches, but all of them: each anchor's innovations
    over their standard deviation are averaged with weight `nlos_innovation_weight` for the
    newest, and while that mean exceeds `nlos_innovation_limit` the anchor's ranges are refused
    (None: never). The start pose is known to within `initial_sigma_m` and `initial_sigma_deg`.
    """

    wheel_noise_m_per_sqrt_m: float = field(default=0.002, metadata=_SIGMA)
    wheel_scale_std: float = field(default=0.003, metadata={"min": 0.0, "max": 1.0, "unit": ""})
    range_sigma_m: float | None = field(default=None, metadata={"gt": 0.0, "max": 10.0,
                                                                "unit": "m"})
    gate_chi2: float | None = field(default=9.0, metadata={"gt": 0.0, "max": 1e6, "unit": ""})
    nlos_innovation_limit: float | None = field(default=1.5, metadata={"gt": 0.0, "max": 1e3,
                                                                       "unit": "sigma"})
    nlos_innovation_weight: float = field(default=0.2, metadata={"gt": 0.0, "max": 1.0,
                                                                 "unit": ""})
    initial_sigma_m: float = field(default=0.05, metadata={"gt": 0.0, "max": 100.0, "unit": "m"})
    initial_sigma_deg: float = field(default=5.0, metadata={"gt": 0.0, "max": 180.0,
                                                            "unit": "deg"})


@dataclass(frozen=True)
class UwbConfig:
    """Time-of-flight ranging from a tag on the robot to fixed anchors.

    The tag ranges to one anchor at a time, round-robin, `rate_hz` ranges a second in all (the
    Pozyx's 60 Hz "divided by the number of fixed anchors"). Each range is the true distance plus
    Gaussian noise of `sigma_m`; a range is lost with probability `dropout`. A range whose
    straight line to its anchor crosses an obstacle (non-line-of-sight) is late: it gains a
    positive `nlos_bias_m` and its noise grows to `nlos_sigma_m`. Ranges are never negative.
    """

    name: str = "Pozyx UWB"
    sigma_m: float = field(default=0.10, metadata=_SIGMA)
    # at most a range every millisecond of simulated time
    rate_hz: float = field(default=60.0, metadata={"gt": 0.0, "max": 1000.0, "unit": "Hz"})
    dropout: float = field(default=0.0, metadata={**_PROB, "max": 0.99,
                                                  "why": "some ranges must arrive"})
    nlos_bias_m: float = field(default=0.30, metadata=_SIGMA)
    nlos_sigma_m: float = field(default=0.20, metadata=_SIGMA)
    ekf: EkfConfig = EkfConfig()

    @property
    def filter_sigma_m(self) -> float:
        """The range noise the filter believes in line of sight."""
        return self.sigma_m if self.ekf.range_sigma_m is None else self.ekf.range_sigma_m
