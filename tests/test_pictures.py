"""The pictures say what they show: labelled places, scales, steady axes, where parts ended."""

import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace

import pytest
from matplotlib.colors import to_rgba

from factory_sim import run_round
from factory_sim.config.shipped import load_layout
from factory_sim.floor import Floor
from factory_sim.shift import run_shift
from factory_sim.viz.animate import UNREAD, animation_frames
from factory_sim.viz.floor_plot import PART_COLOURS
from factory_sim.viz.hil_plot import hil_figure, part_ends
from factory_sim.viz.shift_plot import shift_figure, width_samples

FIRMWARE = Path(__file__).resolve().parents[1] / "firmware"


@pytest.fixture(scope="module")
def grid():
    return Floor(*load_layout("factory_grid.yaml"))


@pytest.fixture(scope="module")
def shift_fig(grid):
    return shift_figure(run_shift(agvs=4, hours=0.25, seed=1, floor=grid), grid)


def test_the_utilisation_axis_ticks_are_the_agv_ids(shift_fig):
    bars = shift_fig.axes[2]
    assert list(bars.get_xticks()) == [0, 1, 2, 3]
    shift_fig.canvas.draw()
    assert [t.get_text() for t in bars.get_xticklabels()] == ["0", "1", "2", "3"]


def test_the_shift_legend_names_the_places_and_scales_the_widths(shift_fig):
    texts = [t.get_text() for t in shift_fig.axes[0].get_legend().get_texts()]
    for name in ("incoming warehouse", "outgoing warehouse", "machine input", "machine output",
                 "parking bay", "machine"):
        assert name in texts
    widths = [t for t in texts if t.endswith(" traversals")]
    assert len(widths) == 3
    counts = [int(t.split()[0]) for t in widths]
    assert counts == sorted(counts) and counts[0] < counts[-1]


def test_the_width_samples_end_at_the_busiest_lane():
    assert width_samples(93) == [9, 46, 93]
    assert width_samples(1) == [1]


def test_every_lane_is_drawn_even_the_unused_depot_stubs(shift_fig, grid):
    drawn = {frozenset(map(tuple, zip(*line.get_data(), strict=True)))
             for line in shift_fig.axes[0].lines if len(line.get_xdata()) == 2}
    for start in grid.starts.values():
        for nb in grid.graph.neighbors(start.node):
            assert frozenset((grid.pos[start.node], grid.pos[nb])) in drawn


@pytest.fixture(scope="module")
def animation(field):
    r = run_round(3, "RGBB", 2, floor=field)
    return animation_frames(list(r.event_log), field, title="Round 3 RGBB", step_s=1.0)


def test_the_animation_axes_do_not_move_between_frames(animation):
    fig, draw, frames = animation
    ax = fig.axes[0]
    seen = set()
    for k in (0, 1, 2, 3, frames // 2, frames - 1):
        draw(k)
        fig.canvas.draw()
        seen.add((ax.get_xlim(), ax.get_ylim(), tuple(ax.get_position().bounds)))
    assert len(seen) == 1


def test_empty_places_are_hollow_and_unread_parts_grey(animation, field):
    fig, draw, _ = animation
    ax = fig.axes[0]
    draw(0)
    slots = [line for line in ax.lines if line.get_marker() == "s" and len(line.get_xdata())]
    assert len(slots) == len(field.places)
    assert all(line.get_markerfacecolor() == "none" for line in slots)
    boxes = ax.collections[0]
    assert len(boxes.get_offsets()) == 4
    assert {tuple(c) for c in boxes.get_facecolors()} == {to_rgba(UNREAD)}
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "empty place" in texts and "part, type not read yet" in texts


def test_the_animation_labels_the_start_areas(animation, field):
    texts = {t.get_text() for t in animation[0].axes[0].texts}
    assert {f"start {name}" for name in field.starts} <= texts


def test_a_part_ends_where_it_was_last_put_or_where_the_robot_stopped(field):
    log = [{"t": 0, "kind": "part", "part": 0, "place": "in1"},
           {"t": 0, "kind": "part", "part": 1, "place": "in2"},
           {"t": 0, "kind": "part", "part": 2, "place": "in3"},
           {"t": 1, "kind": "read", "agv": 0, "part": 0, "type": "R"},
           {"t": 2, "kind": "pick", "agv": 0, "part": 0, "place": "in1", "type": "R"},
           {"t": 3, "kind": "drop", "agv": 0, "part": 0, "place": "a1_in", "type": "R"},
           {"t": 3, "kind": "process", "machine": "A1", "part": 0, "input": "a1_in",
            "output": "a1_out", "type": "G"},
           {"t": 4, "kind": "read", "agv": 0, "part": 1, "type": "B"},
           {"t": 5, "kind": "pick", "agv": 0, "part": 1, "place": "in2", "type": "B"}]
    result = SimpleNamespace(event_log=log, track=((0.0, 0.0), (0.1, 0.2)))
    assert part_ends(result, field) == {0: (field.places["a1_out"].part_at, "G"),
                                        1: ((0.1, 0.2), "B"),
                                        2: (field.places["in3"].part_at, "?")}


@pytest.fixture(scope="module")
def host_build(tmp_path_factory):
    if shutil.which("make") is None or shutil.which("cc") is None:
        pytest.skip("make and a C compiler (cc) are needed")
    build = tmp_path_factory.mktemp("firmware") / "build"
    p = subprocess.run(["make", "--no-print-directory", "-C", str(FIRMWARE), "host",
                        f"BUILD={build}"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    return build / "host" / "hil"


def test_the_hil_plot_marks_each_part_once_where_it_ended(host_build, field):
    from factory_sim.hil.round_loop import run_hil_round
    r = run_hil_round([str(host_build)], 3, "RGBB", floor=field)
    ax = hil_figure(r, field).axes[0]
    ends = [(x, y, line.get_markerfacecolor()) for line in ax.lines
            if line.get_label().startswith("a part at the end")
            for x, y in zip(*line.get_data(), strict=True)]
    outgoing = sorted(p.part_at for p in field.places_of_kind("outgoing"))
    assert sorted((x, y) for x, y, _ in ends) == outgoing
    assert {c for _, _, c in ends} == {PART_COLOURS["B"]}
    put = [line for line in ax.lines if line.get_marker() == "s" and line.get_markersize() == 13]
    assert len(put) == len(r.placements)
    assert all(line.get_markerfacecolor() == "none" for line in put)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("put here during the round") for t in texts)
