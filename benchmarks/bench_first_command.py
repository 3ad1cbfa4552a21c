"""The README's first command as a newcomer meets it (issue 17: at most 3 minutes wall).

Run by hand: python benchmarks/bench_first_command.py [--repo PATH] [--keep]

Clones `--repo` (default: this checkout's committed HEAD) into a new folder, makes a fresh
virtual environment there, and runs the README's first command in it,
``python3 -m pip install . && ncrrt reproduce``, with an empty compile cache (a new
NCRRT_CACHE_DIR and NUMBA_CACHE_DIR). Prints the wall time and the CPU seconds (user +
sys of every process, children included) of the install and of `ncrrt reproduce`
apart, and their sum.

The venv is made with ``--system-site-packages`` so that pip finds numpy, numba, scipy,
matplotlib, Pillow and PyYAML already installed: the figure leaves out downloading them,
which depends on the network, not on ncrrt. Everything ncrrt itself does (building and
installing its wheel, compiling its kernels, the 2000 runs, the report) is in it.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _timed(cmd: list[str], cwd: Path, env: dict) -> tuple[float, float]:
    """Wall and CPU seconds (the command and all its children) of one command."""
    c0, t0 = _children_cpu(), time.perf_counter()
    subprocess.run(cmd, cwd=cwd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0, _children_cpu() - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repo", default=str(Path(__file__).resolve().parents[1]))
    ap.add_argument("--keep", action="store_true", help="keep the clone (prints where)")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="ncrrt-first-"))
    try:
        clone = work / "ncrrt"
        subprocess.run(["git", "clone", "-q", args.repo, str(clone)], check=True)
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=clone, capture_output=True, text=True
        ).stdout.strip()
        venv = work / "venv"
        subprocess.run(
            [sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True
        )
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
        env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
        env["VIRTUAL_ENV"] = str(venv)
        env["NCRRT_CACHE_DIR"] = str(work / "cache")  # empty: nothing compiled on disk
        env["NUMBA_CACHE_DIR"] = str(work / "cache" / "numba")
        py = str(venv / "bin" / "python3")
        w_inst, c_inst = _timed([py, "-m", "pip", "install", "-q", "."], clone, env)
        w_rep, c_rep = _timed([str(venv / "bin" / "ncrrt"), "reproduce"], clone, env)
        report = clone / "reproduce" / "report.md"
        print(f"README first command, fresh clone of {args.repo} at {head}, empty cache")
        print(f"  pip install .     wall {w_inst:6.1f} s   CPU {c_inst:6.1f} s")
        print(f"  ncrrt reproduce   wall {w_rep:6.1f} s   CPU {c_rep:6.1f} s")
        print(f"  together          wall {w_inst + w_rep:6.1f} s   CPU {c_inst + c_rep:6.1f} s")
        print(f"  report written: {report.is_file()} ({os.cpu_count()} cores)")
        if args.keep:
            print(f"  kept: {work}")
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
