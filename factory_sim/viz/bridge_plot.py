"""The path a robot drove over the UDP bridge, on its floor."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from factory_sim.config.scenario import ScenarioConfig


def plot_bridge(scenario: ScenarioConfig, result, path: str | Path) -> None:
    """Obstacles, the route the controller followed (its mode only) and the driven path."""
    fig = Figure(figsize=(8, 6.5), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for ob in scenario.obstacles:
        ax.add_patch(Polygon(ob.vertices(), closed=True, color="#444444", zorder=2))
    route = getattr(result, "route", None)
    if route is not None and len(route):
        ax.plot(*route.T, ".", color="#1f77b4", ms=3, zorder=3, label="route followed")
    trace = result.trace
    if len(trace):
        ax.plot(trace[:, 1], trace[:, 2], color="#ff7f0e", lw=1.4, zorder=4, label="driven")
        ax.plot(*trace[0, 1:3], "o", color="#2ca02c", ms=7, zorder=5, label="start")
    ax.set_xlim(scenario.bounds_min[0], scenario.bounds_max[0])
    ax.set_ylim(scenario.bounds_min[1], scenario.bounds_max[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    d = result.to_dict()
    ax.set_title(f"{scenario.name}: {d['mode']} over UDP, {len(trace)} poses; datagrams "
                 f"{d['accepted']} accepted of {d['received']}", fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(path)
