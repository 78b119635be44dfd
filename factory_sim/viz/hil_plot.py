"""A round driven by the firmware as a picture: the field, the track the robot's axle drove,
and where each part was placed."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from factory_sim.floor import Floor
from factory_sim.viz.floor_plot import AGV_COLOURS, PART_COLOURS, draw_floor


def plot_hil_round(result, floor: Floor, path: str | Path) -> None:
    """Write a PNG of a `HilRoundResult`."""
    fig = Figure(figsize=(9, 6.2), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_floor(ax, floor)
    xs, ys = zip(*result.track, strict=True)
    ax.plot(xs, ys, color=AGV_COLOURS[0], lw=1.0, alpha=0.9, zorder=4,
            label=f"axle track: {result.distance_m[0]:.1f} m")
    where = {p.name: p.part_at for p in floor.places.values()}
    for p in result.placements:
        ax.plot(*where[p["place"]], marker="s", ms=9, color=PART_COLOURS[p["type"]], zorder=6,
                alpha=1.0 if p["correct"] else 0.4)
    fw = result.firmware
    status = "finished" if result.finished else f"not finished, firmware {fw['state']}"
    ax.set_title(f"Round {result.round} {result.boxes}  ·  firmware {fw['kind']} in the loop  ·  "
                 f"slip {100 * fw['slip']:g} %  ·  score {result.score}/{result.max_score}  ·  "
                 f"{result.time_s:.1f} s ({status})", fontsize=9)
    for letter, name in (("R", "raw"), ("G", "semi"), ("B", "processed")):
        ax.plot([], [], marker="s", ls="", color=PART_COLOURS[letter], label=f"placed, {name}")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
    fig.savefig(path)
