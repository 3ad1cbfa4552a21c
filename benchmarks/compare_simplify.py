"""Whether two source trees simplify and smooth alike: every output, bit for bit.

Run by hand from the repository's root:

    python benchmarks/compare_simplify.py --src OLD/src NEW/src [--seeds 3]

Each source tree runs in its own process (its own NCRRT_CACHE_DIR under /tmp, kept
between runs) on the same inputs: paths planned on the paper's four scenarios
(rrt-basic, ncrrt), random grids, a BoxSpace with a numba and with a Python validity
function, without one (a user's motion validator; none at all), wrapped axes, an arm,
a footprint, and Dubins and Reeds-Shepp car paths (the car scenarios and the test map).
Each path goes through `ncrrt.simplify` with several option sets and seeds, and
`ncrrt.smooth_path` (with and without its simplification); what is compared: the raw
path, every simplified path, the counters simplify's kernels were handed
(``counts``, read after the call), and every field of each `SmoothedPath` but its
time. Prints ``N outputs, K differ`` and the first differences.
"""

from __future__ import annotations

import argparse
import ctypes
import hashlib
import math
import os
import pickle
import subprocess
import sys
import tempfile

import numpy as np

OPTION_SETS = (
    {},
    {"smooth": True},
    {"vertex_reduction": False},
    {"shortcuts": 0, "smooth": True, "smooth_rounds": 2},
    {"shortcuts": 7, "vertex_reduction": False, "smooth": True},
)


