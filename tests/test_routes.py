"""Route tables for the kit AGV: built from the floor graph, walked back over it, exported."""

import argparse
import csv
import io
import json
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import pytest

import factory_sim.cli as cli
from factory_sim.cli import routes_cmd
from factory_sim.competition import arrangements, run_round
from factory_sim.config.shipped import load_agv, load_layout
from factory_sim.floor import Floor
from factory_sim.routes import Action, Op, WalkError, build_tables, check_tables, export, walk
from factory_sim.routes.actions import ARG_MEANING
from factory_sim.routes.table_router import table_router_for
from factory_sim.routing import router_for

FIRMWARE = Path(__file__).resolve().parents[1] / "firmware"
A = Action


@pytest.fixture(scope="module", params=["sw", "ne"])
def tables(request, field, kit_agv):
    return build_tables(field, kit_agv, request.param)


def test_every_move_of_a_round_has_a_table_from_each_start(tables, field):
    """Start to each slot; each slot to each outgoing slot, machine input and other slot; each
    machine through itself; A's outputs to B's inputs; B's outputs and the outgoing slots on."""
    start = field.starts[tables.start].node
    moves = {(r.source, r.dest): r.case for r in tables.routes}
    assert len(moves) == len(tables.routes) == 4 + 4 * (4 + 4 + 3) + 4 + 2 * 2 + 2 * 4 + 4 * 4
    assert all(moves[start, f"in{k}"] == "to_slot" for k in range(1, 5))
    assert moves["in2", "out3"] == "deliver" and moves["b1_out", "out1"] == "deliver"
    assert moves["in4", "a2_in"] == "to_machine" and moves["a1_out", "b2_in"] == "to_machine"
    assert moves["a2_in", "a2_out"] == "through_machine"
    assert moves["out4", "in1"] == "to_slot"
    assert ("a1_out", "out1") not in moves   # a semi-processed part goes to machine B first
    assert not any(src.startswith("start") and src != start for src, _ in moves)


def test_tables_follow_the_routers_paths(tables, field, kit_agv):
    router = router_for(field, kit_agv)
    for r in tables.routes:
        assert r.nodes == router.route(r.source, r.dest).nodes


def test_walking_every_table_arrives_by_the_routers_path(tables, field):
    """The walker replays each table on the graph: same nodes, same end, magnet on while
    carrying, the type read on arriving at a slot."""
    check_tables(tables, field)
    for r in tables.routes:
        w = walk(field, r.source, tables.heading_at(r.source), r.actions)
        assert w.nodes == r.nodes and w.nodes[-1] == r.dest


def test_a_table_with_a_wrong_count_is_caught(tables, field):
    """One crossing too many in a single table is enough for the check to fail."""
    i, r = next((i, r) for i, r in enumerate(tables.routes)
                if any(a.op is Op.FOLLOW_CENTRE for a in r.actions))
    j = next(j for j, a in enumerate(r.actions) if a.op is Op.FOLLOW_CENTRE)
    actions = (*r.actions[:j], A(Op.FOLLOW_CENTRE, r.actions[j].arg + 1), *r.actions[j + 1:])
    routes = (*tables.routes[:i], replace(r, actions=actions), *tables.routes[i + 1:])
    with pytest.raises(WalkError, match=f"{r.source} -> {r.dest}"):
        check_tables(replace(tables, routes=routes), field)


def test_tables_read_like_the_field(field, kit_agv):
    """From the SW start the first slot is straight up the west line. The third is a right turn
    at the north-west corner and a left into the slot's stub; the crossing 36 mm ahead of the
    start is behind the line sensor (70 mm ahead of the axle), so it is not counted; to turn there
    the robot drives onto it by distance."""
    t = {(r.source, r.dest): r.actions for r in build_tables(field, kit_agv, "sw").routes}
    assert t["start_sw", "in1"] == (A(Op.APPROACH), A(Op.READ))
    assert t["start_sw", "in3"] == (A(Op.FOLLOW_CENTRE, 3), A(Op.TURN_RIGHT, 1),
                                    A(Op.FOLLOW_CENTRE, 2), A(Op.TURN_LEFT, 1), A(Op.APPROACH),
                                    A(Op.READ))
    ne = {(r.source, r.dest): r.actions for r in build_tables(field, kit_agv, "ne").routes}
    assert ne["start_ne", "in4"] == (A(Op.FORWARD, 4), A(Op.TURN_RIGHT, 1),   # onto that crossing
                                     A(Op.FOLLOW_CENTRE, 2), A(Op.TURN_RIGHT, 1), A(Op.APPROACH),
                                     A(Op.READ))


