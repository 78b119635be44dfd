"""Pictures of a study, chosen by what it varied: a fleet's output against its size, a heat map
of leak detection over the floor, strategies side by side, or each metric against a value."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
from matplotlib.ticker import MaxNLocator

from factory_sim.study.report import HEADLINE, Group, fleet_knees, show, summarise
from factory_sim.study.store import Row

RATES = ("detected", "success", "full_score", "finished")


def plot_study(folder: Path, meta: dict, rows: list[Row]) -> list[Path]:
    """Write the study's PNGs into `folder` and return their paths."""
    kind, varied = meta["kind"], meta["varied"]
    groups = summarise(rows, varied)
    if not any(g.ok for g in groups):
        return []
    paths = []
    if "agvs" in varied and kind in ("round", "shift"):
        paths.append(_fleet(folder / "fleet_size.png", kind, groups, varied))
    if kind == "patrol" and "leak" in [*varied, *meta.get("sampled", [])]:
        by_leak = varied if "leak" in varied else [*varied, "leak"]
        paths.append(_coverage(folder / "leak_coverage.png", meta, summarise(rows, by_leak),
                               by_leak))
    if kind == "patrol" and "search" in varied:
        paths.append(_strategies(folder / "strategies.png", groups, varied))
    if not paths:
        paths.append(_per_value(folder / "metrics.png", kind, groups, varied))
    return paths


def _split(groups: list[Group], varied: list[str], axis: list[str]):
    """Groups by the combination of the varied parameters not in `axis`, labelled."""
    others = [v for v in varied if v not in axis]
    lines: dict[str, list[Group]] = {}
    for g in groups:
        label = ", ".join(f"{v}={show(g.params[v])}" for v in others)
        lines.setdefault(label, []).append(g)
    return lines


def _errorbars(ax, xs, ests, scale=1.0, **style):
    m = np.array([e[0] for e in ests]) * scale
    lo = np.array([e[1] for e in ests]) * scale
    hi = np.array([e[2] for e in ests]) * scale
    ax.errorbar(xs, m, yerr=_spread(m, lo, hi), capsize=3, marker="o", ms=4, **style)


