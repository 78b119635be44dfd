"""The factory's AGVs on the control page: where the server says they are is where the patrol's
fleet put them (its event log read back by `Replay`), and they stand still from the alarm on."""

from operator import itemgetter

import numpy as np
import pytest

from factory_sim.config.shipped import load_scenario
from factory_sim.hmi.fleet_view import FleetView
from factory_sim.replay import Replay
from factory_sim.results import EventLog


@pytest.fixture(scope="module")
def factory():
    return load_scenario("patrol_factory.yaml")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_each_frame_puts_every_agv_body_where_the_event_log_has_it(factory, seed):
    scenario, source = factory
    view = FleetView(scenario, source, seed)
    frames = [(t, view.frame(t, alarm=False)["bodies"])
              for t in np.arange(0.04, 90.0, 0.04 * 13)]   # uneven steps across edges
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
    scenario, source = factory
    view = FleetView(scenario, source, 0)
    view.frame(30.0, alarm=False)
    at_alarm = view.frame(31.0, alarm=True)
    later = view.frame(80.0, alarm=True)
    assert at_alarm["stopped_at"] == later["stopped_at"] == 31.0
    assert later["bodies"] == at_alarm["bodies"] and later["delivered"] == at_alarm["delivered"]
    assert view.fleet.run.env.now == pytest.approx(31.0)


def test_the_page_is_told_the_guide_lines_and_fleet_size(factory):
    scenario, source = factory
    drawing = FleetView(scenario, source, 0).drawing()
    assert drawing["agvs"] == scenario.fleet.agvs and drawing["stop_on_alarm"]
    assert len(drawing["lines"]) > 5 and all(len(line) >= 2 for line in drawing["lines"])
