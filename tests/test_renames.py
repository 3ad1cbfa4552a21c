"""Item 4 of issue 23: names that say what a thing is; the old public names warn for one
release and still work; nothing inside the package uses them."""

import importlib
import importlib.metadata
import subprocess
import sys
import warnings

import pytest

import ncrrt
from ncrrt import InputError


def test_the_obstacle_and_the_goal_disc_name_each_other(demo):
    with pytest.raises(InputError, match=r"DiscObstacle.*ncrrt\.goals\.Disc"):
        ncrrt.plan(demo, (60, 250), ncrrt.DiscObstacle(440.0, 250.0, 5.0))
    with pytest.raises(InputError, match=r"goals\.Disc is a goal region.*DiscObstacle"):
        ncrrt.ArmSpace([1.0, 1.0], (0.0, 0.0), "wrap", [ncrrt.goals.Disc((1.0, 1.0), 0.2)])
    assert not hasattr(ncrrt.goals, "Ball")


def test_old_names_warn_and_give_the_new_thing():
    with pytest.deprecated_call(match="ncrrt.DiscObstacle"):
        assert ncrrt.Disc is ncrrt.DiscObstacle
    with pytest.deprecated_call(match="ncrrt.DiscObstacle"):
        from ncrrt.cspace import Disc
    assert Disc is ncrrt.DiscObstacle
    with pytest.deprecated_call(match="prob_param"):
        slot = ncrrt.Slot("goal", prob="goal_bias")
    assert slot == ncrrt.Slot("goal", prob_param="goal_bias")
    with pytest.deprecated_call(match="prob_param"):
        assert slot.prob == "goal_bias"
    with pytest.raises(InputError, match="prob_param only"), pytest.deprecated_call():
        ncrrt.Slot("goal", prob_param="goal_bias", prob="goal_bias")


def test_the_old_module_name_warns():
    code = "import warnings; warnings.simplefilter('error'); import ncrrt.beyond"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 1 and "ncrrt.beyond is now ncrrt.beyond_paper" in p.stderr
    old = importlib.import_module("ncrrt.beyond_paper")
    assert old.run_beyond.__module__ == "ncrrt.beyond_paper"


def test_the_registries_and_run_control_are_exported():
    for name in ("samplers", "families", "planners", "RunControl", "Problem", "DiscObstacle"):
        assert name in ncrrt.__all__ and hasattr(ncrrt, name)
    assert "narrow-cluster" in ncrrt.samplers() and "rrt-connect" in ncrrt.families()
    assert "Disc" not in ncrrt.__all__


def test_one_version_from_the_package_metadata(capsys):
    assert ncrrt.__version__ == importlib.metadata.version("ncrrt")
    from ncrrt.cli import main

    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"ncrrt {ncrrt.__version__}"


def test_nothing_inside_uses_a_deprecated_name(demo, capsys):
    from ncrrt.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        ncrrt.plan(demo, (60, 250), (440, 250), planner="ncrrt-goal-bias", max_iterations=50)
        ncrrt.plan(ncrrt.Problem.from_scenario("scenario1"), max_iterations=50)
        assert main(["planners", "--json"]) == 0
    assert '"prob": "goal_bias"' in capsys.readouterr().out  # the listing's key stays
