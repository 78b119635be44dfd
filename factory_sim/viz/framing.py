"""Cropping a figure to what it draws, for pictures that cannot be saved with a tight box.

An animation's frames are all the figure's size, so `savefig(bbox_inches="tight")` is not there
to trim them; an equal-aspect floor beside a legend otherwise leaves wide empty bands.
"""

from __future__ import annotations

#: the margin left round the content (inches)
PAD_IN = 0.08


def fit_to_content(fig) -> None:
    """Shrink `fig` to the tight box of its artists plus `PAD_IN`, keeping every axes' size
    and place relative to the others, and fix that layout."""
    fig.canvas.draw()
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    width, height = box.width + 2 * PAD_IN, box.height + 2 * PAD_IN
    placed = []
    for ax in fig.axes:
        pos = ax.get_position(original=False)   # where the axes is drawn, aspect applied
        w_in, h_in = fig.get_size_inches()
        placed.append((ax, (pos.x0 * w_in - box.x0 + PAD_IN) / width,
                       (pos.y0 * h_in - box.y0 + PAD_IN) / height,
                       pos.width * w_in / width, pos.height * h_in / height))
    fig.set_layout_engine("none")
    fig.set_size_inches(width, height)
    for ax, x0, y0, w, h in placed:
        ax.set_position((x0, y0, w, h))
