"""Pictures of a run: the map, the tree (thin; both trees, in two colours, for
two-tree families), the path (thick), start and goal, as in the paper's Figures 2-4
and 6."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .maps import GridMap
from .result import PlanResult


def pyplot():
    """matplotlib.pyplot on the file-only Agg backend (no screen is needed)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def draw_map(ax, m: GridMap) -> None:
    """The map in its own coordinates: free white, obstacles black. A pixel map has y
    running down, as in the image; a y-up map (ROS) has y running up, so it looks as its
    image does, with axes in its units (metres). An inflated map shows the cells the
    robot's radius added in grey."""
    lo, hi = m.lo, m.hi
    shade = np.where(m.blocked, 0.0, 1.0)
    if m.base is not None:
        shade[m.blocked & ~m.base.blocked] = 0.6
    ax.imshow(
        shade,
        cmap="gray",
        vmin=0,
        vmax=1,
        origin="lower",  # row 0 at y = lo[1]
        extent=(lo[0], hi[0], lo[1], hi[1]),
        interpolation="nearest",
    )
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim((lo[1], hi[1]) if m.y_up else (hi[1], lo[1]))
    if m.units != "px":
        ax.set_xlabel(f"x [{m.units}]")
        ax.set_ylabel(f"y [{m.units}]")


def draw(space, result: PlanResult, ax=None, *, title: str | None = None):
    """Draw `result` on `space` into a matplotlib Axes (made if not given); returns it."""
    if ax is None:
        _, ax = pyplot().subplots(figsize=(6, 6), dpi=100)
    from matplotlib.collections import LineCollection

    nodes, parents = result.nodes, result.parents
    if isinstance(space, GridMap):
        draw_map(ax, space)
    else:
        ax.set_xlim(space.lo[0], space.hi[0])
        ax.set_ylim(space.lo[1], space.hi[1])
    # the start tree in green; a two-tree family's goal tree (rooted at the goal) in purple
    for tn, tp, colour in (
        (nodes, parents, "tab:green"),
        (result.nodes2, result.parents2, "tab:purple"),
    ):
        if len(tn) > 1:
            child = np.arange(1, len(tn))
            segs = np.stack([tn[tp[child], :2], tn[child, :2]], axis=1)
            ax.add_collection(LineCollection(segs, colors=colour, linewidths=0.6))
    if result.success:
        ax.plot(result.path[:, 0], result.path[:, 1], color="tab:red", linewidth=2.5)
    ax.plot(*result.start[:2], "o", color="tab:blue", markersize=8, label="start")
    ax.plot(*result.goal[:2], "o", color="orange", markersize=8, label="goal")
    ax.set_aspect("equal")
    ax.set_title(title or result.summary().split(";")[0], fontsize=9)
    return ax


def save_plot(space, result: PlanResult, path: str | Path) -> Path:
    """Draw `result` and write it to `path` (PNG, SVG or PDF by its suffix)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 6), dpi=110)
    draw(space, result, ax)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def save_scenarios(scenarios, path: str | Path) -> Path:
    """Draw scenarios side by side with start, goal and channel regions (Figure 7)."""
    from matplotlib.patches import Rectangle

    plt = pyplot()

    n = len(scenarios)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.4), dpi=110, squeeze=False)
    for ax, sc in zip(axes[0], scenarios, strict=True):
        draw_map(ax, sc.map)
        for x0, y0, x1, y1 in sc.channels:
            ax.add_patch(
                Rectangle(
                    (x0, y0), x1 - x0, y1 - y0, facecolor="tab:red", alpha=0.6, edgecolor="tab:red"
                )
            )
        ax.plot(*sc.start, "o", color="tab:blue", markersize=7)
        ax.plot(*sc.goal, "o", color="gold", markeredgecolor="k", markersize=7)
        ax.set_title(sc.name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path
