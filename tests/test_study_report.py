"""Study reports: intervals kept within what a metric can take, leak maps drawn on the study's
own floor in a readable number of rows, named parameter values on a categorical axis, constant
panels, titles that say what the bars are, and the columns of runs.csv."""

from __future__ import annotations

import csv
import math
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.patches import Polygon

from factory_sim.cli import main
from factory_sim.config.shipped import load_scenario, shipped_path
from factory_sim.study.report import summarise, table, write_csvs
from factory_sim.study.stats import t_interval
from factory_sim.study.store import Row
from factory_sim.viz import study_plot
from factory_sim.viz.study_plot import plot_study


@pytest.fixture
def figures(monkeypatch):
    """The figures the report saves, by file name, to look inside them."""
    saved = {}
    real = study_plot._save

    def keep(fig, path, title=None):
        saved[Path(path).name] = fig
        return real(fig, path, title)

    monkeypatch.setattr(study_plot, "_save", keep)
    return saved


def png_size(path: Path) -> tuple[int, int]:
    width, height = struct.unpack(">II", path.read_bytes()[16:24])
    return width, height


def row(i: int, params: dict, metrics: dict | None, repeat: int = 0) -> Row:
    return Row(key=f"k{i}", index=i, params=params, seed=100 + repeat, repeat=repeat,
               status="ok" if metrics is not None else None, metrics=metrics, error=None,
               wall_s=0.1 if metrics is not None else None)


def run_report(tmp_path: Path, text: str, files: dict[str, Path] | None = None) -> Path:
    for name, source in (files or {}).items():
        shutil.copy(source, tmp_path / name)
    path = tmp_path / "study.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["study", str(path), "-o", str(out), "--workers", "1"]) == 0
    assert main(["report", str(out)]) == 0
    return out


def map_axes(fig):
    return [ax for ax in fig.axes if ax.get_xlabel() == "x (m)"]


def overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


# --- 1. the leak map is the study's own floor, in rows that stay readable -----------------

def test_the_leak_map_draws_the_floor_the_runs_used(tmp_path, figures, capsys):
    # a floor file beside the study, as the study found it: 10 x 10 m, not the patrol hall
    floor = shipped_path("layouts", "thesis_gas_2.yaml")
    out = run_report(tmp_path, "kind: patrol\nfixed: {layout: my_floor.yaml, leak_time: 0, "
                     "max_time: 15, search: plume_fit}\ngrid:\n  leak: [[5.3, 5.2], [7.6, 4.7]]\n",
                     {"my_floor.yaml": floor})
    capsys.readouterr()
    scenario, _ = load_scenario(floor)
    fig = figures["leak_coverage.png"]
    axes = map_axes(fig)
    assert len(axes) == 2    # one row: delay and success
    route = np.array([scenario.start, *scenario.route, scenario.start])
    for ax in axes:
        assert ax.get_xlim() == (0.0, 10.0) and ax.get_ylim() == (0.0, 10.0)
        polygons = [p for p in ax.patches if isinstance(p, Polygon)]
        assert len(polygons) == len(scenario.obstacles)
        assert any(np.allclose(line.get_xydata(), route) for line in ax.lines)
        disks = [c for c in ax.collections if isinstance(c, EllipseCollection)]
        assert sorted(map(tuple, disks[0].get_offsets())) == [(5.3, 5.2), (7.6, 4.7)]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    for ax in axes:
        assert not overlaps(title, ax.get_tightbbox(renderer))
        assert ax.get_legend() is None
    for legend in fig.legends:   # the key sits outside every map
        assert not any(overlaps(legend.get_window_extent(renderer),
                                ax.get_window_extent(renderer)) for ax in axes)
    assert "one run per leak" in fig.get_suptitle()
    assert png_size(out / "leak_coverage.png")[1] < 1500


def patrol_rows(success_of, delay_of=lambda p: 10.0, routes=("",), thresholds=(20, 30, 40),
                noises=(0.5, 1.0, 2.0), searches=("thesis", "gradient", "plume_fit"),
                leaks=((2.0, 2.0), (5.3, 5.2), (7.6, 4.7))):
    rows = []
    for route in routes:
        for search in searches:
            for threshold in thresholds:
                for noise in noises:
                    for leak in leaks:
                        params = {"layout": "thesis_gas_2.yaml", "search": search,
                                  "threshold": threshold, "noise_scale": noise,
                                  "leak": list(leak)}
                        if route:
                            params["route"] = route
                        delay = delay_of(params)
                        rows.append(row(len(rows), params, {
                            "detected": delay is not None, "detection_delay_s": delay,
                            "success": success_of(params), "collisions": 0}))
    return rows


def patrol_meta(tmp_path: Path, varied: list[str], routes: dict | None = None) -> dict:
    return {"kind": "patrol", "name": "many", "varied": varied, "sampled": ["leak"],
            "routes": routes or {}, "source": str(tmp_path / "study.yaml")}


