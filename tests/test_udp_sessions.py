"""The bridge's sessions, serial-number sequence and value bounds: a sequence number wraps
instead of locking a receiver out, a restarted peer is taken at once, and no number in any
field of any datagram escapes as an exception or a large allocation."""

import math
import struct
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from factory_sim.bridge import RemoteDriver, RobotPeer, SimulatedRobot, check_route
from factory_sim.bridge.gate import GAS_RANGE_PCT, MAX_CLOCK_S
from factory_sim.bridge.protocol import (
    HEADER,
    MAGIC,
    SCAN,
    SERIAL,
    STATE,
    VERSION,
    WHEELS,
    State,
    Wheels,
    decode,
    encode,
    newer,
)
from factory_sim.config.shipped import load_scenario
from factory_sim.limits import MAX_ROUTE_SPAN_M, MAX_ROUTE_WAYPOINTS

WAYPOINTS = ((3.0, 1.2), (6.5, 1.3), (7.0, 3.0), (7.0, 5.5))
FLOOR = ((0.0, 0.0), (20.0, 12.0))      # patrol_factory.yaml's
ANY = frozenset({STATE, SCAN, WHEELS})
TOP = SERIAL - 1
#: what laying the route from anywhere on the floor may take; 10^6 m would take gigabytes
ROUTE_PEAK_BYTES = 8 * 2**20


@pytest.fixture(scope="module")
def scenario():
    return load_scenario("patrol_factory.yaml")[0]


def robot(scenario, amr, seed=0):
    return SimulatedRobot(scenario, amr, leak=None, leak_time_s=0.0, seed=seed)


def state(seq, x=1.2, y=1.2, session=5, t=None):
    return encode(State(seq, 0.04 * seq if t is None else t, x, y, 0.0, 0.0, 0.0, 0, 0,
                        (0.0,) * 4, session))


# --- serial-number order -----------------------------------------------------------------------

@given(st.integers(0, TOP), st.integers(1, 2**31 - 1))
def test_serial_order_is_rfc_1982_on_32_bits(a, d):
    """Within half the number space ahead is newer, across the wrap too; the reverse never."""
    b = (a + d) % SERIAL
    assert newer(b, a) and not newer(a, b) and not newer(a, a)
    assert not newer((a + 2**31) % SERIAL, a)          # undefined: not newer either way


def test_wheels_2_32_minus_1_is_followed_by_0_1_2_and_stale_duplicates_drop(scenario, amr):
    """The lock-out: after a command numbered 2^32 - 1 every later one was refused until a
    restart. Now 0, 1, 2, ... are newer, and every duplicate is stale, before and after."""
    peer = RobotPeer(robot(scenario, amr), lambda d: None, peer=None, lockstep=False)
    rng = np.random.default_rng(3)
    numbers = [TOP - 2, TOP - 1, TOP, *range(0, 80)]
    for i, seq in enumerate(numbers):
        cmd = Wheels(seq, 0.1, 0.1 + 0.001 * i, 0, 9)
        assert peer.receive(encode(cmd)) and peer.command == cmd
        for old in rng.choice(numbers[:i + 1], size=min(i + 1, 3), replace=False):
            assert not peer.receive(encode(Wheels(int(old), 0.2, 0.2, 0, 9)))
        peer.tick()
    assert peer.gate.accepted == len(numbers) == peer.robot.steps
    assert peer.gate.dropped["stale"] == sum(min(i + 1, 3) for i in range(len(numbers)))
    assert peer.gate.sessions == 1 and peer.robot.pose[0] > 1.2 + 0.1


