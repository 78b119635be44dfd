"""A patrol on its floor: the gas field at the end, the working route, the driven path and the
search targets, like the thesis' Figs. 6.21-6.24."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from factory_sim.config.scenario import ScenarioConfig
from factory_sim.world.plume import field_at

FIELD_CELL_M = 0.05


def _draw_fleet(ax, fleet) -> None:
    """The AGVs' guide lines, faint, and each AGV where it stopped (its body, an obstacle of
    the search) or was at the end."""
    for line in fleet.floor.layout.lines:
        ax.plot(*zip(*line.points, strict=True), color="white", lw=0.8, alpha=0.5, zorder=1.5)
    if fleet.footprints:
        for body in fleet.footprints:
            ax.add_patch(Polygon(body.vertices(), closed=True, fc="#e377c2", ec="black",
                                 lw=0.6, alpha=0.8, zorder=5))
        ax.add_patch(Polygon([(0, 0)], closed=True, fc="#e377c2", ec="black", lw=0.6,
                             label=f"AGVs stopped at the alarm ({fleet.stopped_at_s:.1f} s)"))
        return
    at = [p for p in fleet.positions if p is not None]
    if at:
        ax.plot(*zip(*at, strict=True), "s", color="#e377c2", mec="black", ms=7, zorder=6,
                label=f"AGVs at {fleet.until_s:.0f} s (working, unseen)")


def _gapped(xy: np.ndarray, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The points of `xy` where `keep` holds, with a break (NaN) where a stretch ends, so two
    stretches of one phase are not joined by a straight line across the floor."""
    x, y = xy[:, 0].astype(float), xy[:, 1].astype(float)
    return np.where(keep, x, np.nan), np.where(keep, y, np.nan)


def plot_patrol(scenario: ScenarioConfig, result, path: str | Path) -> None:
    """Write a PNG of one patrol (`patrol_figure`)."""
    patrol_figure(scenario, result).savefig(path, bbox_inches="tight")


def patrol_figure(scenario: ScenarioConfig, result) -> Figure:
    """One patrol: field colour map, obstacles, route, path coloured by phase, targets."""
    fig = Figure(figsize=(9, 7), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    (x0, y0), (x1, y1) = scenario.bounds_min, scenario.bounds_max
    xs = np.arange(x0 + FIELD_CELL_M / 2, x1, FIELD_CELL_M)
    ys = np.arange(y0 + FIELD_CELL_M / 2, y1, FIELD_CELL_M)
    gx, gy = np.meshgrid(xs, ys)
    values = field_at(result.leak, np.column_stack((gx.ravel(), gy.ravel())),
                      float(result.trace[-1, 0])).reshape(gx.shape)
    image = ax.imshow(values, origin="lower", extent=(x0, x1, y0, y1), cmap="viridis",
                      vmin=0.0, vmax=100.0, interpolation="nearest", zorder=0)
    # the bar beside the map and exactly as tall (a bar of the figure's height towers over a
    # wide floor)
    bar = ax.inset_axes((1.02, 0.0, 0.03, 1.0))
    fig.colorbar(image, cax=bar, label=f"gas at t = {result.trace[-1, 0]:.0f} s (0-100)")
    if result.threshold > 0:
        ax.contour(gx, gy, values, levels=[result.threshold], colors="white",
                   linewidths=0.8, linestyles="dotted", zorder=1)
        ax.plot([], [], color="white", lw=0.8, ls=":",
                label=f"gas at the threshold ({result.threshold:g}) at the end")
    for ob in scenario.obstacles:
        ax.add_patch(Polygon(ob.vertices(), closed=True, color="#444444", zorder=2))
    # the plan wide and pale underneath, the driven path narrow on top, so where the robot
    # kept to its route both show, and the search path in a colour the field does not use
    ax.plot(*result.route.T, color="#b6f2b6", lw=4.0, alpha=0.8, zorder=3,
            solid_capstyle="round", label="working route (planned)")
    trace = result.trace
    on_route = trace[:, -1] == 0
    ax.plot(*_gapped(trace[:, 1:3], on_route), color="#d62728", lw=1.3, zorder=4,
            label="driven on the route")
    if (~on_route).any():
        ax.plot(*_gapped(trace[:, 1:3], ~on_route), color="white", lw=1.8, zorder=4,
                label="driven searching")
    if result.targets:
        tx, ty = np.array(result.targets).T
        ax.plot(tx, ty, "+", color="black", ms=7, zorder=5, label="search targets")
    ax.plot(*trace[0, 1:3], "o", color="#1f77b4", ms=7, zorder=6, label="start")
    ax.plot(*result.leak_xy, "*", color="#ff7f0e", ms=14, zorder=6, label="leak")
    if result.source_estimate is not None:
        ax.plot(*result.source_estimate, "x", color="red", ms=10, mew=2, zorder=6,
                label="declared source")
    if result.fleet is not None:
        _draw_fleet(ax, result.fleet)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    d = result.to_dict()
    status = ("not detected" if not d["detected"] else
              f"detected at {d['detection_time_s']:.1f} s, " +
              (f"declared at {d['found_time_s']:.1f} s, {d['source_error_m']:.2f} m off"
               if d["found"] else "source not found"))
    ax.set_title(f"{scenario.name}, search {result.strategy}: {status}\n"
                 f"{d['path_length_m']:.1f} m driven, {d['collisions']} collisions, "
                 f"{d['replans']} replan{'' if d['replans'] == 1 else 's'}", fontsize=9)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8,
              facecolor="#cccccc")
    return fig
