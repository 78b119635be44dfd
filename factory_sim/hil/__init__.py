"""The kit AGV's firmware in the loop: the line-following robot at the continuous level, the
serial HiL link to the firmware, and competition rounds driven by it."""

from .kit_robot import KitRobot, WheelErrors
from .link import FirmwareLink, LinkClosed
from .round_loop import HilRoundResult, run_hil_round

__all__ = ["FirmwareLink", "HilRoundResult", "KitRobot", "LinkClosed", "WheelErrors",
           "run_hil_round"]
