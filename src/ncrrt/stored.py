"""Plan a stored run again, for the pictures of a report or the arena page, without the
bench harness: the run's scenario, query, planner, seed and exact settings from the
database, then `ncrrt.core.plan`."""

from __future__ import annotations

from pathlib import Path

from . import db as D
from .errors import InputError
from .problem import Problem
from .scenario import Scenario, load_scenario


def stored_run(db: str | Path, run_id: int) -> tuple[Scenario, dict, Problem]:
    """(scenario, row, problem) of stored run `run_id`: its database row
    (`db.run_for_replay`), its scenario and the problem it planned (the query's)."""
    con = D.open_for_reading(db)
    try:
        row = D.run_for_replay(con, run_id)
    finally:
        con.close()
    if row is None:
        raise InputError(f"no run with id {run_id} in {db}")
    sc = load_scenario(row["scenario"])
    return sc, row, Problem.from_scenario(sc, row.get("query"))


def plan_again(problem: Problem, row: dict):
    """The stored run of `row` planned again on `problem`: its planner, seed, settings
    (every parameter, so the problem's own add nothing) and whether it reported an
    approximate solution."""
    from .core import plan

    return plan(
        problem,
        planner=row["planner"],
        seed=row["seed"],
        approximate=row.get("approximate", False),
        **row["settings"],
    )


def replay_run(db: str | Path, run_id: int) -> tuple[Scenario, object]:
    """(scenario, result) of stored run `run_id` planned again from its seed and settings:
    the same run, whatever the space (the stored path is not read)."""
    sc, row, problem = stored_run(db, run_id)
    return sc, plan_again(problem, row)


__all__ = ["plan_again", "replay_run", "stored_run"]
