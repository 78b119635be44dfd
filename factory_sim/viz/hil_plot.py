"""A round driven by the firmware as a picture: the field, the track the robot's axle drove,
where each part ended and where parts were put during the round."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from factory_sim.floor import Floor
from factory_sim.viz.floor_plot import AGV_COLOURS, PART_COLOURS, draw_floor

NAMES = {"R": "raw", "G": "semi", "B": "processed"}


def part_ends(result, floor: Floor) -> dict[int, tuple[tuple[float, float], str]]:
    """part -> ((x, y), type letter) where each part was when the round ended, from the event
    log; a part picked and not put in a place since is drawn where the robot's track ends."""
    at: dict[int, tuple[float, float]] = {}
    types: dict[int, str] = {}
    for r in result.event_log:
        kind, part = r["kind"], r.get("part")
        if "type" in r:
            types[part] = r["type"]
        if kind in ("part", "drop"):
            at[part] = floor.places[r["place"]].part_at
        elif kind == "process":
            at[part] = floor.places[r["output"]].part_at
        elif kind == "pick":
            at[part] = result.track[-1]
        elif kind == "consume":
            del at[part]
    return {part: (xy, types.get(part, "?")) for part, xy in at.items()}


def hil_figure(result, floor: Floor) -> Figure:
    """The field, the axle track, each part where it ended (filled) and the places parts were
    put in during the round (outlined in the part's colour when it was put)."""
    fig = Figure(figsize=(9, 6.2), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_floor(ax, floor)
    xs, ys = zip(*result.track, strict=True)
    ax.plot(xs, ys, color=AGV_COLOURS[0], lw=1.0, alpha=0.9, zorder=4,
            label=f"axle track: {result.distance_m[0]:.1f} m")
    where = {p.name: p.part_at for p in floor.places.values()}
    for p in result.placements:
        ax.plot(*where[p["place"]], marker="s", ms=13, mfc="none", mew=1.5, zorder=5,
                mec=PART_COLOURS[p["type"]], alpha=1.0 if p["correct"] else 0.4)
    ax.plot([], [], marker="s", ls="", ms=9, mfc="none", mew=1.5, mec="#444444",
            label="put here during the round\n(outline: type when put)")
    ends = part_ends(result, floor).values()
    for letter, name in NAMES.items():
        at = [p for p, t in ends if t == letter]
        ax.plot(*(zip(*at, strict=True) if at else ([], [])), marker="s", ls="", ms=8,
                color=PART_COLOURS[letter], mec="black", zorder=6,
                label=f"a part at the end, {name}")
    unread = [p for p, t in ends if t not in NAMES]
    if unread:
        ax.plot(*zip(*unread, strict=True), marker="s", ls="", ms=8, color="#8c8c8c",
                mec="black", zorder=6, label="a part at the end, type not read")
    fw = result.firmware
    status = "finished" if result.finished else f"not finished, firmware {fw['state']}"
    ax.set_title(f"Round {result.round} {result.boxes}  ·  firmware {fw['kind']} in the loop  ·  "
                 f"slip {100 * fw['slip']:g} %  ·  score {result.score}/{result.max_score}  ·  "
                 f"{result.time_s:.1f} s ({status})", fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.9)
    return fig


def plot_hil_round(result, floor: Floor, path: str | Path) -> None:
    """Write a PNG of a `HilRoundResult`."""
    hil_figure(result, floor).savefig(path, bbox_inches="tight")
