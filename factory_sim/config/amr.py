"""The schema of the thesis AMR definition (`robots/thesis_amr.yaml`): body, wheels, encoders,
point-follower controller and the odometry errors the simulation applies to the wheels."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

# "physical": theta and omega counter-clockwise from the x axis, V_r = V + omega*b/2 (Eq. 4.7's
# signs). "thesis": Eqs. 5.2, 5.4 and 5.5 literally, bearing measured from the y axis towards x
# and V_r = V - omega*b/2, which makes omega clockwise-positive; both steer the robot alike.
Convention = Literal["physical", "thesis"]
# A body from a toy to a forklift: the obstacle grids dilate by half its diagonal.
_SIZE = {"min": 0.01, "max": 5.0, "unit": "m"}
# Real wheels within a factor of two of their nominal diameter.
_RATIO = {"min": 0.5, "max": 2.0, "unit": ""}


@dataclass(frozen=True)
class ControllerConfig:
    """The point follower of thesis §5.3 (Eqs. 5.2-5.8) and its 40 ms loop."""

    v0_mps: float = field(metadata={"min": 0.001, "max": 10.0, "unit": "m/s"})
    gain_per_s: float = field(metadata={"min": 0.01, "max": 1000.0, "unit": "1/s"})
    max_turn_rate_radps: float = field(metadata={"min": 0.01, "max": 100.0,
                                                         "unit": "rad/s"})
    point_reached_m: float = field(metadata={"min": 0.001, "max": 10.0, "unit": "m"})
    slow_down_m: float = field(default=0.10, metadata={"min": 0.001, "max": 10.0, "unit": "m"})
    goal_tolerance_m: float = field(default=0.01,
                                    metadata={"min": 0.0001, "max": 10.0, "unit": "m"})
    # 1 ms to 1 s: a run of `duration / period_s` steps stays within MAX_CONTROL_STEPS
    period_s: float = field(default=0.040, metadata={"min": 0.001, "max": 1.0, "unit": "s"})
    convention: Convention = "physical"

    def validate(self) -> None:
        if self.goal_tolerance_m >= self.slow_down_m:
            raise ValueError("goal_tolerance_m must be below slow_down_m, or the robot never "
                             "decelerates")
        # Near a target at distance d the bearing turns at up to V/d while the robot can turn at
        # min(K, omega_max) per radian of error: slower turning lets it circle the point forever.
        turn = min(self.gain_per_s, self.max_turn_rate_radps)
        closest = min(self.point_reached_m, self.slow_down_m)
        if self.v0_mps >= turn * closest:
            raise ValueError(
                f"v0_mps must be below min(gain_per_s, max_turn_rate_radps) * "
                f"min(point_reached_m, slow_down_m) = {turn * closest:.3f}, or the robot can "
                f"circle a point without reaching it")


@dataclass(frozen=True)
class OdometryErrors:
    """How the real wheels differ from the nominal geometry the odometry assumes (thesis §4.1.3).

    Systematic: each real wheel diameter is `*_diameter_ratio` times the nominal one. Non-
    systematic: every step each wheel's ground travel gets independent Gaussian slip noise whose
    standard deviation grows with the square root of the distance rolled, so the error does not
    depend on the control period. The defaults are a perfect robot.
    """

    left_diameter_ratio: float = field(default=1.0, metadata=_RATIO)
    right_diameter_ratio: float = field(default=1.0, metadata=_RATIO)
    slip_std_m_per_sqrt_m: float = field(default=0.0,
                                         metadata={"min": 0.0, "max": 0.1, "unit": "m/sqrt(m)"})


@dataclass(frozen=True)
class AmrConfig:
    """The differential-drive AMR of thesis §4.1 (Table 4.1) with its controller and encoders."""

    name: str
    width_m: float = field(metadata=_SIZE)
    length_m: float = field(metadata=_SIZE)
    wheel_diameter_m: float = field(metadata={"min": 0.005, "max": 2.0, "unit": "m"})
    wheel_thickness_m: float = field(metadata={"min": 0.001, "max": 1.0, "unit": "m"})
    mass_kg: float = field(metadata={"min": 0.01, "max": 10_000.0, "unit": "kg"})
    wheel_base_m: float = field(metadata=_SIZE)
    controller: ControllerConfig
    encoder_pulses_per_rev: int = field(default=360,
                                        metadata={"min": 1, "max": 1_000_000, "unit": "pulses"})
    odometry_errors: OdometryErrors = OdometryErrors()
