"""The kit AGV's action vocabulary and its one-byte encoding (opcode in the high nibble,
argument in the low one), shared by the exporters and, through the C header, the firmware."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

ARG_MAX = 15
DISTANCE_UNIT_MM = 10   # the unit of BACK and FORWARD


class Op(IntEnum):
    """Opcodes. 0 and 13-15 are unused, so erased or garbled flash reads as an error."""

    FOLLOW_CENTRE = 1   # follow the line's centre until `arg` crossings
    FOLLOW_LEFT = 2     # follow the line's left edge until `arg` crossings
    FOLLOW_RIGHT = 3    # follow the line's right edge until `arg` crossings
    TURN_LEFT = 4       # turn in place counter-clockwise until the `arg`-th line is found
    TURN_RIGHT = 5      # turn in place clockwise until the `arg`-th line is found
    TURN_ABOUT = 6      # turn in place until the line behind is found (after backing off a dock)
    APPROACH = 7        # follow the centre, straight over crossings, until the switch touches
    MAGNET_ON = 8
    MAGNET_OFF = 9
    BACK = 10           # reverse `arg` x 10 mm
    READ = 11           # read the touched part's type (RFID)
    FORWARD = 12        # follow the line `arg` x 10 mm, onto a crossing the sensor is already past


#: what the argument of each opcode counts; opcodes missing here take no argument
ARG_MEANING = {Op.FOLLOW_CENTRE: "crossings", Op.FOLLOW_LEFT: "crossings",
               Op.FOLLOW_RIGHT: "crossings", Op.TURN_LEFT: "lines", Op.TURN_RIGHT: "lines",
               Op.BACK: f"units of {DISTANCE_UNIT_MM} mm",
               Op.FORWARD: f"units of {DISTANCE_UNIT_MM} mm"}
FOLLOWS = (Op.FOLLOW_CENTRE, Op.FOLLOW_LEFT, Op.FOLLOW_RIGHT)


@dataclass(frozen=True)
class Action:
    """One step of a route table; the constructor refuses arguments that do not fit a byte."""

    op: Op
    arg: int = 0

    def __post_init__(self):
        if self.op in ARG_MEANING:
            if not 1 <= self.arg <= ARG_MAX:
                raise ValueError(f"{self.op.name}: argument {self.arg} does not fit a table "
                                 f"byte (1..{ARG_MAX} {ARG_MEANING[self.op]})")
        elif self.arg:
            raise ValueError(f"{self.op.name} takes no argument, got {self.arg}")

    @property
    def code(self) -> int:
        return self.op << 4 | self.arg

    @classmethod
    def decode(cls, code: int) -> Action:
        return cls(Op(code >> 4), code & 0x0F)

    @classmethod
    def parse(cls, text: str) -> Action:
        """'FOLLOW_CENTRE 4' or 'READ' -> an action (the form the exports write)."""
        name, _, arg = text.strip().partition(" ")
        try:
            op = Op[name]
        except KeyError:
            raise ValueError(f"unknown action {name!r}") from None
        return cls(op, int(arg) if arg else 0)

    def __str__(self) -> str:
        return f"{self.op.name} {self.arg}" if self.op in ARG_MEANING else self.op.name
