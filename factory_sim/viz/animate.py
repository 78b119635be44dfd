"""An animated GIF of a floor-level run: AGVs moving along their routes, parts moving with them."""

from __future__ import annotations

from pathlib import Path

from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from factory_sim.floor import Floor
from factory_sim.replay import Replay
from factory_sim.viz.floor_plot import PART_COLOURS, agv_colour, draw_floor

UNREAD = "#cccccc"


def animate_run(log: list[dict], floor: Floor, path: str | Path, title: str = "",
                step_s: float = 1.0, fps: int = 10, progress=None) -> None:
    """Write a GIF with one frame every `step_s` of simulated time.

    `progress(done, total)`, if given, is called after each frame (rendering takes seconds).
    """
    replay = Replay(log, floor)
    fig = Figure(figsize=(9.5, 5.5), dpi=80, layout="tight")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_floor(ax, floor, labels=False)
    agvs = sorted(replay.present)
    fleet = max(agvs, default=-1) + 1
    dots = [ax.plot([], [], "o", ms=11, color=agv_colour(a, fleet), mec="black", zorder=6,
                    label=f"AGV {a}")[0] for a in agvs]
    boxes = ax.scatter([], [], marker="s", s=40, zorder=7, edgecolors="black")
    for colour, name in ((UNREAD, "part, type not read yet"), (PART_COLOURS["R"], "raw"),
                         (PART_COLOURS["G"], "semi"), (PART_COLOURS["B"], "processed")):
        ax.plot([], [], "s", color=colour, mec="black", label=name)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    clock = ax.set_title(title)
    frames = max(1, int(replay.end_s / step_s) + 2)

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

    FuncAnimation(fig, draw, frames=frames, blit=False).save(
        str(path), writer=PillowWriter(fps=fps),
        progress_callback=(lambda i, n: progress(i + 1, n)) if progress else None)
