"""Speed of the curve kernels (issue 21). Run by hand: python benchmarks/bench_curves.py

Times, in a compiled loop over random pairs of states (as a planner's nearest-neighbour
scan or motion check calls them), the calls per second of: the Dubins and Reeds-Shepp
distances (Reeds-Shepp also with a reverse factor and a cusp penalty), the path plus
one pose along it (a steer), and the path plus its poses at a spacing of r/10 (a motion
check's samples). Then the same distances called one by one from Python, and OMPL's
DubinsStateSpace / ReedsSheppStateSpace distance from Python when OMPL is installed.
Each figure is the least CPU time of --repeat runs (single-threaded, so CPU time is the
time it would take on an idle core); the compile cache is warmed first.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from numba import njit

from ncrrt._kernels import curves as K


@njit(cache=True)
def _distances(q, r, kind, rc, cp):
    total = 0.0
    for i in range(q.shape[0]):
        x0, y0, t0, x1, y1, t1 = q[i, 0], q[i, 1], q[i, 2], q[i, 3], q[i, 4], q[i, 5]
        if kind == 0:
            total += K.dubins_distance(x0, y0, t0, x1, y1, t1, r)
        else:
            total += K.rs_distance(x0, y0, t0, x1, y1, t1, r, rc, cp)
    return total


@njit(cache=True)
def _steers(q, r, step):
    total = 0.0
    for i in range(q.shape[0]):
        x, y, _th, _g, _reached = K.rs_steer(
            q[i, 0], q[i, 1], q[i, 2], q[i, 3], q[i, 4], q[i, 5], r, 1.0, 0.0, step
        )
        total += x + y
    return total


@njit(cache=True)
def _samples(q, r, spacing, out):
    total = 0
    for i in range(q.shape[0]):
        w, l0, l1, l2, l3, l4, length, _cost = K.rs_path(
            q[i, 0], q[i, 1], q[i, 2], q[i, 3], q[i, 4], q[i, 5], r, 1.0, 0.0
        )
        total += K.path_sample(
            q[i, 0], q[i, 1], q[i, 2], r, w, l0, l1, l2, l3, l4, length, spacing, out
        )
    return total


def best_of(repeat, fn):
    """The least CPU time (this process, seconds) of `repeat` calls of fn: on a machine
    shared with other jobs the wall clock counts their time too."""
    t = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        t = min(t, time.process_time() - t0)
    return t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pairs", type=int, default=200_000, help="random pairs per timing")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs; the best counts")
    ap.add_argument("--scale", type=float, default=5.0, help="pairs within +-scale * r")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    r = 1.0
    q = np.empty((args.pairs, 6))
    q[:, [0, 1, 3, 4]] = rng.uniform(-args.scale, args.scale, (args.pairs, 4)) * r
    q[:, [2, 5]] = rng.uniform(-math.pi, math.pi, (args.pairs, 2))
    out = np.empty((10_000, 4))
    # warm the compile cache
    _distances(q[:10], r, 0, 1.0, 0.0)
    _distances(q[:10], r, 1, 1.0, 0.0)
    _steers(q[:10], r, 0.5)
    _samples(q[:10], r, 0.1, out)

    n = args.pairs
    print(f"{n} random pairs within +-{args.scale} r, r = {r}; calls per CPU second, compiled loop")
    rows = [
        ("dubins distance", lambda: _distances(q, r, 0, 1.0, 0.0)),
        ("reeds-shepp distance", lambda: _distances(q, r, 1, 1.0, 0.0)),
        ("reeds-shepp distance, reverse 2, cusp 1", lambda: _distances(q, r, 1, 2.0, 1.0)),
        ("reeds-shepp steer 0.5 r (path + pose)", lambda: _steers(q, r, 0.5)),
    ]
    for name, fn in rows:
        t = best_of(args.repeat, fn)
        print(f"  {name:42s} {n / t / 1e6:7.2f} M/s  ({t / n * 1e9:6.0f} ns)")
    pts = _samples(q, r, 0.1, out)
    t = best_of(args.repeat, lambda: _samples(q, r, 0.1, out))
    print(
        f"  {'reeds-shepp path + poses every r/10':42s} {n / t / 1e6:7.2f} M/s  "
        f"({t / n * 1e9:6.0f} ns, {pts / n:.0f} poses each, {t / pts * 1e9:.0f} ns a pose)"
    )

    m = min(n, 20_000)
    rows = [tuple(float(v) for v in row) for row in q[:m]]
    print(f"from Python, one call at a time ({m} pairs)")
    t = best_of(args.repeat, lambda: [K.dubins_distance(*a, r) for a in rows])
    print(f"  {'dubins distance':42s} {m / t / 1e6:7.2f} M/s")
    t = best_of(args.repeat, lambda: [K.rs_distance(*a, r, 1.0, 0.0) for a in rows])
    print(f"  {'reeds-shepp distance':42s} {m / t / 1e6:7.2f} M/s")
    try:
        from ompl import base as ob
    except ImportError:
        print("OMPL not installed: its timings are skipped")
        return
    for name, space in (
        ("OMPL DubinsStateSpace.distance", ob.DubinsStateSpace(r)),
        ("OMPL ReedsSheppStateSpace.distance", ob.ReedsSheppStateSpace(r)),
    ):
        sa, sb = space.allocState(), space.allocState()

        def run(space=space, sa=sa, sb=sb):
            for x0, y0, t0, x1, y1, t1 in rows:
                sa.setXY(x0, y0)
                sa.setYaw(t0)
                sb.setXY(x1, y1)
                sb.setYaw(t1)
                space.distance(sa, sb)

        t = best_of(args.repeat, run)
        print(f"  {name:42s} {m / t / 1e6:7.2f} M/s  (with setting the states)")


if __name__ == "__main__":
    main()