def test_leaving_a_dock_backs_onto_a_close_crossing(field, kit_agv):
    """A slot's stub is 121 mm long: turning about 100 mm back would sweep the sensor over the
    crossing, so the robot backs onto it and turns there. A machine lane (225 mm) leaves room."""
    t = {(r.source, r.dest): r.actions for r in build_tables(field, kit_agv, "sw").routes}
    assert t["in1", "a1_in"] == (A(Op.MAGNET_ON), A(Op.BACK, 12), A(Op.TURN_LEFT, 1),
                                 A(Op.FOLLOW_CENTRE, 1), A(Op.TURN_LEFT, 1), A(Op.APPROACH),
                                 A(Op.MAGNET_OFF))
    assert t["b2_out", "out4"] == (A(Op.MAGNET_ON), A(Op.BACK, 10), A(Op.TURN_ABOUT),
                                   A(Op.FOLLOW_CENTRE, 1), A(Op.TURN_RIGHT, 1), A(Op.APPROACH),
                                   A(Op.MAGNET_OFF))


def test_a_turn_counts_the_lines_it_sweeps_over(field):
    """At the centre crossing, heading north, the east line is the first found turning right
    and the south line the second; the west line is the first turning left."""
    assert walk(field, "n9", 90.0, (A(Op.TURN_RIGHT, 1),)).heading_deg == pytest.approx(0.0)
    assert walk(field, "n9", 90.0, (A(Op.TURN_RIGHT, 2),)).heading_deg == pytest.approx(-90.0)
    assert walk(field, "n9", 90.0, (A(Op.TURN_LEFT, 1),)).heading_deg == pytest.approx(180.0)


def test_edge_following_takes_the_same_lines(tables, field):
    for r in tables.routes:
        edge = tuple(A(Op.FOLLOW_RIGHT, a.arg) if a.op is Op.FOLLOW_CENTRE else a
                     for a in r.actions)
        assert walk(field, r.source, tables.heading_at(r.source), edge).nodes == r.nodes


@pytest.mark.parametrize(("actions", "reason"), [
    ((A(Op.FOLLOW_CENTRE, 9),), "the line ends at in1 after 3 crossings of 9"),
    ((A(Op.FORWARD, 2),), "FORWARD 2 ends between start_sw and n0"),
    ((A(Op.TURN_ABOUT),), "TURN_ABOUT needs the robot part way down a lane"),
    ((A(Op.BACK, 5),), "BACK needs the robot at a dock"),
    ((A(Op.MAGNET_OFF),), "at a dock"),
    ((A(Op.FOLLOW_CENTRE, 1), A(Op.TURN_LEFT, 3)), "only 2 lines to find"),
])
def test_the_walker_refuses_what_the_floor_cannot_do(field, actions, reason):
    with pytest.raises(WalkError, match=reason):
        walk(field, "start_sw", 90.0, actions)


def test_backing_off_past_the_crossing_is_refused(field):
    with pytest.raises(WalkError, match="passes the crossing n3"):
        walk(field, "in1", 90.0, (A(Op.BACK, 13),))


def test_actions_fit_one_byte_each():
    for op in Op:
        a = A(op, 7) if op in ARG_MEANING else A(op)
        assert A.decode(a.code) == a == A.parse(str(a))
    with pytest.raises(ValueError, match="does not fit"):
        A(Op.FOLLOW_CENTRE, 16)
    with pytest.raises(ValueError, match="takes no argument"):
        A(Op.READ, 1)


def test_a_larger_floor_splits_long_follows(kit_agv):
    layout, source = load_layout("factory_grid.yaml")
    floor = Floor(layout, source)
    t = build_tables(floor, kit_agv, "sw")
    check_tables(t, floor)
    assert max(a.arg for r in t.routes for a in r.actions if a.op is Op.FOLLOW_CENTRE) == 15
    with pytest.raises(ValueError, match="export this floor as json or csv"):
        export(t, "c")


def test_json_parses_back_to_the_tables(tables):
    data = json.loads(export(tables, "json"))
    assert data["start"] == tables.start and len(data["routes"]) == len(tables.routes)
    assert data["ops"]["TURN_LEFT"] == {"code": 4, "arg": "lines"}
    for row, r in zip(data["routes"], tables.routes, strict=True):
        assert (row["source"], row["dest"], tuple(row["nodes"])) == (r.source, r.dest, r.nodes)
        assert tuple(A.parse(s) for s in row["actions"]) == r.actions
        assert tuple(A.decode(b) for b in bytes.fromhex(row["bytes"])) == r.actions


def test_csv_parses_back_to_the_tables(tables):
    rows = list(csv.DictReader(io.StringIO(export(tables, "csv"))))
    assert len(rows) == tables.action_bytes
    by_route: dict[int, list] = {}
    for row in rows:
        a = A(Op[row["action"]], int(row["arg"]))
        assert int(row["code"], 16) == a.code
        by_route.setdefault(int(row["route"]), []).append((int(row["step"]), a))
    for i, r in enumerate(tables.routes):
        assert tuple(a for _, a in sorted(by_route[i])) == r.actions


