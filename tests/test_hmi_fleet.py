"""The factory's AGVs on the control page: where the server says they are is where the session's
fleet put them (its event log read back by `Replay`), and they stand still from the alarm on."""

from operator import itemgetter

import numpy as np
import pytest

from factory_sim.config.shipped import load_amr, load_scenario
from factory_sim.hmi.fleet_view import FleetView
from factory_sim.hmi.session import PatrolSession
from factory_sim.replay import Replay
from factory_sim.results import EventLog


@pytest.fixture(scope="module")
def factory():
    return load_scenario("patrol_factory.yaml")


def _session(factory, seed: int, **kw) -> PatrolSession:
    scenario, source = factory
    return PatrolSession(scenario, load_amr(), seed=seed, source=source, **kw)


def _run_to(session: PatrolSession, t: float) -> None:
    while session.t_s < t - 1e-9:
        session.step()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_each_frame_puts_every_agv_body_where_the_event_log_has_it(factory, seed):
    scenario, _ = factory
    session = _session(factory, seed)
    view = FleetView(session.model.fleet)
    frames = []
    for t in np.arange(0.04, 90.0, 0.04 * 13):   # uneven steps across edges
        _run_to(session, t)
        frames.append((session.t_s, view.frame()["bodies"]))
    records = sorted(view.fleet.run.log, key=itemgetter(0))
    replay = Replay(list(EventLog(records)), view.fleet.floor)
    body = view.body
    for t, bodies in frames:
        assert len(bodies) == scenario.fleet.agvs
        for agv, drawn in enumerate(bodies):
            pose = replay.agv_pose(agv, t)
            assert (pose is None) == (drawn is None), (t, agv)
            if drawn is None:
                continue
            expected = body.corners(*pose)
            moves = replay.moves.get(agv, [])
            if moves and moves[0][0] <= t:
                assert np.allclose(drawn, expected.ravel(), atol=1e-3), (t, agv)
            else:   # standing where it entered: which way it faces is not known yet
                centre = np.reshape(drawn, (4, 2)).mean(axis=0)
                offset = abs(body.front_m - body.rear_m) + 1e-3
                assert np.hypot(*(centre - expected.mean(axis=0))) <= offset, (t, agv)
    assert frames[-1][1] != frames[len(frames) // 2][1]   # they work meanwhile


def test_the_agvs_stop_where_they_are_at_the_alarm(factory):
    session = _session(factory, 0)
    view = FleetView(session.model.fleet)
    _run_to(session, 30.0)
    assert view.frame()["stopped_at"] is None
    session.trigger_leak(xy=session.pose[:2])   # at the robot: the alarm is raised at once
    while not session.alarm:
        session.step()
    at_alarm = view.frame()
    _run_to(session, 80.0)
    later = view.frame()
    assert at_alarm["stopped_at"] == later["stopped_at"] == pytest.approx(session.detection_time_s)
    assert later["bodies"] == at_alarm["bodies"] and later["delivered"] == at_alarm["delivered"]
    assert session.model.env.now == pytest.approx(80.0)


def test_the_page_is_told_the_guide_lines_and_fleet_size(factory):
    scenario, _ = factory
    drawing = FleetView(_session(factory, 0).model.fleet).drawing()
    assert drawing["agvs"] == scenario.fleet.agvs and drawing["stop_on_alarm"]
    assert len(drawing["lines"]) > 5 and all(len(line) >= 2 for line in drawing["lines"])
