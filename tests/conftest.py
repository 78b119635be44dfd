"""Shared fixtures: the shipped field and robots, built once per test session."""

import pytest

from factory_sim.config.shipped import load_agv, load_amr, load_layout
from factory_sim.floor import Floor


@pytest.fixture(scope="session")
def field() -> Floor:
    layout, source = load_layout()
    return Floor(layout, source)


@pytest.fixture(scope="session")
def kit_agv():
    return load_agv()


@pytest.fixture(scope="session")
def amr():
    return load_amr()
