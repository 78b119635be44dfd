"""What a reader of the pictures would stumble on: legends and colour bars that leave the map or
the figure, labels too small to read, unnamed machines, collisions that happened nowhere on the
picture, a score that only the title knows, and an animation lost in an empty frame."""

import math

import numpy as np
import pytest

from factory_sim import run_round
from factory_sim.audit import overlap_starts
from factory_sim.competition import arrangements
from factory_sim.config.shipped import load_amr, load_layout, load_scenario
from factory_sim.floor import Floor
from factory_sim.floor_labels import area_labels
from factory_sim.missions.patrol import run_patrol
from factory_sim.replay import Replay
from factory_sim.shift import run_shift
from factory_sim.viz.animate import animation_frames
from factory_sim.viz.floor_plot import round_figure, round_overlaps, score_at
from factory_sim.viz.patrol_plot import patrol_figure
from factory_sim.viz.shift_plot import shift_figure

NAMES = {"machine A", "machine B", "incoming warehouse", "outgoing warehouse"}
#: the smallest text a picture may carry (points; matplotlib's default is 10)
MIN_FONT_PT = 7


def _inside(inner, outer, slack_px: float = 1.0) -> bool:
    return (inner.x0 >= outer.x0 - slack_px and inner.y0 >= outer.y0 - slack_px
            and inner.x1 <= outer.x1 + slack_px and inner.y1 <= outer.y1 + slack_px)


@pytest.fixture(scope="module")
def collided(field):
    """Rounds 2 and 3 without traffic management, two and three AGVs: most collide."""
    runs = [run_round(r, boxes, agvs, traffic="none", seed=seed, floor=field)
            for r, agvs, seed in ((3, 2, 0), (3, 3, 1), (2, 3, 2), (3, 3, 3))
            for boxes in arrangements(r)[seed:seed + 1]]
    assert sum(1 for r in runs if r.collisions) >= 2
    return runs


def test_the_shift_legend_stays_inside_the_picture_on_the_competition_field(field):
    result = run_shift(agvs=2, hours=0.1, seed=0, floor=field, robot="raf_lite_agv.yaml")
    fig = shift_figure(result, field)
    fig.canvas.draw()
    legend = fig.axes[0].get_legend()
    assert _inside(legend.get_window_extent(), fig.bbox)
    assert {t.get_text() for t in legend.get_texts()} >= {"outgoing warehouse",
                                                          "machine output"}
    texts = {t.get_text() for t in fig.axes[0].texts}
    assert texts >= NAMES


def test_the_patrol_colour_bar_is_no_taller_than_the_map():
    scenario, source = load_scenario("thesis_gas_1.yaml")
    result = run_patrol(scenario, load_amr(), max_time_s=30.0, leak_time_s=0.0,
                        source=source)
    fig = patrol_figure(scenario, result)
    fig.canvas.draw()
    (ax,) = fig.axes
    (bar,) = ax.child_axes
    m, b = ax.get_window_extent(), bar.get_window_extent()
    assert b.height <= m.height + 1 and b.y0 >= m.y0 - 1 and b.x0 >= m.x1
    planned, driven = (next(line for line in ax.lines if line.get_label() == name)
                       for name in ("working route (planned)", "driven on the route"))
    assert driven.get_zorder() > planned.get_zorder()            # the driven path on top
    assert planned.get_linewidth() > driven.get_linewidth()      # and the plan still shows


def test_a_round_plot_marks_each_collision_where_the_bodies_met(collided, field, kit_agv):
    for result in collided:
        fig = round_figure(result, field)
        ax = fig.axes[0]
        marks = [line for line in ax.lines if line.get_marker() == "X"]
        if not result.collisions:
            assert marks == []
            continue
        (mark,) = marks
        xs, ys = mark.get_data()
        assert len(xs) == result.collisions
        replay = Replay(list(result.event_log), field)
        reach = 2 * math.hypot(max(kit_agv.tool_offset_m, kit_agv.length_m), kit_agv.width_m)
        for o in overlap_starts(result.event_log.records, field, kit_agv, result.time_s):
            assert (o.x, o.y) in set(zip(xs, ys, strict=True))
            for agv in o.agvs:   # each AGV of the pair within a body's reach of the mark
                at = replay.agv_at(agv, o.t)
                assert at is not None and math.dist(at, (o.x, o.y)) <= reach


