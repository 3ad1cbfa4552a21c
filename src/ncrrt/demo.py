"""The built-in demo map: one narrow slit on the short route, a wide detour around."""

from __future__ import annotations

import numpy as np

from .maps import GridMap

DEMO_START = (60.0, 250.0)
DEMO_GOAL = (440.0, 250.0)


def demo_map() -> GridMap:
    """A 500 x 500 map: a wall at x in [230, 270) from the top down to y = 420, with a
    12-pixel slit at y in [200, 212); the long way round passes below the wall.
    The straight start-goal segment is blocked. Start (60, 250), goal (440, 250)."""
    blocked = np.zeros((500, 500), dtype=bool)
    blocked[0:420, 230:270] = True
    blocked[200:212, 230:270] = False
    # a border, so the detour is a corridor rather than the map edge
    blocked[:, :4] = blocked[:, -4:] = True
    blocked[:4, :] = blocked[-4:, :] = True
    return GridMap(blocked, source="demo")
