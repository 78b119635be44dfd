"""Where the firmware builds are, and how to make a missing one."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from factory_sim.errors import FactorySimError

FIRMWARE_DIR = Path(__file__).resolve().parents[2] / "firmware"
KINDS = ("host", "avr")


class FirmwareMissing(FactorySimError, FileNotFoundError):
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


def build_targets(kind: str, start: str) -> list[str]:
    """The make targets of the build `firmware_command` needs."""
    if kind == "host":
        return ["host"] if start == "sw" else [f"hil-{start}"]
    return ["avr", "avr-sim", *([] if start == "sw" else [f"avr-{start}"])]


def build_command(kind: str, start: str) -> str:
    """How to make the build `firmware_command` needs, as a user would type it."""
    return "make -C firmware " + " ".join(build_targets(kind, start))


def make_build(kind: str, start: str, firmware_dir: Path | None = None) -> None:
    """Make a missing build with the firmware's Makefile; FirmwareMissing, with make's last
    word, when it cannot be made (no toolchain, no checkout)."""
    folder = firmware_dir or FIRMWARE_DIR
    if not (folder / "Makefile").is_file():
        raise FirmwareMissing(f"--firmware {kind}: no firmware sources at {folder} to build "
                              f"from; `{build_command(kind, start)}` in a checkout of "
                              "factory-sim makes it")
    print(f"factory-sim: building the firmware: {build_command(kind, start)}", file=sys.stderr)
    try:
        done = subprocess.run(["make", "-s", "-C", str(folder), *build_targets(kind, start)],
                              capture_output=True, text=True)
    except FileNotFoundError:
        raise FirmwareMissing(f"--firmware {kind}: `make` is not installed") from None
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["make failed"])[-1]
        raise FirmwareMissing(f"--firmware {kind}: `{build_command(kind, start)}` failed: "
                              f"{last}")


#: the sources of the link's two ends: a build older than these may speak an older frame format
LINK_SOURCES = ("src/frames.h", "src/frames.c", "src/hal_link.c", "src/link.h")
HARNESS_SOURCES = ("sim/hil_avr.c",)


def _older_than_its_link(files: tuple[Path, ...], folder: Path) -> bool:
    """Whether a build predates the link sources it is made from (when they are there)."""
    for f, names in zip(files, (LINK_SOURCES,) if len(files) == 1 else
                        (HARNESS_SOURCES, LINK_SOURCES), strict=True):
        sources = [folder / n for n in names if (folder / n).is_file()]
        if sources and f.stat().st_mtime < max(p.stat().st_mtime for p in sources):
            return True
    return False


def firmware_command(kind: str, start: str, firmware_dir: Path | None = None,
                     build: bool = False) -> list[str]:
    """The command that runs firmware `kind` in the loop. A build not made yet, or older than
    the link's sources, is made when `build` is set; otherwise, or when it cannot be made,
    FirmwareMissing says how to make it."""
    if kind not in KINDS:
        raise ValueError(f"--firmware: {kind!r} is not a firmware build (use host or avr)")
    if kind == "host":
        files: tuple[Path, ...] = (host_binary(start, firmware_dir),)
    else:
        files = avr_files(start, firmware_dir)
    missing = [f for f in files if not f.is_file()]
    if build and (missing or _older_than_its_link(files, firmware_dir or FIRMWARE_DIR)):
        make_build(kind, start, firmware_dir)
        missing = [f for f in files if not f.is_file()]
    if missing:
        raise FirmwareMissing(f"--firmware {kind}: {missing[0]} is missing; build it with "
                              f"`{build_command(kind, start)}`")
    return [str(f) for f in files]
