"""An animated GIF of a floor-level run: AGVs moving along their routes, parts moving with them."""

from __future__ import annotations

from pathlib import Path

from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from factory_sim.floor import Floor
from factory_sim.replay import Replay
from factory_sim.viz.floor_plot import PART_COLOURS, agv_colour, draw_floor

UNREAD = "#8c8c8c"


def animation_frames(log: list[dict], floor: Floor, title: str = "", step_s: float = 1.0):
    """The animation's figure, `draw(k)` that shows frame k, and the number of frames.

    The axes limits and the layout are fixed before the first frame, so nothing jumps."""
    replay = Replay(log, floor)
    fig = Figure(figsize=(9.5, 5.5), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_floor(ax, floor, labels=False)
    for line in ax.lines:   # empty places: hollow outlines, unlike any part
        if line.get_marker() == "s":
            line.set(mfc="none", ms=8)
    ax.set(xlim=ax.get_xlim(), ylim=ax.get_ylim())
    middle = sum(ax.get_ylim()) / 2
    for s in floor.starts.values():   # each label on the start area's outer side
        up = s.at[1] > middle
        ax.annotate(f"start {s.name}", (s.area_min[0], s.area_max[1] if up else s.area_min[1]),
                    xytext=(0, 2 if up else -2), textcoords="offset points", fontsize=7,
                    va="bottom" if up else "top")
    agvs = sorted(replay.present)
    fleet = max(agvs, default=-1) + 1
    dots = [ax.plot([], [], "o", ms=11, color=agv_colour(a, fleet), mec="black", zorder=6,
                    label=f"AGV {a}")[0] for a in agvs]
    boxes = ax.scatter([], [], marker="s", s=40, zorder=7, edgecolors="black")
    ax.plot([], [], "s", ms=8, mfc="none", mec="#444444", ls="", label="empty place")
    for colour, name in ((UNREAD, "part, type not read yet"), (PART_COLOURS["R"], "raw"),
                         (PART_COLOURS["G"], "semi"), (PART_COLOURS["B"], "processed")):
        ax.plot([], [], "s", color=colour, mec="black", ls="", label=name)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    clock = ax.set_title(f"{title}  t = {0:6.1f} s")
    fig.tight_layout()
    fig.set_layout_engine("none")

    def draw(k):
        t = k * step_s
        for agv, dot in zip(agvs, dots, strict=True):
            p = replay.agv_at(agv, t)
            dot.set_data(([p[0]], [p[1]]) if p else ([], []))
        parts = list(replay.parts_at(t).values())
        boxes.set_offsets([p for p, _ in parts] or [[float("nan"), float("nan")]])
        boxes.set_facecolors([PART_COLOURS.get(c, UNREAD) for _, c in parts] or ["none"])
        clock.set_text(f"{title}  t = {t:6.1f} s")
        return [*dots, boxes, clock]

    return fig, draw, max(1, int(replay.end_s / step_s) + 2)


def animate_run(log: list[dict], floor: Floor, path: str | Path, title: str = "",
                step_s: float = 1.0, fps: int = 10, progress=None) -> None:
    """Write a GIF with one frame every `step_s` of simulated time.

    `progress(done, total)`, if given, is called after each frame (rendering takes seconds).
    """
    fig, draw, frames = animation_frames(log, floor, title, step_s)
    FuncAnimation(fig, draw, frames=frames, blit=False).save(
        str(path), writer=PillowWriter(fps=fps),
        progress_callback=(lambda i, n: progress(i + 1, n)) if progress else None)
