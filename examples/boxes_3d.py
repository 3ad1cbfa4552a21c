"""Plan in a 3-D world of boxes with a numba-compiled validity function.

Run: python examples/boxes_3d.py
The same problem with a plain Python function over (m, 3) arrays gives the same result,
more slowly. Boxes are grown by the motion-check resolution, so a path that passes the
sampled check is collision-free against the true boxes.
"""

import numba
import numpy as np

import ncrrt

RES = 0.01
# boxes as (x0, y0, z0, x1, y1, z1): two walls with a window each, and a pillar
BOXES = np.array(
    [
        [0.30, 0.00, 0.00, 0.35, 1.00, 0.40],
        [0.30, 0.00, 0.60, 0.35, 1.00, 1.00],
        [0.30, 0.00, 0.40, 0.35, 0.40, 0.60],
        [0.30, 0.60, 0.40, 0.35, 1.00, 0.60],
        [0.65, 0.00, 0.00, 0.70, 0.45, 1.00],
        [0.65, 0.55, 0.00, 0.70, 1.00, 1.00],
        [0.48, 0.10, 0.10, 0.52, 0.30, 0.90],
    ]
)


@numba.njit
def free(q):
    for i in range(BOXES.shape[0]):
        inside = True
        for j in range(3):
            if q[j] < BOXES[i, j] - RES or q[j] > BOXES[i, 3 + j] + RES:
                inside = False
        if inside:
            return False
    return True


def free_python(points):
    out = np.ones(len(points), dtype=bool)
    for b in BOXES:
        out &= ~np.all((points >= b[:3] - RES) & (points <= b[3:] + RES), axis=1)
    return out


def main() -> None:
    start, goal = (0.1, 0.5, 0.5), (0.9, 0.5, 0.5)
    fast = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], free, resolution=RES)
    slow = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], free_python, resolution=RES)
    for name in ("rrt-basic", "ncrrt"):
        params = {"step": 0.05, "max_iterations": 20000}
        if name == "ncrrt":
            params["radius"] = 0.05
        a = ncrrt.plan(fast, start, goal, planner=name, seed=1, **params)
        b = ncrrt.plan(slow, start, goal, planner=name, seed=1, **params)
        same = np.array_equal(a.nodes, b.nodes)
        print(f"{a.summary()}\n  python validity: {b.time_s * 1e3:.0f} ms, same tree: {same}")


if __name__ == "__main__":
    main()
