"""A floor-level run as a picture: the field, each AGV's track and where each part went."""

from __future__ import annotations

from pathlib import Path

from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from factory_sim.floor import Floor

PART_COLOURS = {"R": "#d62728", "G": "#2ca02c", "B": "#1f77b4"}
AGV_COLOURS = ["#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]


def agv_colour(agv: int, fleet: int) -> str:
    """AGV `agv`'s colour in a fleet of `fleet`: the palette above while it lasts, then evenly
    spaced hues, so that no two AGVs of one picture share a colour."""
    if fleet <= len(AGV_COLOURS):
        return AGV_COLOURS[agv]
    return to_hex(colormaps["hsv"](agv / fleet))


def draw_floor(ax, floor: Floor, labels: bool = True) -> None:
    """The printed guide lines, walls, places and start areas, to scale."""
    for line in floor.layout.lines:
        ax.plot(*zip(*line.points, strict=True), color="black", lw=3.0, solid_capstyle="butt",
                zorder=1)
    for w in floor.layout.walls:
        ax.add_patch(Rectangle(w.min, w.max[0] - w.min[0], w.max[1] - w.min[1],
                               color="#777777", zorder=2))
    for s in floor.starts.values():
        ax.add_patch(Rectangle(s.area_min, s.area_max[0] - s.area_min[0],
                               s.area_max[1] - s.area_min[1], fill=False, ls="--",
                               ec="#444444", zorder=2))
        if labels:
            ax.text(s.area_min[0], s.area_min[1] - 0.03, f"start {s.name}", fontsize=7)
    for p in floor.places.values():
        ax.plot(*p.part_at, marker="s", ms=6, mfc="white", mec="#444444", zorder=3)
        if labels:
            ax.annotate(p.name, p.part_at, fontsize=6, xytext=(3, 3), textcoords="offset points")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def tracks(log: list[dict], floor: Floor) -> dict[int, list[tuple[float, float]]]:
    """Each AGV's visited positions, in order, from its enter and move records."""
    out: dict[int, list[tuple[float, float]]] = {}
    for r in log:
        if r["kind"] == "enter":
            out.setdefault(r["agv"], []).append(floor.pos[r["node"]])
        elif r["kind"] == "move":
            out[r["agv"]].append(floor.pos[r["to"]])
    return out


def plot_round(result, floor: Floor, path: str | Path) -> None:
    """Write a PNG of a competition round: tracks, part moves and the score in the title."""
    fig = Figure(figsize=(10.5, 6.2), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_floor(ax, floor)
    paths = tracks(result.event_log, floor)
    for agv in range(result.agvs):
        pts = paths.get(agv, [])
        colour = agv_colour(agv, result.agvs)
        label = (f"AGV {agv}: {result.distance_m[agv]:.1f} m" if pts
                 else f"AGV {agv}: never left the start")
        xs = [p[0] + 0.008 * (agv - 1) for p in pts]
        ys = [p[1] + 0.008 * (agv - 1) for p in pts]
        ax.plot(xs, ys, color=colour, lw=1.4, alpha=0.8, zorder=4, label=label)
    moved = set()
    where = {p.name: p.part_at for p in floor.places.values()}
    last: dict[int, str] = {}
    for r in result.event_log:
        if r["kind"] == "pick":
            last[r["part"]] = r["place"]
        elif r["kind"] == "drop":
            moved.add(r["type"])
            src, dst = where[last[r["part"]]], where[r["place"]]
            ax.annotate("", dst, src, zorder=5, arrowprops={
                "arrowstyle": "->", "color": PART_COLOURS[r["type"]], "lw": 1.6,
                "connectionstyle": "arc3,rad=0.15"})
    for p in result.placements:
        if p["kind_of_place"] == "outgoing":
            ax.plot(*where[p["place"]], marker="s", ms=9, color=PART_COLOURS[p["type"]], zorder=6)
    for place in floor.places_of_kind("incoming"):
        ax.plot(*place.part_at, marker="s", ms=4, color="#dddddd", zorder=6)
    status = "finished" if result.finished else "not finished"
    trouble = "" if result.collisions == result.deadlocks == 0 else (
        f"  ·  {result.collisions} COLLISIONS, {result.deadlocks} deadlocks")
    ax.set_title(f"Round {result.round} {result.boxes}  ·  {result.agvs} AGV  ·  rules "
                 f"{result.rules}  ·  score {result.score}/{result.max_score}  ·  "
                 f"{result.time_s:.1f} s ({status}){trouble}", fontsize=9)
    for letter, name in (("R", "raw"), ("G", "semi"), ("B", "processed")):
        if letter in moved:
            ax.plot([], [], color=PART_COLOURS[letter], lw=1.6, label=f"part moved, {name}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.9)
    fig.savefig(path, bbox_inches="tight")
