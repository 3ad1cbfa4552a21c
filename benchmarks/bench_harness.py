"""Wall time of the full default bench (issue 3, item 4). Run: python benchmarks/bench_harness.py

Runs `ncrrt bench` (4 scenarios x 5 planners x 100 trials, all cores) into a fresh
temporary database, three times after one warm-up, and prints each wall time and the
median. The compile cache is warm after the first run.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def once(folder: Path, i: int) -> float:
    db = folder / f"r{i}.db"
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "ncrrt.cli", "bench", "--db", str(db)],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return time.perf_counter() - t0


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        once(folder, 0)  # warm the compile cache
        times = [once(folder, i) for i in range(1, 4)]
    print(
        "full default bench (2,000 runs): "
        + ", ".join(f"{t:.2f} s" for t in times)
        + f"; median {statistics.median(times):.2f} s"
    )


if __name__ == "__main__":
    main()