@pytest.mark.parametrize("matters", ["noise_scale", "search"])
def test_many_groups_give_one_row_per_value_of_the_parameter_that_matters(tmp_path, figures,
                                                                           matters):
    varied = ["search", "threshold", "noise_scale"]
    strong = {"noise_scale": {0.5: True, 1.0: True, 2.0: False},
              "search": {"thesis": False, "gradient": True, "plume_fit": True}}[matters]
    rows = patrol_rows(lambda p: strong[p[matters]])
    paths = plot_study(tmp_path, patrol_meta(tmp_path, varied), rows)
    assert [p.name for p in paths] == ["leak_coverage.png", "strategies.png"]
    fig = figures["leak_coverage.png"]
    titles = [ax.get_title() for ax in map_axes(fig)]
    assert len(titles) == 6   # 27 combinations, drawn as 3 rows of 2 maps
    assert all(f"{matters}=" in t for t in titles)
    pooled = [v for v in varied if v != matters]
    assert f"over {pooled[0]} and {pooled[1]}" in fig.get_suptitle()
    assert "thesis gas search 2" in fig.get_suptitle()
    width, height = png_size(tmp_path / "leak_coverage.png")
    assert height < 2500 and width < 2000


@pytest.mark.slow
def test_routes_keep_their_rows_and_many_go_to_several_files(tmp_path, figures):
    routes = {f"r{i}": [[2.0 + i, 1.0], [8.0, 2.0 + i], [2.0, 9.0]] for i in range(6)}
    rows = patrol_rows(lambda p: p["threshold"] < 40, routes=tuple(routes), searches=("thesis",),
                       noises=(1.0,), delay_of=lambda p: None if p["leak"] == [2.0, 2.0]
                       else 5.0)
    paths = plot_study(tmp_path, patrol_meta(tmp_path, ["route", "threshold"], routes), rows)
    assert [p.name for p in paths] == ["leak_coverage.png", "leak_coverage_2.png"]
    drawn = []
    for name, count in (("leak_coverage.png", 4), ("leak_coverage_2.png", 2)):
        fig = figures[name]
        axes = map_axes(fig)
        assert len(axes) == 2 * count
        assert "over threshold" in fig.get_suptitle()
        for ax in axes[::2]:
            drawn.append(next(line.get_xydata()[1:-1].tolist() for line in ax.lines
                              if len(line.get_xydata()) > 2))
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
        assert "leak never detected" in labels
        for legend in fig.legends:
            assert not any(overlaps(legend.get_window_extent(renderer),
                                    ax.get_window_extent(renderer)) for ax in axes)
        bars = [ax for ax in fig.axes if ax not in axes]
        assert len(bars) == len(axes)   # a colour bar beside each map, no taller than it
        for ax, bar in zip(axes, bars, strict=True):
            assert bar.get_window_extent(renderer).height <= \
                ax.get_window_extent(renderer).height + 1
    assert drawn == list(routes.values())   # each row draws its own route


# --- 2. intervals stay within what a metric can take -----------------------------------------

def test_intervals_are_clipped_to_the_metrics_range():
    values = {"throughput_per_h": [0.0, 50.0], "utilisation": [0.45, 1.0],
              "detection_delay_s": [1.2, 34.0], "balance": [-5.0, 5.0],
              "waiting_s": [-2.0, 10.0]}
    rows = [row(i, {"agvs": 1}, {k: v[i] for k, v in values.items()}) for i in range(2)]
    (group,) = summarise(rows, ["agvs"])
    for raw in values.values():   # every raw t interval leaves the possible range
        assert t_interval(raw)[1] < min(raw)
    assert group.metrics["throughput_per_h"][1] == 0.0
    assert group.metrics["detection_delay_s"][1] == 0.0
    mean, low, high = group.metrics["utilisation"]
    assert (mean, high) == (pytest.approx(0.725), 1.0) and low >= 0.0
    assert group.metrics["balance"] == pytest.approx(t_interval(values["balance"]))
    assert group.metrics["waiting_s"][1] == -2.0   # never past a value a run gave
    text = table("shift", [group], ["agvs"])
    assert "[-" not in text.replace("[-2.00", "") and "clipped" in text


def test_a_two_repeat_shift_report_keeps_its_intervals_possible(tmp_path, figures, capsys):
    out = run_report(tmp_path, "kind: shift\nseed: 3\nrepeats: 2\n"
                     "fixed: {hours: 0.25, layout: factory_grid.yaml}\ngrid: {agvs: [1, 2]}\n")
    text = capsys.readouterr().out
    runs = list(csv.DictReader((out / "runs.csv").open()))
    raw = t_interval([float(r["throughput_per_h"]) for r in runs if r["agvs"] == "1"])
    assert raw[1] < 0   # the unclipped interval would say negative throughput
    summary = list(csv.DictReader((out / "summary.csv").open()))
    assert summary
    for line in summary:
        if line["ci95_low"]:
            assert float(line["ci95_low"]) >= 0, line
        if line["metric"] == "utilisation":
            assert float(line["ci95_high"]) <= 1, line
    assert "[-" not in text
    fig = figures["fleet_size.png"]
    for ax in fig.axes:
        bars = [c for c in ax.collections if isinstance(c, LineCollection)]
        ys = np.concatenate([np.asarray(s)[:, 1] for c in bars for s in c.get_segments()])
        assert ys.min() >= 0
        if ax.get_ylabel().startswith("utilisation"):   # in percent, as the table shows it
            assert ax.get_ylabel() == "utilisation (%)"
            assert 1 < ys.max() <= 100


