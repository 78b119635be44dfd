"""The UDP robot's body is solid: walls, obstacles and the floor's edge stop it at the contact,
and each push is one collision, flagged in STATE and counted in the run's summary."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.bridge import RobotPeer, SimulatedRobot, wheel_limit_mps
from factory_sim.bridge.protocol import FLAG_CONTACT, STATE, Wheels, decode, encode
from factory_sim.config.shipped import load_amr, load_scenario
from factory_sim.world import scenario_space
from factory_sim.world.footprint import FootprintChecker, rectangle

AMR = load_amr()
FLOOR, _ = load_scenario("patrol_factory.yaml")     # press_1 spans x 2.5-6.0, y 2.5-4.8
V_MAX = wheel_limit_mps(AMR)


def robot_at(x, y, heading_deg, seed=0, scenario=FLOOR) -> SimulatedRobot:
    placed = dataclasses.replace(scenario, start=(x, y), start_heading_deg=heading_deg)
    return SimulatedRobot(placed, AMR, leak=None, leak_time_s=0.0, seed=seed)


def truth(scenario=FLOOR) -> FootprintChecker:
    """An independent pymunk check of the footprint against the true geometry."""
    return FootprintChecker(scenario_space(scenario), AMR)


def on_floor(pose, scenario=FLOOR) -> bool:
    corners = np.array(rectangle(pose, AMR.length_m, AMR.width_m))
    return bool((corners >= np.array(scenario.bounds_min) - 1e-9).all()
                and (corners <= np.array(scenario.bounds_max) + 1e-9).all())


@pytest.mark.parametrize("seed", range(4))
def test_driving_straight_at_a_wall_stops_at_it_and_counts_one_collision(seed):
    """Full speed at press_1's west face for 10 s: never inside it, stopped within a millimetre
    of it, flagged in contact, and one collision however long it pushes."""
    robot, check = robot_at(1.0, 3.6, 0.0, seed=seed), truth()
    for _ in range(250):
        robot.step(V_MAX, V_MAX)
        assert not check.hits(robot.pose)
    front = max(x for x, _ in rectangle(robot.pose, AMR.length_m, AMR.width_m))
    assert 2.5 - 1e-3 < front <= 2.5
    assert robot.contact and robot.collisions == 1
    for _ in range(25):                  # back away: clear again
        robot.step(-V_MAX, -V_MAX)
    assert not robot.contact and robot.pose[0] < 2.0
    for _ in range(100):                 # and push again: a second collision
        robot.step(V_MAX, V_MAX)
        assert not check.hits(robot.pose)
    assert robot.contact and robot.collisions == 2


@settings(max_examples=40, deadline=None)
@given(x=st.floats(0.3, 19.7), y=st.floats(0.3, 11.7), heading=st.floats(-180, 180),
       left=st.floats(-1, 1), right=st.floats(-1, 1), seed=st.integers(0, 2**16))
def test_no_command_takes_the_body_into_an_obstacle_or_off_the_floor(x, y, heading, left,
                                                                     right, seed):
    """From any clear pose, constant wheel speeds within the limit for 8 s (up to 5.7 m): the
    footprint never overlaps an obstacle and every corner stays on the floor."""
    check = truth()
    pose = (x, y, math.radians(heading))
    if check.hits(pose):
        return
    robot = robot_at(x, y, heading, seed=seed)
    for _ in range(200):
        robot.step(left * V_MAX, right * V_MAX)
        assert not check.hits(robot.pose)
        assert on_floor(robot.pose)


def test_a_robot_placed_against_the_fence_backs_out_but_never_goes_deeper():
    """The thesis starts overlap the floor's edge at 45 degrees: reversing into the corner
    leaves the body where it is; driving on leaves the contact, and coming back stops at it."""
    scenario, _ = load_scenario("thesis_avoid_1.yaml")
    robot = robot_at(0.2, 0.2, 45.0, scenario=scenario)
    assert robot.contact

    def reach_out(pose):      # how far the footprint sticks out past the floor's south-west
        corners = np.array(rectangle(pose, AMR.length_m, AMR.width_m))
        return float(max(0.0, -corners.min()))

    start = reach_out(robot.pose)
    for _ in range(50):
        robot.step(-V_MAX, -V_MAX)
        assert reach_out(robot.pose) <= start + 1e-9
    # still the contact it was placed in, which is reported but is not a collision
    assert robot.contact and robot.collisions == 0
    for _ in range(25):
        robot.step(V_MAX, V_MAX)
    assert not robot.contact and not truth(scenario).hits(robot.pose)
    for _ in range(50):                   # back into the corner: now it is one
        robot.step(-V_MAX, -V_MAX)
        assert not truth(scenario).hits(robot.pose)
    assert robot.contact and robot.collisions == 1


def test_state_flags_the_contact_and_the_summary_counts_it():
    """Over the datagrams, in lockstep: WHEELS at the wall, STATE says the body touches."""
    sent = []
    peer = RobotPeer(robot_at(1.0, 3.6, 0.0), sent.append, peer=None, lockstep=True)
    peer.publish()
    for seq in range(1, 101):
        assert peer.receive(encode(Wheels(seq, V_MAX, V_MAX, seq)))
    states = [m for m in (decode(d, frozenset({STATE})) for d in sent)]
    touching = [bool(s.flags & FLAG_CONTACT) for s in states]
    assert not touching[0] and touching[-1]
    assert all(s.pose[0] + AMR.length_m / 2 <= 2.5 + 1e-9 for s in states)
    assert peer.result().collisions == 1
