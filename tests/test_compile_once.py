"""Compile once (issue 17): compiled code is kept per user and shared by processes and
environments; user code is checked before numba types it, cached like the built-ins,
and stopped when it raises. Each case runs in fresh processes with its own cache folder.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SRC = str(Path(__file__).resolve().parents[1] / "src")

USER_MODULE = """
import numba
import ncrrt
from ncrrt.kernels import (
    ADVANCED, FALLBACK, L_STEP, extend, loop_begin, loop_end, next_target, point_free,
    reach_goal, uniform_in_bounds,
)


@numba.njit
def greedy_loop(run):
    world, tree, goal = run.world, run.tree, run.goal
    step = run.fp[L_STEP]
    status, goal_node = loop_begin(run, tree)
    k = 0
    while goal_node < 0:
        k, stop = next_target(run, tree, k)
        if stop >= 0:
            status = stop
            break
        rc = ADVANCED
        while rc == ADVANCED and goal_node < 0:
            rc, added = extend(world, tree, run.target, step, goal, run.src, run.new)
            goal_node = reach_goal(run, tree)
    loop_end(run, status, k, goal_node, -1)


@numba.njit
def forgetful_loop(run):
    loop_begin(run, run.tree)


@numba.njit
def my_uniform(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    uniform_in_bounds(world, rng, out)
    if point_free(world, out):
        return 0
    return FALLBACK


@numba.njit
def bool_sampler(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    uniform_in_bounds(world, rng, out)
    return point_free(world, out)


@numba.njit
def reads_past(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    uniform_in_bounds(world, rng, out)
    return 0 if fp[3] > -1e300 else 0


@numba.njit
def raises(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    if k > 5:
        raise ValueError("my sampler broke")
    uniform_in_bounds(world, rng, out)
    return 0


@numba.njit
def too_few(k, world, nodes):
    return 0


def register():
    ncrrt.register_family(ncrrt.Family(
        "t-greedy", "greedy", greedy_loop, max_nodes=lambda p: 50 * p["max_iterations"] + 2
    ))
    ncrrt.register_family(ncrrt.Family("t-forgetful", "no loop_end", forgetful_loop))
    for name, fn, params in (
        ("t-uniform", my_uniform, ()),
        ("t-bool", bool_sampler, ()),
        ("t-past", reads_past, (ncrrt.Param("t_one", 1.0, float, "-", "one"),)),
        ("t-raises", raises, ()),
    ):
        ncrrt.register_sampler(ncrrt.Sampler(name, fn, name, params=params))
        ncrrt.register_planner(ncrrt.Planner(
            name + "-rrt", name, schedule=(ncrrt.Slot(name, every="alpha"), ncrrt.Slot("uniform")),
            defaults={"alpha": 2},
        ))
    ncrrt.register_planner(ncrrt.Planner("t-greedy-rrt", "greedy", family="t-greedy"))
    ncrrt.register_planner(ncrrt.Planner("t-forgetful-rrt", "forgets", family="t-forgetful"))
"""

COUNT = """
import numba.core.event as ev
compiles = []

class Counter(ev.Listener):
    def on_start(self, event):
        disp = (event.data or {}).get("dispatcher")
        compiles.append(getattr(getattr(disp, "py_func", None), "__qualname__", "?"))
    def on_end(self, event):
        pass

ev.register("numba:compile", Counter())

def cfuncs_compiled():
    from ncrrt._kernels.link import MOVES
    from ncrrt.families import base
    from ncrrt.samplers import base as sb
    made = list(MOVES._made.values()) + [f for _, f in base._LOOPS.values()]
    made += [c for _, c, _ in sb._ENTRIES.values()]
    return [getattr(c, "__qualname__", "?") for c in made if c.cache_hits == 0]
"""


def _run(code: str, cache: Path, tmp: Path, extra_env: dict | None = None, timeout=900):
    env = {
        **os.environ,
        "NCRRT_CACHE_DIR": str(cache),
        "PYTHONPATH": os.pathsep.join([str(tmp), SRC]),
    }
    env.pop("NUMBA_CACHE_DIR", None)
    env.update(extra_env or {})
    return subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        cwd=tmp,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def seeded_cache(tmp_path: Path) -> Path:
    """A cache folder for one test holding a copy of what the session's own cache has
    (the built-ins, once `conftest` or an earlier test compiled them), so the test's
    processes compile only what it is about: a user's code, or nothing. The copy is
    checked by content like any cache (`ncrrt._config.fresh_cache`): stale code is
    dropped, never used."""
    from ncrrt._config import cache_root

    cache = tmp_path / "cache"
    root = cache_root()
    if root is not None and Path(root).is_dir():
        shutil.copytree(root, cache, ignore=shutil.ignore_patterns("*.lock"))
    return cache


@pytest.fixture(scope="module")
def user_tmp(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("user")
    (tmp / "usermod.py").write_text(USER_MODULE)
    return tmp


def test_a_second_process_compiles_nothing_built_in_or_user(user_tmp, tmp_path):
    """The same plans in three processes on one cache folder: the second and third
    compile no function (numba's compile events) and load every move, loop and sampler
    entry from disk, the user's family and sampler included; the trees are the same."""
    code = COUNT + textwrap.dedent(
        """
        import ncrrt, usermod
        usermod.register()
        m = ncrrt.demo_map()
        out = []
        for p in ("rrt-basic", "rrt-connect", "t-greedy-rrt", "t-uniform-rrt"):
            r = ncrrt.plan(m, (60, 250), (440, 250), planner=p, seed=3)
            out.append((p, len(r.nodes), r.iterations, round(r.length, 9)))
        print(repr(out))
        print(len(compiles), len(cfuncs_compiled()))
        """
    )
    cache = seeded_cache(tmp_path)
    runs = [_run(code, cache, user_tmp) for _ in range(3)]
    for r in runs:
        assert r.returncode == 0, r.stderr[-3000:]
    trees = {r.stdout.splitlines()[0] for r in runs}
    assert len(trees) == 1
    first = runs[0].stdout.split()[-2:]
    assert int(first[0]) > 0
    for r in runs[1:]:
        assert r.stdout.split()[-2:] == ["0", "0"], r.stdout


def test_a_second_environment_shares_the_cache(tmp_path):
    """A copy of the package at another path (a second clone or venv) with the same
    sources loads what the first compiled: the cache is keyed by the package's own
    layout and the sources' content, not the install path."""
    other = tmp_path / "clone" / "src"
    shutil.copytree(SRC, other, ignore=shutil.ignore_patterns("__pycache__"))
    code = COUNT + textwrap.dedent(
        """
        import ncrrt
        r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="rrt-basic", seed=1)
        print(ncrrt.__file__, len(r.nodes), len(compiles), len(cfuncs_compiled()))
        """
    )
    cache = seeded_cache(tmp_path)
    env = {**os.environ, "NCRRT_CACHE_DIR": str(cache), "PYTHONPATH": SRC}
    env.pop("NUMBA_CACHE_DIR", None)
    a = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    env["PYTHONPATH"] = str(other)
    b = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert a.returncode == 0 and b.returncode == 0, a.stderr[-2000:] + b.stderr[-2000:]
    fa, na = a.stdout.split()[:2]
    fb, nb = b.stdout.split()[:2]
    assert fa != fb and na == nb
    assert b.stdout.split()[-2:] == ["0", "0"], b.stdout


def test_no_writable_cache_folder_still_plans_and_says_so_once(tmp_path):
    """The package folder, HOME and the cache folder cannot be written (here: each is
    under a regular file, which stops root too): import and plan work, compiled in
    memory, and one warning says so. (Compiled without LLVM's optimisation passes,
    NUMBA_OPT=0: what is checked is that nothing asks for a cache folder, which numba
    decides before code generation; the same kernels are typed and compiled, in less
    CPU.)"""
    pkg = tmp_path / "ro" / "src"
    shutil.copytree(SRC, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for d in [p for p in (pkg / "ncrrt").rglob("*") if p.is_dir()] + [pkg / "ncrrt"]:
        (d / "__pycache__").write_text("not a folder")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    env = {
        "HOME": str(blocker / "home"),
        "XDG_CACHE_HOME": str(blocker / "xdg"),
        "NCRRT_CACHE_DIR": str(blocker / "ncrrt"),
        "NUMBA_CACHE_DIR": "",
        "PYTHONDONTWRITEBYTECODE": "1",
        "NUMBA_OPT": "0",
    }
    code = (
        "import ncrrt\n"
        "r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner='rrt-basic', seed=1)\n"
        "r2 = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner='rrt-basic', seed=1)\n"
        "print(r.success, len(r.nodes) == len(r2.nodes))\n"
    )
    full = {**os.environ, **env, "PYTHONPATH": str(pkg)}
    out = subprocess.run(
        [sys.executable, "-c", code], env=full, capture_output=True, text=True, timeout=900
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.split() == ["True", "True"]
    assert out.stderr.count("CacheWarning") == 1, out.stderr


MISTAKES = {
    "t-bool-rrt": "TypeError: sampler t-bool: the kernel returns bool",
    "t-past-rrt": "IndexError",
    "t-forgetful-rrt": "did not call loop_end",
    "t-raises-rrt": "ValueError: my sampler broke",
}


def test_user_mistakes_get_one_clear_error(user_tmp, tmp_path):
    """A sampler returning a bool, one reading fp[3] with one declared parameter, a loop
    that never calls loop_end, and a sampler that raises: each stops with one error (the
    raising one's own exception, once), never a flood of tracebacks on stderr. The four
    run one after another in one fresh process (each plan is its own run)."""
    code = textwrap.dedent(
        f"""
        import sys, ncrrt, usermod
        usermod.register()
        for planner in {list(MISTAKES)!r}:
            try:
                ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner=planner, seed=0)
            except Exception as e:
                print(planner, "RAISED", type(e).__name__ + ": " + str(e).splitlines()[0])
            else:
                print(planner, "NO ERROR")
            sys.stdout.flush()
        """
    )
    out = _run(code, seeded_cache(tmp_path), user_tmp)
    assert out.returncode == 0, out.stderr[-3000:]
    lines = out.stdout.strip().splitlines()
    assert [ln.split()[0] for ln in lines] == list(MISTAKES), out.stdout
    for line, expect in zip(lines, MISTAKES.values(), strict=True):
        assert line.split()[1] == "RAISED" and expect in line, (line, out.stderr[-2000:])
    assert out.stderr.count("Traceback") == 0, out.stderr[-2000:]


def test_a_kernel_of_the_wrong_signature_is_refused_before_typing(user_tmp):
    sys.path.insert(0, str(user_tmp))
    try:
        import usermod

        import ncrrt

        with pytest.raises(TypeError, match=r"must take \(k, world, nodes, goal"):
            ncrrt.Sampler("t-few", usermod.too_few, "few")
        with pytest.raises(TypeError, match=r"must take \(run\)"):
            ncrrt.Family("t-few", "few", usermod.too_few)
    finally:
        sys.path.remove(str(user_tmp))


def test_a_compiled_helper_called_from_python_is_a_clear_error():
    """The records' helpers have no CPython wrapper (only compiled code calls them): a
    call from Python raises a TypeError naming the helper, where numba would jump into
    code that is not there and crash the interpreter."""
    from ncrrt._kernels.run import next_target
    from ncrrt._kernels.world import motion_free

    for fn in (motion_free, next_target):
        with pytest.raises(TypeError, match=r"compiled helper without a Python entry"):
            fn(1, 2, 3)
