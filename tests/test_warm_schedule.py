"""`ncrrt.warm`'s schedule: each task starts only after the tasks it follows have ended,
in this process or spread over worker processes; a cycle is refused before anything
runs. (What the warm-up compiles is checked by `test_defaults` and by the suite's own
session compile; these tasks compile nothing.)"""

import time
from pathlib import Path

import pytest

from ncrrt.warm import Task, run_tasks, warmup_tasks


def _stamp(folder: str, name: str, pause: float) -> list[tuple[str, float]]:
    """Write when task `name` started and ended (after `pause` seconds) into `folder`."""
    t0 = time.time()
    time.sleep(pause)
    (Path(folder) / name).write_text(f"{t0} {time.time()}")
    return [(name, 0.0)]


def _tasks(folder: str) -> list[Task]:
    # a diamond and a chain beside it; "gone" names a task not in the list (taken as done)
    return [
        Task("d", _stamp, (folder, "d", 0.0), ("b", "c")),
        Task("a", _stamp, (folder, "a", 0.3)),
        Task("b", _stamp, (folder, "b", 0.2), ("a",)),
        Task("c", _stamp, (folder, "c", 0.1), ("a", "gone")),
        Task("x", _stamp, (folder, "x", 0.2)),
        Task("y", _stamp, (folder, "y", 0.0), ("x",)),
    ]


@pytest.mark.parametrize("workers", [1, 2])
def test_each_task_starts_after_those_it_follows(tmp_path, workers):
    tasks = _tasks(str(tmp_path))
    seen = []
    run_tasks(tasks, workers, lambda name, seconds: seen.append(name))
    assert sorted(seen) == sorted(t.name for t in tasks)  # each reported once
    span = {p.name: tuple(map(float, p.read_text().split())) for p in tmp_path.iterdir()}
    for t in tasks:
        for before in t.after:
            if before in span:
                assert span[before][1] <= span[t.name][0], (before, t.name)


def test_a_cycle_is_refused_before_anything_runs(tmp_path):
    tasks = [
        Task("a", _stamp, (str(tmp_path), "a", 0.0), ("b",)),
        Task("b", _stamp, (str(tmp_path), "b", 0.0), ("a",)),
    ]
    with pytest.raises(ValueError, match="wait on each other"):
        run_tasks(tasks, 2)
    assert not list(tmp_path.iterdir())


def test_a_failing_task_is_raised_to_the_caller(tmp_path):
    tasks = [Task("a", _stamp, (str(tmp_path / "missing"), "a", 0.0))]
    with pytest.raises(FileNotFoundError):
        run_tasks(tasks, 1)
    with pytest.raises(FileNotFoundError):
        run_tasks([*tasks, Task("b", _stamp, (str(tmp_path), "b", 0.0))], 2)


def test_the_warmups_tasks_follow_the_shared_base():
    tasks = warmup_tasks(spaces=("grid", "arm-slot-2"))
    names = [t.name for t in tasks]
    assert names[0] == "base" and len(set(names)) == len(names)
    assert {"search", "spaces", "samplers", "loop:rrt", "loop:rrt-star"} <= set(names)
    after = {t.name: set(t.after) for t in tasks}

    def follows(name):  # every task `name` waits on, directly or not
        seen, todo = set(), list(after[name])
        while todo:
            a = todo.pop()
            if a not in seen:
                seen.add(a)
                todo += after.get(a, ())
        return seen

    for t in tasks:
        assert t.name in ("base", "search") or "base" in follows(t.name), t
        assert all(a in names for a in t.after), t  # nothing waits on a missing task
    families = [t for t in tasks if t.name.startswith("family:")]
    assert families and all("samplers" in t.after for t in families)
    # only the grid search where nothing else is asked for; nothing for no spaces
    assert [t.name for t in warmup_tasks(["lazy-theta"], spaces=("grid",))] == ["search"]
    assert warmup_tasks(["rrt-basic"], spaces=()) == []
