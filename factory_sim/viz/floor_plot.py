"""A floor-level run as a picture: the field, each AGV's track and where each part went."""

from __future__ import annotations

from pathlib import Path

from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from factory_sim.audit import overlap_starts
from factory_sim.config.robot import AgvConfig
from factory_sim.config.shipped import load_agv
from factory_sim.floor import Floor
from factory_sim.floor_labels import area_labels

PART_COLOURS = {"R": "#d62728", "G": "#2ca02c", "B": "#1f77b4"}
AGV_COLOURS = ["#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]


def agv_colour(agv: int, fleet: int) -> str:
    """AGV `agv`'s colour in a fleet of `fleet`: the palette above while it lasts, then evenly
    spaced hues, so that no two AGVs of one picture share a colour."""
    if fleet <= len(AGV_COLOURS):
        return AGV_COLOURS[agv]
    return to_hex(colormaps["hsv"](agv / fleet))


#: text sizes (points) of place names and area names: readable at the pictures' resolutions
PLACE_FONT, AREA_FONT = 7.5, 9
COLLISION = {"marker": "X", "ms": 12, "mfc": "#ffeb3b", "mec": "#b00020", "mew": 1.5, "ls": ""}


def draw_floor(ax, floor: Floor, labels: bool = True) -> None:
    """The printed guide lines, walls, places and start areas, to scale, with the names of the
    machines, warehouses and start areas (and, with `labels`, of the places)."""
    for line in floor.layout.lines:
        ax.plot(*zip(*line.points, strict=True), color="black", lw=3.0, solid_capstyle="butt",
                zorder=1)
    for w in floor.layout.walls:
        ax.add_patch(Rectangle(w.min, w.max[0] - w.min[0], w.max[1] - w.min[1],
                               color="#777777", zorder=2))
    ys = [p[1] for p in floor.pos.values()]
    middle = (min(ys) + max(ys)) / 2
    for s in floor.starts.values():   # the label on the start area's outer side
        ax.add_patch(Rectangle(s.area_min, s.area_max[0] - s.area_min[0],
                               s.area_max[1] - s.area_min[1], fill=False, ls="--",
                               ec="#444444", zorder=2))
        up = s.at[1] > middle
        ax.annotate(f"start {s.name}", (s.area_min[0], s.area_max[1] if up else s.area_min[1]),
                    xytext=(0, 2 if up else -2), textcoords="offset points",
                    fontsize=PLACE_FONT, va="bottom" if up else "top")
    for p in floor.places.values():
        ax.plot(*p.part_at, marker="s", ms=6, mfc="white", mec="#444444", zorder=3)
        if labels:   # a machine's input named on its left, its output on its right
            left = p.kind == "machine_input"
            ax.annotate(p.name, p.part_at, fontsize=PLACE_FONT, xytext=(-4 if left else 4, 4),
                        textcoords="offset points", ha="right" if left else "left", zorder=7)
    draw_area_labels(ax, floor)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_area_labels(ax, floor: Floor) -> None:
    """"machine A", "incoming warehouse", ... just outside each area (`floor_labels`)."""
    for label in area_labels(floor):
        ax.annotate(label.text, (label.x, label.y), xytext=(0, 3 if label.above else -3),
                    textcoords="offset points", ha="center",
                    va="bottom" if label.above else "top", fontsize=AREA_FONT,
                    fontweight="bold", color="#333333", zorder=7)


def draw_collisions(ax, overlaps, label: bool = True):
    """A marker where each collision began; the line artist (its data can be replaced)."""
    xs, ys = [o.x for o in overlaps], [o.y for o in overlaps]
    return ax.plot(xs, ys, zorder=8, label=f"collision ({len(overlaps)})" if label else None,
                   **COLLISION)[0]


def score_at(result):
    """`text(t)`: a round's score and deliveries as they stood at time t, for a frame."""
    from factory_sim.competition import score

    def text(t: float) -> str:
        done = [p for p in result.placements if p["t"] <= t]
        delivered = sum(1 for p in done if p["kind_of_place"] == "outgoing")
        return (f"score {score(done, result.rules)}/{result.max_score}  ·  "
                f"delivered {delivered}/{len(result.boxes)}")
    return text


def round_overlaps(result, floor: Floor, robot: AgvConfig | None = None):
    """Where the round's AGVs (bodies of `robot`, the shipped AGV by default) collided
    (`audit.overlap_starts`); none when it counted none."""
    if not result.collisions:
        return []
    return overlap_starts(result.event_log.records, floor, robot or load_agv(None),
                          result.time_s)


def tracks(log: list[dict], floor: Floor) -> dict[int, list[tuple[float, float]]]:
    """Each AGV's visited positions, in order, from its enter and move records."""
    out: dict[int, list[tuple[float, float]]] = {}
    for r in log:
        if r["kind"] == "enter":
            out.setdefault(r["agv"], []).append(floor.pos[r["node"]])
        elif r["kind"] == "move":
            out[r["agv"]].append(floor.pos[r["to"]])
    return out


def plot_round(result, floor: Floor, path: str | Path, robot: AgvConfig | None = None) -> None:
    """Write a PNG of a competition round (`round_figure`)."""
    round_figure(result, floor, robot).savefig(path, bbox_inches="tight")


def round_figure(result, floor: Floor, robot: AgvConfig | None = None) -> Figure:
    """A competition round: tracks, part moves, where AGVs collided (bodies of `robot`, the
    shipped AGV by default) and the score in the title."""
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
    if result.collisions:
        draw_collisions(ax, round_overlaps(result, floor, robot))
    status = "finished" if result.finished else "not finished"
    trouble = "" if result.collisions == result.deadlocks == 0 else (
        f"  ·  {result.collisions} COLLISIONS, {result.deadlocks} deadlocks")
    ax.set_title(f"Round {result.round} {result.boxes}  ·  {result.agvs} AGV  ·  rules "
                 f"{result.rules}  ·  score {result.score}/{result.max_score}  ·  "
                 f"{result.time_s:.1f} s ({status}){trouble}", fontsize=10)
    for letter, name in (("R", "raw"), ("G", "semi"), ("B", "processed")):
        if letter in moved:
            ax.plot([], [], color=PART_COLOURS[letter], lw=1.6, label=f"part moved, {name}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)
    return fig