def test_round_plots_name_the_machines_and_warehouses_in_readable_type(collided, field):
    fig = round_figure(collided[0], field)
    ax = fig.axes[0]
    assert {t.get_text() for t in ax.texts} >= NAMES
    for text in [*ax.texts, ax.title, *ax.get_legend().get_texts()]:
        assert text.get_fontsize() >= MIN_FONT_PT, text.get_text()


@pytest.mark.parametrize("layout", ["robot_at_factory_lite.yaml", "factory_grid.yaml",
                                    "patrol_factory_lines.yaml"])
def test_every_machine_is_named_once_and_each_warehouse_once(layout):
    floor = Floor(*load_layout(layout))
    labels = area_labels(floor)
    named = []
    for label in labels:
        if label.text.startswith("machine "):
            named += [m.name for m in floor.machines if m.type == label.text[-1]]
        elif "warehouse" not in label.text:
            named += label.text.split(", ")
    assert sorted(named) == sorted(m.name for m in floor.machines)
    warehouses = [label.text for label in labels if "warehouse" in label.text]
    assert sorted(warehouses) == ["incoming warehouse", "outgoing warehouse"]
    walls = [(*w.min, *w.max) for w in floor.layout.walls]
    for label in labels:   # just outside its area: inside no wall
        assert not any(x0 < label.x < x1 and y0 < label.y < y1 for x0, y0, x1, y1 in walls)


def test_each_animation_frame_shows_the_score_and_the_collisions_so_far(collided, field):
    result = next(r for r in collided if r.collisions >= 2)
    overlaps = round_overlaps(result, field)
    fig, draw, frames = animation_frames(list(result.event_log), field, "round",
                                         score=score_at(result), overlaps=overlaps)
    ax = fig.axes[0]
    board = next(t for t in ax.texts if t.get_text().startswith("score"))
    marks = next(line for line in ax.lines if line.get_marker() == "X")
    draw(0)
    assert board.get_text().startswith(f"score 0/{result.max_score}")
    middle = overlaps[len(overlaps) // 2].t
    draw(math.ceil(middle))
    happened = sum(1 for o in overlaps if o.t <= math.ceil(middle))
    assert happened > 0 and len(marks.get_xdata()) == happened
    assert f"collisions {happened}" in board.get_text()
    draw(frames - 1)
    assert board.get_text() == (f"score {result.score}/{result.max_score}  ·  delivered "
                                f"{result.delivered}/4\ncollisions {result.collisions}")
    assert len(marks.get_xdata()) == result.collisions


def test_the_animation_fills_its_frame(field):
    result = run_round(3, "RGBB", 2, floor=field)
    fig, draw, frames = animation_frames(list(result.event_log), field, "Round 3 RGBB",
                                         score=score_at(result))
    draw(frames // 2)
    fig.canvas.draw()
    pixels = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    drawn = np.argwhere((pixels < 250).any(axis=2))
    (top, left), (bottom, right) = drawn.min(axis=0), drawn.max(axis=0)
    height, width = pixels.shape[:2]
    assert (right - left + 1) / width >= 0.95 and (bottom - top + 1) / height >= 0.95
    assert _inside(fig.axes[0].get_legend().get_window_extent(), fig.bbox)


@pytest.mark.parametrize("seed", range(4))
def test_the_animation_ends_on_the_rounds_result(field, seed):
    """The last frame comes after the last record (a drop ends after the last move)."""
    for round_no, agvs, traffic in ((2, 3, "none"), (3, 2, "windows")):
        result = run_round(round_no, None, agvs, traffic=traffic, seed=seed, floor=field)
        log = list(result.event_log)
        fig, draw, frames = animation_frames(log, field, score=score_at(result))
        draw(frames - 1)
        board = next(t for t in fig.axes[0].texts if t.get_text().startswith("score"))
        assert board.get_text() == (f"score {result.score}/{result.max_score}  ·  delivered "
                                    f"{result.delivered}/{len(result.boxes)}")
        assert (frames - 1) * 1.0 >= max(r["t"] for r in log)
