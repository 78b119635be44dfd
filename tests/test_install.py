"""factory-sim installed as a user installs it, from a wheel and not a checkout: the firmware in
the loop builds from the sources the package carries, into the user's cache."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: what a wheel is not built from: environments, caches, earlier build outputs
NOT_SOURCES = shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info",
                                     "__pycache__", ".hypothesis", ".pytest_cache",
                                     ".ruff_cache", "results", "test-artifacts")


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """A fresh environment with factory-sim installed from its wheel. Its dependencies are
    this environment's, reached by path, so nothing is downloaded."""
    root = tmp_path_factory.mktemp("install")
    shutil.copytree(REPO, root / "src", ignore=NOT_SOURCES)   # the build writes beside them
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                    str(root / "wheel"), str(root / "src")], check=True, capture_output=True,
                   timeout=600)
    (wheel,) = (root / "wheel").glob("factory_sim-*.whl")
    venv.create(root / "env", with_pip=False)
    env = root / "env"
    site = Path(subprocess.run([str(env / "bin" / "python"), "-c",
                                "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               check=True, capture_output=True, text=True).stdout.strip())
    (site / "dependencies.pth").write_text(sysconfig.get_path("purelib") + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(env / "bin" / "python"),
                    "install", "-q", "--no-deps", str(wheel)], check=True, capture_output=True,
                   timeout=600)
    return env


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("make") is None or shutil.which("cc") is None,
                    reason="make and a C compiler (cc) are needed")
def test_the_firmware_in_the_loop_runs_from_an_install_outside_a_checkout(installed, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run = {"cwd": elsewhere, "capture_output": True, "text": True, "timeout": 300,
           "env": {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path),
                   "XDG_CACHE_HOME": str(tmp_path / "cache")}}
    where = subprocess.run([str(installed / "bin" / "python"), "-c",
                            "from factory_sim.hil import builds; print(builds.SOURCES)"],
                           check=True, **run).stdout.strip()
    assert Path(where).is_relative_to(installed)   # the package's sources, not the checkout's
    done = subprocess.run([str(installed / "bin" / "factory-sim"), "round", "3", "--boxes",
                           "RGBB", "--firmware", "host", "--json"], **run)
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout)
    assert (got["score"], got["max_score"], got["finished"]) == (4, 4, True)
    assert got["firmware"]["state"] == "finished"
    assert "building the firmware" in done.stderr
    assert list((tmp_path / "cache" / "factory-sim" / "firmware").glob("host-sw-*/host/hil"))
