"""An animated GIF of a floor-level run: AGVs moving along their routes, parts moving with them,
the score and the collisions so far on every frame."""

from __future__ import annotations

from pathlib import Path

from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from factory_sim.floor import Floor
from factory_sim.replay import Replay
from factory_sim.viz.floor_plot import PART_COLOURS, agv_colour, draw_collisions, draw_floor
from factory_sim.viz.framing import fit_to_content

UNREAD = "#8c8c8c"


def animation_frames(log: list[dict], floor: Floor, title: str = "", step_s: float = 1.0,
                     score=None, overlaps=()):
    """The animation's figure, `draw(k)` that shows frame k, and the number of frames.

    `score(t)`, if given, is the text of the score at time t (drawn on the frame);
    `overlaps` (`audit.Overlap`) are marked from the moment each collision began.
    The axes limits and the layout are fixed before the first frame, so nothing jumps, and
    the figure is cropped to what it shows."""
    replay = Replay(log, floor)
    fig = Figure(figsize=(9.5, 5.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_floor(ax, floor, labels=False)
    for line in ax.lines:   # empty places: hollow outlines, unlike any part
        if line.get_marker() == "s":
            line.set(mfc="none", ms=8)
    ax.set(xlim=ax.get_xlim(), ylim=ax.get_ylim())
    agvs = sorted(replay.present)
    fleet = max(agvs, default=-1) + 1
    dots = [ax.plot([], [], "o", ms=11, color=agv_colour(a, fleet), mec="black", zorder=6,
                    label=f"AGV {a}")[0] for a in agvs]
    boxes = ax.scatter([], [], marker="s", s=40, zorder=7, edgecolors="black")
    ax.plot([], [], "s", ms=8, mfc="none", mec="#444444", ls="", label="empty place")
    for colour, name in ((UNREAD, "part, type not read yet"), (PART_COLOURS["R"], "raw"),
                         (PART_COLOURS["G"], "semi"), (PART_COLOURS["B"], "processed")):
        ax.plot([], [], "s", color=colour, mec="black", ls="", label=name)
    overlaps = sorted(overlaps)
    hits = draw_collisions(ax, [], label=False) if overlaps else None
    if hits is not None:
        hits.set_label("collision")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    clock = ax.set_title(f"{title}  t = {0:6.1f} s", fontsize=11)
    board = ax.text(1.02, 0.0, "", transform=ax.transAxes, ha="left", va="bottom", fontsize=10,
                    zorder=9, bbox={"boxstyle": "round", "fc": "white", "ec": "#888888",
                                    "alpha": 0.9})

    def status(t: float) -> str:
        lines = [] if score is None else [score(t)]
        if overlaps:
            lines.append(f"collisions {sum(1 for o in overlaps if o.t <= t)}")
        return "\n".join(lines)

    # the last frame at or after the last record: a drop comes after the last move ends
    end_s = max([replay.end_s, *(r["t"] for r in log)])
    board.set_text(status(end_s))   # the longest text, for the layout
    fig.tight_layout()
    fit_to_content(fig)

    def draw(k):
        t = k * step_s
        for agv, dot in zip(agvs, dots, strict=True):
            p = replay.agv_at(agv, t)
            dot.set_data(([p[0]], [p[1]]) if p else ([], []))
        parts = list(replay.parts_at(t).values())
        boxes.set_offsets([p for p, _ in parts] or [[float("nan"), float("nan")]])
        boxes.set_facecolors([PART_COLOURS.get(c, UNREAD) for _, c in parts] or ["none"])
        clock.set_text(f"{title}  t = {t:6.1f} s")
        board.set_text(status(t))
        board.set_visible(bool(board.get_text()))
        if hits is not None:
            hits.set_data([o.x for o in overlaps if o.t <= t], [o.y for o in overlaps if o.t <= t])
        return [*dots, boxes, clock, board] + ([hits] if hits is not None else [])

    return fig, draw, max(1, int(end_s / step_s) + 2)


def animate_run(log: list[dict], floor: Floor, path: str | Path, title: str = "",
                step_s: float = 1.0, fps: int = 10, progress=None, score=None,
                overlaps=()) -> None:
    """Write a GIF with one frame every `step_s` of simulated time (`score` and `overlaps` as
    for `animation_frames`).

    `progress(done, total)`, if given, is called after each frame (rendering takes seconds).
    """
    fig, draw, frames = animation_frames(log, floor, title, step_s, score, overlaps)
    FuncAnimation(fig, draw, frames=frames, blit=False).save(
        str(path), writer=PillowWriter(fps=fps),
        progress_callback=(lambda i, n: progress(i + 1, n)) if progress else None)
