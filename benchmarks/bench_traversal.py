"""Speed of the grid motion check (`ncrrt._kernels.collision.grid_motion_free`) of two
versions side by side, on the motions an RRT makes.

Run by hand: python benchmarks/bench_traversal.py --src OLD/src NEW/src [--rounds 3]

For each shipped scenario (1-4, 500 x 500 px), 200,000 motions of length `step` = 20
from uniformly drawn free points in uniformly drawn directions (the same for every
version), checked in one compiled loop; per round and source folder (alternated, each in
a fresh process with its own cache folder so one version's cache never serves the
other) the median over 5 repetitions of the time per motion, and the share of motions
found free. Prints one line per (round, source, scenario), then the median ratio.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile

_ONE = r"""
import time
import numpy as np
from numba import njit
import ncrrt
from ncrrt import _kernels as K

@njit
def run(blocked, org, a, b, counts):
    free = 0
    for i in range(a.shape[0]):
        if K.grid_motion_free(blocked, org, 1.0, a[i, 0], a[i, 1], b[i, 0], b[i, 1], counts):
            free += 1
    return free

for name in ("scenario1", "scenario2", "scenario3", "scenario4"):
    m = ncrrt.load_scenario(name).map
    blocked = m.blocked.view(np.uint8)
    rng = np.random.default_rng(7)
    n = 200_000
    a = rng.random((4 * n, 2)) * [m.cols, m.rows]
    a = a[m.is_free(a)][:n]
    t = rng.random(len(a)) * 2 * np.pi
    b = a + 20.0 * np.stack([np.cos(t), np.sin(t)], axis=1)
    counts = np.zeros(K.N_COUNTS, np.int64)
    org = np.zeros(2)
    run(blocked, org, a[:10], b[:10], counts)
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        free = run(blocked, org, a, b, counts)
        times.append(time.perf_counter() - t0)
    times.sort()
    print(name, f"{times[2] / len(a) * 1e9:.1f}", f"{free / len(a):.4f}")
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", nargs=2, required=True, metavar=("OLD", "NEW"))
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    got: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rnd in range(args.rounds):
            for k, src in enumerate(args.src):
                env = {
                    **os.environ,
                    "PYTHONPATH": os.path.abspath(src),
                    "NCRRT_CACHE_DIR": os.path.join(tmp, str(k)),
                }
                out = subprocess.run(
                    [sys.executable, "-c", _ONE], capture_output=True, text=True, env=env
                )
                if out.returncode != 0:
                    sys.exit(out.stderr)
                for line in out.stdout.split("\n"):
                    if line.strip():
                        name, ns, free = line.split()
                        got.setdefault((k, name), []).append(float(ns))
                        print(f"round {rnd} {src} {name}: {ns} ns/motion, free {free}")
    names = sorted({n for _, n in got})
    for name in names:
        old, new = (statistics.median(got[(k, name)]) for k in (0, 1))
        print(f"{name}: old {old:.1f} ns, new {new:.1f} ns, new / old {new / old:.2f}")


if __name__ == "__main__":
    main()
