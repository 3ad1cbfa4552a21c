"""Plan a stored run again, for the pictures of a report or the arena page, without the
bench harness: the run's scenario, query, planner, seed and exact settings from the
database, then `ncrrt.core.plan`."""

from __future__ import annotations

from pathlib import Path

from . import db as D
from .errors import InputError
from .scenario import Scenario, load_scenario


def stored_run(db: str | Path, run_id: int) -> tuple[Scenario, dict, object, object]:
    """(scenario, row, start, goal) of stored run `run_id`: its database row
    (`db.run_for_replay`), its scenario and the query's start and goal."""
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
    return sc, row, start, goal


def plan_again(sc: Scenario, row: dict, start, goal):
    """The stored run of `row` planned again: its planner, seed, settings and whether it
    reported an approximate solution."""
    from .core import plan

    return plan(
        sc.map,
        start,
        goal,
        planner=row["planner"],
        seed=row["seed"],
        approximate=row.get("approximate", False),
        **row["settings"],
    )


def replay_run(db: str | Path, run_id: int) -> tuple[Scenario, object]:
    """(scenario, result) of stored run `run_id` planned again from its seed and settings:
    the same run, whatever the space (the stored path is not read)."""
    sc, row, start, goal = stored_run(db, run_id)
    return sc, plan_again(sc, row, start, goal)


__all__ = ["plan_again", "replay_run", "stored_run"]
