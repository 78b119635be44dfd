"""A shift as a picture: how busy each lane was, parts delivered over time, AGV utilisation."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from factory_sim.floor import Floor
from factory_sim.viz.floor_plot import PLACE_FONT, draw_area_labels

#: fill colour and legend text of each kind of place
PLACE_STYLE = {"incoming": ("#6baed6", "incoming warehouse"),
               "outgoing": ("#74c476", "outgoing warehouse"),
               "machine_input": ("#fdae6b", "machine input"),
               "machine_output": ("#9e9ac8", "machine output"),
               "parking": ("white", "parking bay")}
TRAFFIC = "#d62728"


def lane_width(n: int, peak: int) -> float:
    """Line width of a lane driven `n` times when the busiest was driven `peak` times."""
    return 0.5 + 6 * n / peak


def width_samples(peak: int) -> list[int]:
    """Up to three traversal counts for the legend of line widths, the busiest lane's last."""
    return sorted({max(1, round(peak / 10)), max(1, round(peak / 2)), peak})


def draw_traffic(ax, result, floor: Floor) -> None:
    """Every lane faintly, the lanes driven on top (width = traversals), places by kind,
    machines, start areas and a legend of place kinds and line widths."""
    for u, v in floor.graph.edges:
        ax.plot(*zip(floor.pos[u], floor.pos[v], strict=True), color="#bbbbbb", lw=1.2, zorder=1)
    for w in floor.layout.walls:
        ax.add_patch(Rectangle(w.min, w.max[0] - w.min[0], w.max[1] - w.min[1],
                               color="#777777", zorder=2))
    draw_area_labels(ax, floor)
    for s in floor.starts.values():
        ax.add_patch(Rectangle(s.area_min, s.area_max[0] - s.area_min[0],
                               s.area_max[1] - s.area_min[1], fill=False, ls="--",
                               ec="#444444", zorder=2))
        ax.annotate(f"start {s.name}", (s.area_max[0], s.area_min[1]), xytext=(3, 0),
                    textcoords="offset points", fontsize=PLACE_FONT)
    kinds = []
    for kind, (colour, _) in PLACE_STYLE.items():
        at = [p.part_at for p in floor.places_of_kind(kind)]
        if at:
            kinds.append(kind)
            ax.plot(*zip(*at, strict=True), "s", ls="", ms=5, mfc=colour, mec="#444444",
                    zorder=3)
    use = Counter(frozenset((r["node"], r["to"])) for r in result.event_log if r["kind"] == "move")
    peak = max(use.values(), default=1)
    for edge, n in use.items():
        u, v = tuple(edge)
        ax.plot(*zip(floor.pos[u], floor.pos[v], strict=True), color=TRAFFIC,
                lw=lane_width(n, peak), alpha=0.7, zorder=4)
    handles = [Line2D([], [], marker="s", ls="", ms=5, mfc=PLACE_STYLE[k][0], mec="#444444",
                      label=PLACE_STYLE[k][1]) for k in kinds]
    handles.append(Patch(color="#777777", label="machine"))
    handles += [Line2D([], [], color=TRAFFIC, alpha=0.7, lw=lane_width(n, peak),
                       label=f"{n} traversals") for n in width_samples(peak)]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=4,
              fontsize=8, frameon=False)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def shift_figure(result, floor: Floor) -> Figure:
    """Lane traffic on the floor, cumulative deliveries and utilisation per AGV."""
    fig = Figure(figsize=(13, 6.5), dpi=110, layout="constrained")   # it makes room for the
    # legend under the floor, which tight_layout leaves out
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(2, 2, width_ratios=(1.8, 1))
    ax = fig.add_subplot(grid[:, 0])
    draw_traffic(ax, result, floor)
    ax.set_title(f"{result.agvs} AGVs, {result.hours:g} h: lane traffic", fontsize=9)
    ax2 = fig.add_subplot(grid[0, 1])
    times = [r["t"] / 3600 for r in result.event_log
             if r["kind"] == "drop" and floor.places[r["place"]].kind == "outgoing"]
    ax2.plot(times, range(1, len(times) + 1), color="#1f77b4")
    ax2.set_xlabel("time (h)")
    ax2.set_ylabel("parts delivered")
    ax2.set_title(f"{result.delivered} delivered, {result.throughput_per_h:.1f} per hour",
                  fontsize=9)
    ax3 = fig.add_subplot(grid[1, 1])
    ax3.bar(range(result.agvs), [100 * u for u in result.utilisation], color="#ff7f0e")
    ax3.set_xticks(range(result.agvs))
    ax3.tick_params(axis="x", labelsize=7 if result.agvs > 12 else 9)
    ax3.set_xlabel("AGV")
    ax3.set_ylabel("utilisation (%)")
    ax3.set_ylim(0, 100)
    return fig


def plot_shift(result, floor: Floor, path: str | Path) -> None:
    """Write a PNG: lane traffic on the floor, cumulative deliveries, utilisation per AGV."""
    shift_figure(result, floor).savefig(path)