def _cases(seeds: int):
    """(name, space, raw path) for every input; planned here, in the child."""
    import numba

    import ncrrt
    from ncrrt.car import DubinsSpace, ReedsSheppSpace

    def shipped(names, planners):  # the shipped scenarios' own maps and queries
        for name in names:
            sc = ncrrt.load_scenario(name)
            for planner in planners:
                for seed in range(seeds):
                    r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=planner, seed=seed)
                    if r.success:
                        yield f"{name}/{planner}/{seed}", sc.map, r.path

    yield from shipped(("scenario1", "scenario2", "scenario3", "scenario4"), ("rrt-basic", "ncrrt"))
    for seed in range(4 * seeds):  # random grids, as test_ompl_parity's
        rng = np.random.default_rng(seed)
        rows, cols = rng.integers(8, 21, 2)
        blocked = rng.random((rows, cols)) < rng.uniform(0.0, 0.3)
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        i, j = rng.choice(len(free), 2, replace=False)
        (r0, c0), (r1, c1) = free[i], free[j]
        s = (c0 + rng.uniform(0.1, 0.9), r0 + rng.uniform(0.1, 0.9))
        g = (c1 + rng.uniform(0.1, 0.9), r1 + rng.uniform(0.1, 0.9))
        m = ncrrt.GridMap(blocked)
        r = ncrrt.plan(m, s, g, planner="rrt-goal-bias", seed=seed, step=3.0, max_iterations=600)
        if r.success:
            yield f"random-grid/{seed}", m, r.path

    centres = np.array([[30.0, 30.0, 12.0], [70.0, 60.0, 15.0], [40.0, 75.0, 10.0]])

    @numba.njit
    def circles_nb(q):
        for i in range(centres.shape[0]):
            if (q[0] - centres[i, 0]) ** 2 + (q[1] - centres[i, 1]) ** 2 < centres[i, 2] ** 2:
                return False
        return True

    def circles_py(p):
        p = np.atleast_2d(p)
        d2 = ((p[:, None, :2] - centres[None, :, :2]) ** 2).sum(-1)
        return (d2 >= centres[None, :, 2] ** 2).all(1)

    def seg_free(a, b):  # a user's motion validator: the chord misses every circle
        a, b = np.asarray(a, float), np.asarray(b, float)
        ab = b - a
        t = np.clip(((centres[:, :2] - a) @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0)
        near = a + t[:, None] * ab
        return bool((((near - centres[:, :2]) ** 2).sum(1) >= centres[:, 2] ** 2).all())

    boxes = {
        "box-numba": ncrrt.BoxSpace((0, 0), (100, 100), circles_nb, resolution=0.25),
        "box-python": ncrrt.BoxSpace((0, 0), (100, 100), circles_py, resolution=0.5),
        "box-motion-fn": ncrrt.BoxSpace((0, 0), (100, 100), None, motion_free_fn=seg_free),
        "box-none": ncrrt.BoxSpace((0, 0), (100, 100)),
    }
    for name, sp in boxes.items():
        for seed in range(seeds):
            r = ncrrt.plan(sp, (2, 2), (98, 98), planner="rrt-goal-bias", seed=seed, step=5.0)
            if r.success:
                yield f"{name}/{seed}", sp, r.path

    @numba.njit
    def torus_free(q):
        return not (abs(q[0]) < 0.2 and abs(q[1]) > 0.3)

    tau = 2 * math.pi
    wraps = {
        "torus": ncrrt.BoxSpace([-math.pi] * 2, [math.pi] * 2, torus_free, wrap=[True, True]),
        "cylinder": ncrrt.BoxSpace(
            [0.0, 0.0], [tau, 1.0], torus_free, resolution=0.01, wrap=[True, False]
        ),
    }
    for name, sp in wraps.items():
        for planner in ("rrt-connect", "rrt-basic"):
            for seed in range(seeds):
                s, g = ((-1.5, 2.0), (1.5, 2.0)) if name == "torus" else ((5.5, 0.5), (0.7, 0.5))
                r = ncrrt.plan(sp, s, g, planner=planner, seed=seed, step=0.3)
                if r.success:
                    yield f"{name}/{planner}/{seed}", sp, r.path

    yield from shipped(("arm-slot-2", "arm-gap-7", "piano-door"), ("rrt-connect",))

    b = np.zeros((40, 60), dtype=bool)
    b[0:14, 28:32] = b[26:40, 28:32] = True
    m = ncrrt.GridMap(b)
    cars = {
        "dubins": DubinsSpace(m, (4.0, 2.0), 4.0),
        "rs": ReedsSheppSpace(m, (4.0, 2.0), 4.0),
        "rs-weighted": ReedsSheppSpace(m, (4.0, 2.0), 4.0, reverse_cost=2.5, cusp_penalty=3.0),
    }
    ends = (((6.0, 20.0, 0.0), (54.0, 20.0, 0.0)), ((6.0, 20.0, 0.0), (50.0, 30.0, -math.pi)))
    for name, sp in cars.items():
        for k, (s, g) in enumerate(ends):
            for planner in ("rrt-connect", "rrt-goal-bias"):
                for seed in range(seeds):
                    r = ncrrt.plan(sp, s, g, planner=planner, seed=seed, step=4.0)
                    if r.success:
                        yield f"{name}/{k}/{planner}/{seed}", sp, r.path
    yield from shipped(
        ("car-aisle-uturn", "car-doorway-turn", "car-parallel-park"), ("rrt-connect",)
    )


def _child(out: str, seeds: int) -> None:
    import importlib

    import ncrrt
    from ncrrt import codes

    mod = importlib.import_module("ncrrt.simplify")

    handed: list[np.ndarray] = []

    def capture(kernel):
        """`kernel`, keeping a copy of the counters it was handed after each call: an
        int64[N_COUNTS] argument, or the one a world context argument points at."""
        from ncrrt._kernels import world as w

        def call(*args):
            got = kernel(*args)
            at: dict[int, int] = {}
            for a in args:
                if isinstance(a, np.ndarray) and a.dtype == np.int64:
                    if a.shape == (codes.N_COUNTS,):
                        at.setdefault(a.ctypes.data, a.shape[0])
                    elif a.shape == (w.X_LEN,) and a[w.X_NCOUNTS] == codes.N_COUNTS:
                        at.setdefault(int(a[w.X_COUNTS]), int(a[w.X_NCOUNTS]))
            for addr, n in at.items():
                ptr = ctypes.cast(addr, ctypes.POINTER(ctypes.c_int64))
                handed.append(np.ctypeslib.as_array(ptr, (n,)).copy())
            return got

        return call

    mod.simplify_kernel = capture(mod.simplify_kernel)
    mod.car_simplify_kernel = capture(mod.car_simplify_kernel)
    rows: list[tuple[str, object]] = []
    for name, sp, path in _cases(seeds):
        rows.append((f"{name} raw", path))
        for k, opts in enumerate(OPTION_SETS):
            for seed in (0, 5):
                handed.clear()
                q = ncrrt.simplify(path, sp, seed=seed, **opts)
                rows.append((f"{name} simplify {k} seed {seed}", q))
                rows.append((f"{name} simplify {k} seed {seed} counts", list(handed)))
        if getattr(sp, "kind", None) in codes.CAR_KINDS:
            continue  # smooth_path: not on car spaces
        for simp in (True, False):
            try:
                s = ncrrt.smooth_path(path, sp, simplify=simp, seed=1)
            except ncrrt.errors.InputError as e:
                rows.append((f"{name} smooth_path {simp}", f"InputError: {e}"))
                continue
            fields = {k: v for k, v in vars(s).items() if k != "time_s"}
            rows.append((f"{name} smooth_path {simp}", fields))
    with open(out, "wb") as f:
        pickle.dump(rows, f)


def _digest(v: object) -> str:
    return hashlib.sha1(pickle.dumps(_plain(v))).hexdigest()


def _plain(v: object) -> object:
    if isinstance(v, np.ndarray):
        return (v.dtype.str, v.shape, v.tobytes())
    if isinstance(v, dict):
        return sorted((k, _plain(x)) for k, x in v.items())
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, float):
        return np.float64(v).tobytes()
    return v


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", nargs=2, metavar=("OLD", "NEW"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child, args.seeds)
        return
    got = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, src in enumerate(args.src):
            src = os.path.abspath(src)
            tag = hashlib.sha1(src.encode()).hexdigest()[:8]
            env = dict(os.environ, PYTHONPATH=src, PYTHONDONTWRITEBYTECODE="1")
            env["NCRRT_CACHE_DIR"] = f"/tmp/nc-compare-simplify-{tag}"
            out = os.path.join(tmp, f"{i}.pkl")
            cmd = [sys.executable, __file__, "--child", out, "--seeds", str(args.seeds)]
            subprocess.run(cmd, env=env, check=True)
            with open(out, "rb") as f:
                got.append(pickle.load(f))
    old, new = got
    pairs = zip(old, new, strict=False)
    differ = [a[0] for a, b in pairs if a[0] != b[0] or _digest(a[1]) != _digest(b[1])]
    if len(old) != len(new):
        differ.append(f"lengths {len(old)} != {len(new)}")
    paths = sum(1 for name, _ in old if name.endswith(" raw"))
    print(f"{paths} paths, {len(old)} outputs, {len(differ)} differ")
    for name in differ[:20]:
        print("  differs:", name)


if __name__ == "__main__":
    main()