# --- 3. and 4. named values, constant panels, what the bars are ------------------------------

def test_named_parameter_values_get_a_categorical_axis_and_a_title(tmp_path, figures, capsys):
    out = run_report(tmp_path, "kind: round\nrepeats: 2\ngrid:\n  dispatch: [nearest, in-order]\n"
                     "  start: [sw, ne]\n")
    capsys.readouterr()
    assert (out / "metrics.png").is_file()
    fig = figures["metrics.png"]
    title = fig.get_suptitle()
    assert "dispatch" in title and "95 % intervals" in title
    labels = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert labels == ["start=sw", "start=ne"]
    for ax in fig.axes:
        assert ax.get_xlabel() == "dispatch"
        assert [t.get_text() for t in ax.get_xticklabels()] == ["nearest", "in-order"]
        lo, hi = ax.get_xlim()
        assert lo < 0 and hi > 1
        xs = sorted(x for line in ax.lines for x in line.get_xdata())
        assert xs[0] < 0.5 < xs[-1]          # the two values are two places on the axis
        assert len(set(np.round(xs, 6))) == 4   # and the two starts do not hide each other
    collisions = next(ax for ax in fig.axes if ax.get_ylabel() == "collisions")
    assert "constant: 0" in [t.get_text() for t in collisions.texts]
    low, high = collisions.get_ylim()
    assert low <= 0 < high and high - low >= 1


def test_one_repeat_says_no_intervals_and_constant_panels_say_their_value(tmp_path, figures,
                                                                           capsys):
    run_report(tmp_path, "kind: round\nrepeats: 1\ngrid: {agvs: [1, 2]}\n")
    capsys.readouterr()
    fig = figures["fleet_size.png"]
    title = fig.get_suptitle()
    assert "95 %" not in title and "no intervals" in title
    by_label = {ax.get_ylabel(): ax for ax in fig.axes}
    assert "constant: 4" in [t.get_text() for t in by_label["score"].texts]
    assert "constant: 0" in [t.get_text() for t in by_label["collisions"].texts]
    for name in ("score", "collisions"):
        low, high = by_label[name].get_ylim()
        assert high - low >= 1
    assert not by_label["round time (s)"].texts   # a metric that changes has no such note


# --- 5. runs.csv says which box arrangement a round drew, when its result does ---------------

def test_runs_csv_has_a_column_for_the_drawn_boxes_when_results_carry_them(tmp_path):
    rows = [row(i, {"agvs": 1}, {"boxes": b, "score": 4, "full_score": True, "time_s": t},
                repeat=i) for i, (b, t) in enumerate([("RGBR", 170.0), ("BBGR", 181.5)])]
    rows.append(row(2, {"agvs": 1}, None, repeat=2))
    groups = summarise(rows, ["agvs"])
    assert "boxes" not in groups[0].metrics and groups[0].ok == 2
    write_csvs(tmp_path, rows, groups, ["agvs"])
    runs = list(csv.reader((tmp_path / "runs.csv").open()))
    assert runs[0][:4] == ["key", "agvs", "boxes", "seed"]
    assert [r[2] for r in runs[1:]] == ["RGBR", "BBGR", ""]
    summary = list(csv.DictReader((tmp_path / "summary.csv").open()))
    assert {s["metric"] for s in summary} == {"score", "full_score", "time_s"}
    assert "boxes" not in table("round", groups, ["agvs"])
    assert not math.isnan(groups[0].metrics["time_s"][1])


def test_a_round_studys_runs_say_which_arrangement_each_drew(tmp_path, figures, capsys):
    out = run_report(tmp_path, "kind: round\nrepeats: 4\ngrid: {agvs: [1, 2]}\n")
    with open(out / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 8
    assert all(len(r["boxes"]) == 4 and set(r["boxes"]) <= set("RGB") for r in rows)
    assert len({r["boxes"] for r in rows}) > 1   # the repeats draw different arrangements


def test_a_strategy_slot_no_run_filled_says_so_rather_than_looking_like_zero(tmp_path, figures):
    rows = patrol_rows(lambda p: p["search"] == "thesis", searches=("thesis", "gradient"),
                       thresholds=(30,), noises=(1.0,))
    for r in rows:   # only the strategy that succeeds has a search time
        if r.params["search"] == "thesis":
            r.metrics["search_time_s"] = 40.0 + len(r.params["search"])
    plot_study(tmp_path, patrol_meta(tmp_path, ["search"]), rows)
    fig = figures["strategies.png"]
    notes = {ax.get_ylabel(): [t.get_text() for t in ax.texts] for ax in fig.axes}
    assert notes["search time (s)"].count("no run\ngave one") == 1   # gradient's slot
    assert notes["search success (%)"] == []   # a rate of 0 % is a value, not a gap