def test_a_long_lockstep_session_wraps_on_both_sides_and_drives_the_same_run(scenario, amr):
    """A controller and a lockstep robot whose numbers both cross 2^32 mid-run drive exactly
    the run of a pair numbering from 1: every command admitted, nothing dropped."""
    traces = []
    for first in (1, TOP - 40):
        to_robot, to_driver = [], []
        bot = RobotPeer(robot(scenario, amr, seed=2), to_driver.append, peer=None,
                        lockstep=True, first_seq=first + 7)
        driver = RemoteDriver(amr, WAYPOINTS, to_robot.append, peer=None, floor=FLOOR,
                              first_seq=first)
        bot.publish()
        while bot.robot.steps < 120:
            for data in to_driver:
                driver.receive(data)
            to_driver.clear()
            for data in to_robot:
                assert bot.receive(data)
            to_robot.clear()
        assert sum(bot.gate.dropped.values()) == sum(driver.gate.dropped.values()) == 0
        traces.append(bot.result().trace)
    assert np.array_equal(*traces)


def test_a_restarted_controller_opens_a_new_session_at_once(scenario, amr):
    """A controller that reached 2^32 - 1 is replaced by one numbering from 1: the robot takes
    every one of its 80 commands, and what the old one sent before its last is dropped."""
    peer = RobotPeer(robot(scenario, amr), lambda d: None, peer=None, lockstep=False)
    assert peer.receive(encode(Wheels(TOP, 0.2, 0.2, 0, 111)))
    applied = 0
    for seq in range(1, 81):
        applied += peer.receive(encode(Wheels(seq, 0.1, 0.1, 0, 222)))
        peer.tick()
    assert applied == 80 and peer.command.session == 222
    for overtaken in (TOP, TOP - 1, TOP - 500):
        assert not peer.receive(encode(Wheels(overtaken, 0.3, 0.3, 0, 111)))
    assert peer.gate.dropped["old_session"] == 3 and peer.gate.sessions == 2


def test_one_datagram_of_a_stray_session_cannot_lock_the_live_controller_out(scenario, amr):
    """A stray WHEELS numbered 2^32 - 1 in a session of its own, amid a live controller's
    commands: the live one's next command takes the robot back, and all 80 are applied."""
    peer = RobotPeer(robot(scenario, amr), lambda d: None, peer=None, lockstep=False)
    applied = 0
    for seq in range(1, 81):
        if seq == 10:
            assert peer.receive(encode(Wheels(TOP, 0.0, 0.0, 0, 666)))
        applied += peer.receive(encode(Wheels(seq, 0.1, 0.1, 0, 1)))
        peer.tick()
    assert applied == 80 and peer.command == Wheels(80, 0.1, 0.1, 0, 1)
    assert peer.gate.sessions == 2 and sum(peer.gate.dropped.values()) == 0


def test_a_restarted_robot_is_followed_by_the_controller(amr):
    """The robot restarts (new session, seq 1) after thousands of STATEs: the controller
    answers its first STATE, and a duplicated STATE of the old run is dropped."""
    sent = []
    driver = RemoteDriver(amr, WAYPOINTS, sent.append, peer=None, floor=FLOOR)
    for seq in range(5000, 5010):
        assert driver.receive(state(seq, session=1))
    assert driver.receive(state(1, session=2)) and len(sent) == 11
    assert not driver.receive(state(5009, session=1))
    assert driver.gate.dropped["old_session"] == 1 and driver.gate.sessions == 2
    commands = [decode(d, ANY) for d in sent]
    assert [c.reply_to for c in commands[-2:]] == [5009, 1]
    assert len({c.session for c in commands}) == 1    # the controller's own session goes on


# --- value bounds ------------------------------------------------------------------------------

def test_a_first_position_of_a_million_metres_is_dropped_without_a_big_allocation(amr):
    sent = []
    driver = RemoteDriver(amr, WAYPOINTS, sent.append, peer=None, floor=FLOOR)
    tracemalloc.start()
    try:
        assert not driver.receive(state(1, x=1e6))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20 and sent == [] and len(driver.route) == 0
    assert driver.gate.dropped["out_of_range"] == 1
    note = driver.gate.notes["out_of_range"]
    assert "STATE x_m" in note and "1e+06" in note and "[0, 20]" in note and "\n" not in note
    assert driver.receive(state(2)) and len(sent) == 1 and len(driver.route) > 10