def _dump_program(header: Path) -> str:
    return f"""#define ROUTES_IMPLEMENTATION
#include "{header}"
#include <stdio.h>
int main(void)
{{
    unsigned r, i;
    for (r = 0; r < ROUTE_COUNT; r++) {{
        printf("%u %u", (unsigned)route_source[r], (unsigned)route_dest[r]);
        for (i = route_offset[r]; i < route_offset[r + 1]; i++) {{
            printf(" %02X", (unsigned)route_actions[i]);
        }}
        printf("\\n");
    }}
    return 0;
}}
"""


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on this machine")
def test_the_c_header_compiles_and_holds_the_tables(tables, tmp_path):
    header = tmp_path / "routes.h"
    header.write_text(export(tables, "c"))
    src = tmp_path / "dump.c"
    src.write_text(_dump_program(header))
    exe = tmp_path / "dump"
    subprocess.run(["cc", "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-o", str(exe),
                    str(src)], check=True, capture_output=True, timeout=60)
    lines = subprocess.run([str(exe)], check=True, capture_output=True, text=True,
                           timeout=10).stdout.splitlines()
    ids = {p.name: i for i, p in enumerate(tables.places)}
    assert lines == [" ".join([str(ids[r.source]), str(ids[r.dest]),
                               *(f"{a.code:02X}" for a in r.actions)]) for r in tables.routes]


def test_the_committed_header_is_a_fresh_export(field, kit_agv):
    """firmware/generated/routes.h is committed so the firmware builds without Python; it must
    be what `make -C firmware routes` would write now."""
    fresh = export(build_tables(field, kit_agv, "sw"), "c")
    assert (FIRMWARE / "generated" / "routes.h").read_text() == fresh, \
        "firmware/generated/routes.h is stale: run make -C firmware routes"


@pytest.fixture
def main(monkeypatch):
    """`factory-sim` with the export-routes command, whether or not it is wired in yet."""
    build = cli.build_parser

    def parser():
        p = build()
        sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
        if "export-routes" not in sub.choices:
            routes_cmd.add_parsers(sub)
        return p
    monkeypatch.setattr(cli, "build_parser", parser)
    return cli.main


@pytest.mark.parametrize("fmt", ["c", "json", "csv"])
def test_export_routes_writes_each_format(main, tmp_path, capsys, fmt, field, kit_agv):
    """Into a file, one line says what was written: the file, its routes, actions and bytes."""
    out = tmp_path / f"routes.{fmt}"
    assert main(["export-routes", "--format", fmt, "--start", "ne", "-o", str(out)]) == 0
    tables = build_tables(field, kit_agv, "ne")
    actions = sum(len(r.actions) for r in tables.routes)
    assert capsys.readouterr().out == (
        f"wrote {out}: {len(tables.routes)} routes from start ne, {actions} actions, "
        f"{out.stat().st_size:,} bytes ({fmt})\n")
    text = out.read_text()
    assert "start_ne" in text
    assert main(["export-routes", "--format", fmt, "--start", "ne"]) == 0
    assert capsys.readouterr().out == text


@pytest.mark.parametrize(("args", "needle"), [
    (["--format", "yaml"], "--format"),
    (["--start", "nw"], "--start: 'nw' is not a start area"),
    (["-o", "{tmp}/no/such/dir/routes.h"], "does not exist"),
    (["-o", "{tmp}"], "is a directory"),
    (["-o", "{tmp}/file.txt/routes.h"], "does not exist"),
    (["--layout", "no/such/layout.yaml"], "no/such/layout.yaml"),
])
def test_bad_input_gives_one_line_and_exit_2(main, tmp_path, capsys, args, needle):
    (tmp_path / "file.txt").write_text("")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert main(["export-routes", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert needle in captured.err and "Traceback" not in captured.err


def test_the_tables_drive_the_graph_level_fleet_to_the_same_rounds():
    """With `routes="tables"` every move of every AGV is a table's walk on the floor graph, and
    the rounds are the router's, event for event: the two levels agree on what a route is."""
    floor = Floor(*load_layout())
    for start in ("sw", "ne"):
        for agvs in (1, 2, 3):
            for boxes in arrangements(3):
                by_tables = run_round(3, boxes, agvs, start=start, floor=floor, routes="tables")
                by_router = run_round(3, boxes, agvs, start=start, floor=floor)
                assert by_tables.event_log.records == by_router.event_log.records
                assert by_tables.score == by_tables.max_score
        # only the escapes off the field are the router's: the firmware has no move to a start
        unlisted = table_router_for(floor, load_agv(), start).unlisted
        assert {dst for _, dst in unlisted} <= {floor.starts[start].node}


def test_a_table_router_drives_its_tables_without_searching(monkeypatch):
    """Its routes are the tables' walks, not searches: with the router's search disabled it
    still answers every move between places, with the router's own nodes."""
    floor = Floor(*load_layout())
    agv = load_agv()
    expected = {(a, b): router_for(floor, agv).route(a, b).nodes
                for a in floor.places for b in floor.places if a != b}
    tables = table_router_for(floor, agv, "ne")
    monkeypatch.setattr(tables, "_tree", lambda src: pytest.fail(f"searched from {src}"))
    for (a, b), nodes in expected.items():
        assert tables.route(a, b).nodes == nodes
