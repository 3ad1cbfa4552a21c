"""Plan a stored run again, for the pictures of a report or the arena page, without the
bench harness: the run's scenario, query, planner, seed and exact settings from the
database, then `ncrrt.core.plan`."""

from __future__ import annotations

from pathlib import Path

from . import db as D
from .errors import InputError
from .scenario import Scenario, load_scenario


def replay_run(db: str | Path, run_id: int) -> tuple[Scenario, object]:
    """(scenario, result) of stored run `run_id` planned again from its seed and settings:
    the same run, whatever the space (the stored path is not read)."""
    from .core import plan

    con = D.open_for_reading(db)
    try:
        row = D.run_for_replay(con, run_id)
    finally:
        con.close()
    if row is None:
        raise InputError(f"no run with id {run_id} in {db}")
    sc = load_scenario(row["scenario"])
    q = row.get("query")
    start, goal = (sc.start, sc.goal) if q is None else (sc.query(q).start, sc.query(q).goal)
    result = plan(sc.map, start, goal, planner=row["planner"], seed=row["seed"], **row["settings"])
    return sc, result


__all__ = ["replay_run"]
