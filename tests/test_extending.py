"""docs/EXTENDING.md runs as written: a user's bridge sampler (planned, swept with
bench --set, benched on two workers) and a user's family."""

import re
import sqlite3
import subprocess
import sys
from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "EXTENDING.md"


def test_extending_examples_run_as_written(tmp_path):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) == 4
    script = tmp_path / "extending.py"
    body = "\n".join(blocks)
    # spawned bench workers import the main module: guard it as a user's script would
    script.write_text(
        "def main():\n"
        + "".join(f"    {ln}\n" for ln in body.splitlines())
        + "\n\nif __name__ == '__main__':\n    main()\n"
    )
    out = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    lines = out.stdout.splitlines()
    assert any(ln.startswith("ncrrt-aggressive: path found") for ln in lines), out.stdout
    assert any(ln.startswith("my-bridge-rrt: path found") for ln in lines), out.stdout
    assert any(ln.startswith("greedy-rrt: path found") for ln in lines), out.stdout
    con = sqlite3.connect(tmp_path / "sweep.db")
    rows = con.execute(
        "SELECT e.name, COUNT(*) FROM runs r JOIN experiments e ON e.id = r.experimentid "
        "GROUP BY e.name ORDER BY e.name"
    ).fetchall()
    con.close()
    assert rows == [("sigma16/scenario1", 12), ("sigma8/scenario1", 12)]
    # the bench() call repeats sigma8: nothing new to run
    assert "'added': 0" in out.stdout
