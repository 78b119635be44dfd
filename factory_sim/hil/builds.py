"""Where the firmware builds are, and how to make a missing one."""

from __future__ import annotations

from pathlib import Path

FIRMWARE_DIR = Path(__file__).resolve().parents[2] / "firmware"
KINDS = ("host", "avr")


class FirmwareMissing(FileNotFoundError):
    """A firmware build that has not been made; the message says how to make it."""


def _build(start: str, firmware_dir: Path | None) -> Path:
    build = (firmware_dir or FIRMWARE_DIR) / "build"
    return build if start == "sw" else build / start


def host_binary(start: str, firmware_dir: Path | None = None) -> Path:
    """The host build speaking the HiL frames, with the tables of start area `start`."""
    return _build(start, firmware_dir) / "host" / "hil"


def avr_files(start: str, firmware_dir: Path | None = None) -> tuple[Path, Path]:
    """The simavr harness, and the AVR HiL image with the tables of start area `start`."""
    return (_build("sw", firmware_dir) / "sim" / "hil_avr",
            _build(start, firmware_dir) / "avr" / "hil.elf")


def build_command(kind: str, start: str) -> str:
    """How to make the build `firmware_command` needs."""
    if kind == "host":
        return "make -C firmware host" if start == "sw" else f"make -C firmware hil-{start}"
    extra = "" if start == "sw" else f" avr-{start}"
    return f"make -C firmware avr avr-sim{extra}"


def firmware_command(kind: str, start: str, firmware_dir: Path | None = None) -> list[str]:
    """The command that runs firmware `kind` in the loop; FirmwareMissing when it is not built."""
    if kind not in KINDS:
        raise ValueError(f"--firmware: {kind!r} is not a firmware build (use host or avr)")
    if kind == "host":
        files: tuple[Path, ...] = (host_binary(start, firmware_dir),)
    else:
        files = avr_files(start, firmware_dir)
    for f in files:
        if not f.is_file():
            raise FirmwareMissing(f"--firmware {kind}: {f} is missing; build it with "
                                  f"`{build_command(kind, start)}`")
    return [str(f) for f in files]
