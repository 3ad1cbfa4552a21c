"""The anytime planners' best cost over time in the report (issue 22, item 5): the
``progress`` table read back per run, the median and its 95% interval, the figure."""

import math
import sqlite3

import numpy as np

import ncrrt
from ncrrt.bench import bench
from ncrrt.report import write_report
from ncrrt.report.generic import best_cost_band, best_cost_figures, progress_curves


def test_best_cost_band_is_the_median_and_its_order_statistics():
    traces = [
        np.array([[0.1, 10.0], [0.5, 8.0]]),
        np.array([[0.2, 12.0], [0.3, 9.0]]),
        np.array([[0.4, 11.0]]),
        np.empty((0, 2)),  # never found a path
        np.array([[0.05, 20.0], [1.0, 7.0]]),
    ]
    times = np.array([0.01, 0.1, 0.35, 0.6, 2.0])
    band = best_cost_band(traces, times)
    n = len(traces)
    lo = max(math.floor(n / 2 - 0.98 * math.sqrt(n)), 0)
    hi = min(math.ceil(n / 2 + 0.98 * math.sqrt(n)), n - 1)
    for row, t in zip(band, times, strict=True):
        at = []
        for tr in traces:
            before = tr[tr[:, 0] <= t]
            at.append(before[-1, 1] if len(before) else math.inf)
        at.sort()
        med = at[n // 2]  # n odd
        if math.isinf(med):  # fewer than half have a path
            assert np.isnan(row).all()
            continue
        assert row[0] == med and row[1] == at[lo] and row[2] == at[hi]
    assert np.isnan(band[0]).all() and np.isnan(band[1]).all()  # 0 and 2 of 5 solved
    assert band[2, 0] == 20.0 and band[4, 0] == 9.0  # (9, 10, 20, inf, inf), (7, 8, 9, 11, inf)


def test_a_small_anytime_bench_gets_its_best_cost_figure(tmp_path):
    # an iteration budget, so that every run finds its path whatever the machine's load
    # (at 2000 iterations all three trials of both planners do on scenario2); the time
    # budget's own tests are tests/test_max_time*.py and benchmarks/bench_max_time.py
    db = tmp_path / "a.db"
    budget = ["rrt-star.max_iterations=2000", "informed-rrt-star.max_iterations=2000"]
    bench(
        db,
        scenarios=["scenario2"],
        planners=["rrt-basic", "rrt-star", "informed-rrt-star"],
        trials=3,
        workers=1,
        settings=budget,
        progress=False,
    )
    curves = progress_curves(db, "bench")
    assert set(curves) == {("scenario2", "rrt-star"), ("scenario2", "informed-rrt-star")}
    times = dict(
        ((p, t), s)
        for p, t, s in sqlite3.connect(db).execute(
            "SELECT plannerConfigs.name, trial, time FROM runs JOIN plannerConfigs "
            "ON runs.plannerid = plannerConfigs.id"
        )
    )
    for (_, planner), traces in curves.items():
        assert len(traces) == 3
        for trial, tr in enumerate(traces):
            assert len(tr)  # improvements only: time rises, cost falls, within the run
            assert (np.diff(tr[:, 0]) >= 0).all() and (np.diff(tr[:, 1]) < 0).all()
            assert tr[0, 0] >= 0 and tr[-1, 0] <= times[planner, trial]
    (fig,) = best_cost_figures(db, "bench")
    assert fig.file == "fig_best_cost_scenario2.png"
    out = write_report(db, tmp_path / "rep")
    assert (out / fig.file).stat().st_size > 1000
    assert fig.file in (out / "report.md").read_text()


def test_a_bench_without_anytime_planners_has_no_best_cost_figure(tmp_path):
    db = tmp_path / "b.db"
    bench(db, scenarios=["scenario2"], planners=["rrt-basic"], trials=2, workers=1, progress=False)
    assert progress_curves(db, "bench") == {}
    assert best_cost_figures(db, "bench") == []
    assert ncrrt.__name__  # the package imported alongside the report
