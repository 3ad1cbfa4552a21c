"""Pictures of a run: the map, the tree (thin; both trees, in two colours, for
two-tree families), the path (thick), start and goal, as in the paper's Figures 2-4
and 6."""

from __future__ import annotations

import itertools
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


#: A map is drawn with at most this many cells per side; a larger one is reduced first
#: (each block shows its darkest cell, so no obstacle disappears from the picture).
MAX_PICTURE_CELLS = 2048


def _reduce(shade: np.ndarray, most: int) -> np.ndarray:
    """`shade` (uint8 grey levels) with blocks of k x k cells merged into their darkest
    one, k the least that leaves at most `most` cells per side; as it is if small."""
    k = -(-max(shade.shape) // most)
    if k <= 1:
        return shade
    rows, cols = -(-shade.shape[0] // k), -(-shade.shape[1] // k)
    out = np.full((rows * k, cols * k), 255, dtype=np.uint8)
    out[: shade.shape[0], : shade.shape[1]] = shade
    return out.reshape(rows, k, cols, k).min(axis=(1, 3))


def draw_map(ax, m: GridMap) -> None:
    """The map in its own coordinates: free white, obstacles black. A pixel map has y
    running down, as in the image; a y-up map (ROS) has y running up, so it looks as its
    image does, with axes in its units (metres). An inflated map shows the cells the
    robot's radius added in grey."""
    lo, hi = m.lo, m.hi
    shade = np.where(m.blocked, np.uint8(0), np.uint8(255))
    if m.base is not None:
        shade[m.blocked & ~m.base.blocked] = 153
    small = _reduce(shade, MAX_PICTURE_CELLS)
    k = m.cell_size * (-(-max(shade.shape) // MAX_PICTURE_CELLS) if small is not shade else 1)
    ax.imshow(
        small,
        cmap="gray",
        vmin=0,
        vmax=255,
        origin="lower",  # row 0 at y = lo[1]
        extent=(lo[0], lo[0] + k * small.shape[1], lo[1], lo[1] + k * small.shape[0]),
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
    if hasattr(space, "route_points"):  # an arm or a footprint: in its workspace
        return draw_cspace(space, result, ax, title=title)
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
    """Draw `result` and write it to `path` (PNG, SVG or PDF by its suffix). An arm is
    drawn as a strobe of the path, a footprint swept along it (`draw_cspace`)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 6), dpi=110)
    if hasattr(space, "route_points"):
        draw_cspace(space, result, ax)
    else:
        draw(space, result, ax)
    fig.tight_layout()
    return savefig(fig, path)


def savefig(fig, path: str | Path) -> Path:
    """Write `fig` to `path` through a temporary file beside it, moved into place when
    complete: a failed write (disk full, say) leaves no partial picture. Closes `fig`."""
    import os
    import tempfile

    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{path.stem}.",
            suffix=path.suffix,
            dir=path.parent if str(path.parent) else ".",
        )
        os.close(fd)
        mask = os.umask(0)
        os.umask(mask)
        try:
            os.chmod(tmp, 0o666 & ~mask)  # the permissions a plain write would give
            fig.savefig(tmp, format=path.suffix.lstrip(".").lower() or None)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    finally:
        pyplot().close(fig)
    return path


def save_scenarios(scenarios, path: str | Path) -> Path:
    """Draw scenarios side by side with start, goal and channel regions (Figure 7)."""
    from matplotlib.patches import Rectangle

    plt = pyplot()

    n = len(scenarios)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.4), dpi=110, squeeze=False)
    for ax, sc in zip(axes[0], scenarios, strict=True):
        if hasattr(sc.map, "route_points"):  # a C-space scenario: its workspace
            draw_workspace(ax, sc.map, sc.channels)
            draw_robot(ax, sc.map, np.asarray(sc.start), "tab:blue", lw=2.0)
            draw_robot(ax, sc.map, np.asarray(sc.goal), "tab:red", lw=2.0)
            ax.set_title(sc.name, fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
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
    return savefig(fig, path)


# ---------------------------------------------------------------- configuration spaces
def draw_workspace(ax, space, channels=()) -> None:
    """An arm's or a footprint's workspace: obstacles (polygons, discs, the grid map) and
    the channel rectangles of a scenario."""
    from matplotlib.patches import Circle, Polygon, Rectangle

    if space.grid is not None:
        draw_map(ax, space.grid)
    for poly in space.polygons:
        ax.add_patch(Polygon(poly, closed=True, facecolor="0.25", edgecolor="k"))
    for d in space.discs:
        ax.add_patch(Circle((d.x, d.y), d.r, facecolor="0.25", edgecolor="k"))
    for x0, y0, x1, y1 in channels:
        ax.add_patch(
            Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="tab:red", alpha=0.5, zorder=3)
        )
    if space.grid is None:
        reach = float(np.sum(space.links))
        bx, by = space.base
        ax.set_xlim(bx - reach * 1.05, bx + reach * 1.05)
        ax.set_ylim(by - reach * 1.05, by + reach * 1.05)
    ax.set_aspect("equal")


def draw_robot(ax, space, q, color, alpha=1.0, lw=1.5, zorder=4) -> None:
    """The arm (links and joints) or the footprint outline at configuration q."""
    from matplotlib.patches import Polygon

    if getattr(space, "disc_radius", None):  # a car's disc footprint, as a circle
        from matplotlib.patches import Circle

        ax.add_patch(
            Circle(
                (q[0], q[1]),
                space.disc_radius,
                fill=False,
                edgecolor=color,
                alpha=alpha,
                lw=lw,
                zorder=zorder,
            )
        )
        r = space.disc_radius  # and its heading
        ax.plot(
            [q[0], q[0] + r * np.cos(q[2])],
            [q[1], q[1] + r * np.sin(q[2])],
            "-",
            color=color,
            alpha=alpha,
            lw=lw,
            zorder=zorder,
        )
    elif hasattr(space, "joint_points"):
        p = space.joint_points(q)
        ax.plot(p[:, 0], p[:, 1], "-", color=color, alpha=alpha, lw=lw, zorder=zorder)
        ax.plot(p[:-1, 0], p[:-1, 1], "o", color=color, alpha=alpha, ms=2.5, zorder=zorder)
    else:
        ax.add_patch(
            Polygon(
                space.outline(q),
                closed=True,
                fill=False,
                edgecolor=color,
                alpha=alpha,
                lw=lw,
                zorder=zorder,
            )
        )


def draw_cspace(
    space, result: PlanResult, ax=None, *, strobe: int = 24, channels=(), title: str | None = None
):
    """A C-space run in its workspace: the arm at `strobe` configurations evenly spaced
    (by the space's distance) along the path, or the footprint swept along it, from blue
    (start) to red (goal); the tip's or centre's trace; start and goal drawn bold."""
    if ax is None:
        _, ax = pyplot().subplots(figsize=(6, 6), dpi=100)
    import matplotlib

    draw_workspace(ax, space, channels)
    cmap = matplotlib.colormaps["coolwarm"]
    if hasattr(space, "cusps"):  # a car: along its curves
        draw_car_path(ax, space, result, strobe=strobe)
    elif result.success and len(result.path) > 1:
        dense = space.densify(result.path, space.path_length(result.path) / 2000 + 1e-12)
        seg = np.array([space.distance(a, b) for a, b in itertools.pairwise(dense)])
        s = np.concatenate([[0.0], np.cumsum(seg)])
        picks = np.searchsorted(s, np.linspace(0.0, s[-1], strobe))
        for k, i in enumerate(np.clip(picks, 0, len(dense) - 1)):
            draw_robot(ax, space, dense[i], cmap(k / max(1, strobe - 1)), alpha=0.55, lw=1.0)
        trace = np.array([space.reference_point(q) for q in dense])
        ax.plot(trace[:, 0], trace[:, 1], "-", color="k", lw=0.8, zorder=5)
    draw_robot(ax, space, result.start, "tab:blue", lw=2.5, zorder=6)
    draw_robot(ax, space, result.goal, "tab:red", lw=2.5, zorder=6)
    ax.set_title(title or result.summary().split(";")[0], fontsize=9)
    return ax


def draw_car_path(ax, space, result: PlanResult, *, strobe: int = 24) -> None:
    """A car's path (`ncrrt.car`): the footprint at `strobe` poses evenly spaced in arc
    length along its curves, from blue (start) to red (goal), the reference point's trace
    (solid forward, dashed in reverse) and each cusp (a change of gear) marked with a
    black cross. Nothing for a failed run."""
    import matplotlib

    if not result.success or len(result.path) < 2:
        return
    cmap = matplotlib.colormaps["coolwarm"]
    total = space.path_length(result.path)
    pts = space.sample(result.path, max(total / 2000.0, 1e-9))
    seg = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
    s = np.concatenate([[0.0], np.cumsum(seg)])
    picks = np.searchsorted(s, np.linspace(0.0, s[-1], strobe))
    for k, i in enumerate(np.clip(picks, 0, len(pts) - 1)):
        draw_robot(ax, space, pts[i, :3], cmap(k / max(1, strobe - 1)), alpha=0.55, lw=1.0)
    gear = pts[:, 3]
    cut = np.flatnonzero(np.diff(gear) != 0) + 1
    for part in np.split(np.arange(len(pts)), cut):
        if len(part) == 0:
            continue
        j = np.arange(max(0, part[0] - 1), part[-1] + 1)  # joined to the piece before
        style = "-" if gear[part[0]] > 0 else "--"
        ax.plot(pts[j, 0], pts[j, 1], style, color="k", lw=0.9, zorder=5)
    cusps = space.cusps(result.path)
    if len(cusps):
        ax.plot(
            cusps[:, 0],
            cusps[:, 1],
            "x",
            color="k",
            ms=8,
            mew=2,
            zorder=7,
            label=f"{len(cusps)} cusp{'s' if len(cusps) != 1 else ''}",
        )
        ax.legend(loc="upper right", fontsize=7)


def save_cspace_scenario(sc, path: str | Path) -> Path:
    """A C-space scenario's picture: workspace, channel regions, start (blue) and goal
    (red) configurations."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 5), dpi=110)
    draw_workspace(ax, sc.map, sc.channels)
    draw_robot(ax, sc.map, np.asarray(sc.start), "tab:blue", lw=2.5)
    draw_robot(ax, sc.map, np.asarray(sc.goal), "tab:red", lw=2.5)
    ax.set_title(f"{sc.name}: {sc.description[:60]}...", fontsize=7)
    fig.tight_layout()
    return savefig(fig, path)
