"""The schema of a floor-level AGV definition (`robots/*.yaml`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property


@dataclass(frozen=True)
class AgvConfig:
    """A line-following AGV: its size, speeds and the durations of its pick and drop manoeuvres."""

    name: str
    length_m: float = field(metadata={"gt": 0})
    width_m: float = field(metadata={"gt": 0})
    wheel_diameter_m: float = field(metadata={"gt": 0})
    track_m: float = field(metadata={"gt": 0})
    tool_offset_m: float = field(metadata={"min": 0})
    line_speed_mps: float = field(default=0.2, metadata={"gt": 0})
    turn_rate_dps: float = field(default=85.0, metadata={"gt": 0})
    rfid_read_s: float = field(default=0.3, metadata={"min": 0})
    magnet_s: float = field(default=0.2, metadata={"min": 0})
    back_off_m: float = field(default=0.10, metadata={"min": 0})
    back_speed_mps: float = field(default=0.2, metadata={"gt": 0})

    def turn_s(self, angle_deg: float) -> float:
        """Time to turn in place by `angle_deg` (sign ignored)."""
        return abs(angle_deg) / self.turn_rate_dps

    @cached_property
    def leave_dock_s(self) -> float:
        """Back off and turn about after touching a part or a slot (asked after every one)."""
        return self.back_off_m / self.back_speed_mps + self.turn_s(180.0)