def _spread(m: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Error bar lengths below and above; none where an interval is unknown, never negative
    (a Wilson bound can round to just inside its rate)."""
    return np.clip(np.nan_to_num(np.vstack([m - lo, hi - m])), 0.0, None)


def _save(fig, path: Path, title: str | None = None) -> Path:
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    return path


def _new(rows: int, cols: int, width: float, height: float):
    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False)


def _fleet(path: Path, kind: str, groups: list[Group], varied: list[str]) -> Path:
    panels = (("throughput_per_h", "parts per hour"), ("utilisation", "utilisation (busy share)"),
              ("waiting_s", "waiting per AGV (s)")) if kind == "shift" else (
              ("time_s", "round time (s)"), ("score", "score"), ("collisions", "collisions"))
    fig, axes = _new(1, len(panels), 5 * len(panels), 4.2)
    knees = fleet_knees(groups, varied) if kind == "shift" else {}
    for label, line in _split(groups, varied, ["agvs"]).items():
        line = sorted(line, key=lambda g: g.params["agvs"])
        xs = [g.params["agvs"] for g in line]
        for ax, (metric, _) in zip(axes[0], panels, strict=True):
            ests = [g.metrics.get(metric, (math.nan,) * 3) for g in line]
            _errorbars(ax, xs, ests, label=label or None)
        if knees.get(label) is not None:
            axes[0][0].axvline(knees[label], color="#888888", ls="--", lw=1)
            axes[0][0].annotate(f"another AGV adds < {10:.0f} % of a lone one's\n"
                                f"output after {knees[label]}", (knees[label], 0.05),
                                xycoords=("data", "axes fraction"), fontsize=8,
                                xytext=(4, 0), textcoords="offset points")
    for ax, (_, title) in zip(axes[0], panels, strict=True):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("AGVs")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
    if any(ax.get_legend_handles_labels()[1] for ax in axes[0]):
        axes[0][0].legend(fontsize=8)
    return _save(fig, path, "fleet size: means with 95 % intervals")


def _coverage(path: Path, meta: dict, groups: list[Group], varied: list[str]) -> Path:
    from factory_sim.config.shipped import load_scenario
    panels = _split(groups, varied, ["leak"])
    fig, axes = _new(len(panels), 2, 13, 4.6 * len(panels))
    for row, (label, members) in zip(axes, panels.items(), strict=True):
        layout = members[0].params.get("layout") or meta.get("layout") or "patrol_factory.yaml"
        scenario, _ = load_scenario(layout)
        xy = np.array([g.params["leak"] for g in members], dtype=float)
        delay = np.array([g.metrics.get("detection_delay_s", (math.nan,) * 3)[0]
                          for g in members])
        success = np.array([g.metrics.get("success", (math.nan,) * 3)[0] for g in members])
        for ax, values, title, cmap, vmax in (
                (row[0], delay, "detection delay after the leak starts (s)", "viridis_r", None),
                (row[1], success * 100, "search success (%)", "RdYlGn", 100)):
            _draw_floor(ax, scenario, meta, members[0].params.get("route"))
            seen = ~np.isnan(values)
            image = ax.scatter(xy[seen, 0], xy[seen, 1], c=values[seen], cmap=cmap, marker="o",
                               s=_marker_size(ax, xy, scenario), vmin=0, vmax=vmax, zorder=3,
                               edgecolors="black", linewidths=0.5)
            if (~seen).any():
                ax.scatter(xy[~seen, 0], xy[~seen, 1], marker="x", color="#d62728", zorder=4,
                           label="never detected")
                ax.legend(fontsize=8, loc="upper right")
            fig.colorbar(image, ax=ax, label=title)
            ax.set_title(label or title, fontsize=9)
    return _save(fig, path, "leak positions: mean over repeats")


def _marker_size(ax, xy: np.ndarray, scenario) -> float:
    """Disks 80 % as wide as the gap to the nearest other leak position, in points squared."""
    if len(xy) > 1:
        gaps = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(gaps, np.inf)
        diameter_m = 0.8 * float(gaps.min())
    else:
        diameter_m = 1.0
    width_m = scenario.bounds_max[0] - scenario.bounds_min[0]
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72
    return float((diameter_m * width_pt / width_m) ** 2)


def _draw_floor(ax, scenario, meta: dict, route_name: str | None) -> None:
    for ob in scenario.obstacles:
        ax.add_patch(Polygon(ob.vertices(), closed=True, color="#444444", zorder=2))
    route = meta.get("routes", {}).get(route_name) if route_name else scenario.route
    if route:
        pts = np.array([scenario.start, *route, scenario.start], dtype=float)
        ax.plot(pts[:, 0], pts[:, 1], color="#1f77b4", lw=1.2, alpha=0.8, zorder=4,
                label="working route")
    ax.set_xlim(scenario.bounds_min[0], scenario.bounds_max[0])
    ax.set_ylim(scenario.bounds_min[1], scenario.bounds_max[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _strategies(path: Path, groups: list[Group], varied: list[str]) -> Path:
    panels = (("success", "search success (%)", 100), ("search_path_length_m",
              "path length while searching (m)", 1), ("search_time_s", "search time (s)", 1))
    clusters = _split(groups, varied, ["search"])
    names = sorted({g.params["search"] for g in groups})
    fig, axes = _new(1, len(panels), 5.5 * len(panels), 4.5)
    width = 0.8 / len(names)
    for ax, (metric, title, scale) in zip(axes[0], panels, strict=True):
        for k, name in enumerate(names):
            xs, ests = [], []
            for i, members in enumerate(clusters.values()):
                for g in members:
                    if g.params["search"] == name:
                        xs.append(i + (k - (len(names) - 1) / 2) * width)
                        ests.append(g.metrics.get(metric, (math.nan,) * 3))
            m, lo, hi = (np.array([e[i] for e in ests]) * scale for i in range(3))
            ax.bar(xs, m, width=width, yerr=_spread(m, lo, hi), capsize=2, label=name)
        ax.set_xticks(range(len(clusters)), [c or "all" for c in clusters], rotation=30,
                      ha="right", fontsize=7)
        ax.set_ylabel(title)
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].legend(fontsize=8)
    return _save(fig, path, "search strategies: means with 95 % intervals")


def _per_value(path: Path, kind: str, groups: list[Group], varied: list[str]) -> Path:
    metrics = [m for m in HEADLINE[kind] if any(m in g.metrics for g in groups)]
    numeric = [v for v in varied
               if all(isinstance(g.params[v], int | float) and not isinstance(g.params[v], bool)
                      for g in groups)]
    fig, axes = _new(1, len(metrics), 4.2 * len(metrics), 3.8)
    axis = numeric[:1]
    for label, line in _split(groups, varied, axis).items():
        if axis:
            line = sorted(line, key=lambda g: g.params[axis[0]])
        xs = [g.params[axis[0]] for g in line] if axis else list(range(len(line)))
        for ax, metric in zip(axes[0], metrics, strict=True):
            scale = 100 if metric in RATES else 1
            _errorbars(ax, xs, [g.metrics.get(metric, (math.nan,) * 3) for g in line], scale,
                       label=label or None)
    for ax, metric in zip(axes[0], metrics, strict=True):
        ax.set_xlabel(axis[0] if axis else "group")
        ax.set_ylabel(metric + (" (%)" if metric in RATES else ""))
        ax.grid(alpha=0.3)
    return _save(fig, path)