@pytest.mark.parametrize(("field", "value", "reason"), [
    ("t", -0.04, "out_of_range"), ("t", MAX_CLOCK_S * 2, "out_of_range"),
    ("x", -0.01, "out_of_range"), ("y", 12.01, "out_of_range"),
    ("theta", 3.5, "out_of_range"), ("v", 0.9, "over_limit"),
    ("gas", GAS_RANGE_PCT[1] + 1, "out_of_range"), ("flags", 4, "out_of_range"),
])
def test_each_state_field_has_its_bound(amr, field, value, reason):
    values = {"t": 0.0, "x": 1.2, "y": 1.2, "theta": 0.0, "v": 0.0, "gas": 1.0, "flags": 0,
              field: value}
    data = encode(State(1, values["t"], values["x"], values["y"], values["theta"], values["v"],
                        0.0, 0, values["flags"], (values["gas"],) * 4))
    driver = RemoteDriver(amr, WAYPOINTS, lambda d: None, peer=None, floor=FLOOR)
    assert not driver.receive(data) and driver.gate.dropped[reason] == 1
    assert driver.gate.notes[reason].startswith("STATE ")


def test_a_route_beyond_the_budget_is_refused_before_any_datagram():
    with pytest.raises(ValueError, match="MAX_ROUTE_WAYPOINTS"):
        check_route(FLOOR, [(1.0, 1.0)] * (MAX_ROUTE_WAYPOINTS + 1))
    with pytest.raises(ValueError, match=r"waypoint 2 \(25, 1\) is off the floor"):
        check_route(FLOOR, [(1.0, 1.0), (25.0, 1.0)])
    big = ((0.0, 0.0), (2000.0, 2000.0))
    with pytest.raises(ValueError, match="MAX_ROUTE_SPAN_M"):
        check_route(big, [(1.0, 1.0), (1999.0, 1999.0)])
    corners = [(0.0, 0.0), (20.0, 12.0)] * (MAX_ROUTE_WAYPOINTS // 2)
    assert len(check_route(FLOOR, corners)) == MAX_ROUTE_WAYPOINTS   # the worst that fits


def test_the_worst_route_the_budget_allows_stays_within_its_memory(amr):
    """200 waypoints in opposite corners, laid from the far corner: the most the controller
    can be made to allocate on this floor."""
    corners = [(0.5, 0.5), (19.5, 11.5)] * (MAX_ROUTE_WAYPOINTS // 2)
    driver = RemoteDriver(amr, corners, lambda d: None, peer=None, floor=FLOOR)
    tracemalloc.start()
    try:
        assert driver.receive(state(1, x=20.0, y=0.0))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # ~12 kB a metre of spline (limits.MAX_ROUTE_SPAN_M's comment): 201 legs of 23.3 m
    assert peak < 12_500 * MAX_ROUTE_SPAN_M


# --- any number in any field -------------------------------------------------------------------

NUMBERS = st.one_of(
    st.floats(),                                              # finite, huge, tiny, inf, NaN
    st.integers(-10**400, 10**400),                            # up to 400-digit integers
    st.sampled_from([0, -0.0, 5e-324, 1e-300, -1e300, 1e308, 10**400, -10**400, 2**32 - 1,
                     2**32, 2**16, -1, math.inf, -math.inf, math.nan]),
)
#: every field of every message after the header's magic, version and type: (name, format)
LAYOUTS = {
    STATE: [("session", "I"), ("seq", "I"), ("t_s", "d"), ("x_m", "d"), ("y_m", "d"),
            ("theta_rad", "d"), ("v_left_mps", "d"), ("v_right_mps", "d"), ("ack", "I"),
            ("flags", "H"), ("n", "H"), *((f"gas{i}", "f") for i in range(4))],
    SCAN: [("session", "I"), ("seq", "I"), ("t_s", "d"), ("angle_min_rad", "f"),
           ("angle_step_rad", "f"), ("offset_x_m", "f"), ("offset_y_m", "f"), ("n", "H"),
           *((f"range{i}", "H") for i in range(3))],
    WHEELS: [("session", "I"), ("seq", "I"), ("v_left_mps", "d"), ("v_right_mps", "d"),
             ("reply_to", "I")],
}
GOOD = {
    STATE: [7, 1, 0.04, 1.2, 1.2, 0.0, 0.1, 0.1, 0, 0, 4, 1.0, 2.0, 3.0, 4.0],
    SCAN: [7, 2, 0.04, -2.0, 0.01, 0.1, 0.0, 3, 0, 500, 4000],
    WHEELS: [7, 1, 0.1, 0.1, 1],
}
FIELDS = [(kind, i) for kind, layout in LAYOUTS.items() for i in range(len(layout))]


def on_the_wire(value, code: str):
    """What a sender can put in a field of format `code` when it means `value`: a float that
    overflows is an infinity; an integer field carries any bit pattern."""
    if code in "df":
        try:
            f = float(value)
        except OverflowError:
            f = math.inf if value > 0 else -math.inf
        with np.errstate(over="ignore"):
            return float(np.float32(f)) if code == "f" else f
    bits = 8 * struct.calcsize(code)
    if isinstance(value, float) and not math.isfinite(value):
        return 2**bits - 1
    return int(value) % 2**bits


def datagram(kind: int, values: list) -> bytes:
    layout = LAYOUTS[kind]
    fmt = "<2sBB" + "".join(code for _, code in layout)
    return struct.pack(fmt, MAGIC, VERSION, kind,
                       *(on_the_wire(v, code) for v, (_, code) in zip(values, layout,
                                                                      strict=True)))


@pytest.fixture(scope="module")
def robots(scenario, amr):
    """A real-time and a lockstep robot, each having sent its first STATE."""
    peers = [RobotPeer(robot(scenario, amr), lambda d: None, peer=None, lockstep=lockstep)
             for lockstep in (False, True)]
    for p in peers:
        p.publish()
    return peers


@settings(max_examples=400, deadline=None)
@given(field=st.sampled_from(FIELDS), number=NUMBERS)
def test_any_number_in_any_field_is_a_counted_drop_or_a_normal_reply(amr, robots, field,
                                                                     number):
    """The controller as it receives its first datagram (the pose it lays the route from) and
    both robots: each datagram is admitted with every value in bounds, or dropped under one
    reason; no exception, no big allocation, no command on a drop."""
    kind, i = field
    values = list(GOOD[kind])
    values[i] = number
    data = datagram(kind, values)
    tracemalloc.start()
    try:
        if kind == WHEELS:
            outcomes = []
            for peer in robots:
                before = peer.gate.received - peer.gate.accepted
                admitted = peer.receive(data)
                assert admitted or peer.gate.received - peer.gate.accepted == before + 1
                if admitted:
                    assert max(map(abs, peer.command[1:3])) <= peer.robot.max_wheel_mps
                    peer.tick()
                    assert all(map(math.isfinite, peer.robot.pose))
                outcomes.append(admitted)
        else:
            sent = []
            driver = RemoteDriver(amr, WAYPOINTS, sent.append, peer=None, floor=FLOOR)
            admitted = driver.receive(data)
            assert len(sent) == (admitted and kind == STATE)
            assert admitted or sum(driver.gate.dropped.values()) == 1
            if admitted and kind == STATE:
                msg = decode(data, ANY)
                assert 0 <= msg.x_m <= 20 and 0 <= msg.y_m <= 12 and len(driver.route) > 1
                reply = decode(sent[0], ANY)
                assert max(abs(reply.v_left_mps), abs(reply.v_right_mps)) < 1.0
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < ROUTE_PEAK_BYTES
    assert len(data) >= HEADER.size
