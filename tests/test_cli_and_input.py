"""The command line, the JSON contract, map loading and every bad-input case."""

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import ncrrt
from ncrrt.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_contract(capsys):
    code, out, err = run(capsys, "plan", "--json", "--seed", "3", "--planner", "ncrrt")
    assert code == 0 and err == ""
    d = json.loads(out)
    for key in (
        "success",
        "path",
        "length",
        "iterations",
        "tree_size",
        "time_s",
        "planner",
        "params",
        "seed",
        "stats",
    ):
        assert key in d
    assert d["success"] is True and d["seed"] == 3 and d["planner"] == "ncrrt"
    assert d["path"][0] == [60.0, 250.0] and d["path"][-1] == [440.0, 250.0]
    assert d["params"]["alpha"] == 3 and d["params"]["sigma"] == 0.4
    assert d["stats"]["motion_checks"] > 0
    r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="ncrrt", seed=3)
    assert d["path"] == r.path.tolist() and d["length"] == r.length


def test_summary_and_exit_code_1_when_no_path(capsys):
    code, out, _ = run(capsys, "plan", "--iterations", "3")
    assert code == 1 and "no path" in out
    code, out, _ = run(capsys, "plan", "--json", "--iterations", "3")
    d = json.loads(out)
    assert code == 1 and d["success"] is False and d["path"] == [] and d["length"] is None


def test_plan_on_an_image_with_plot(tmp_path, capsys):
    img = np.full((100, 120), 255, np.uint8)
    img[:, 50:60] = 0
    img[40:48, 50:60] = 255
    Image.fromarray(img).save(tmp_path / "m.png")
    plot = tmp_path / "tree.png"
    base = ["plan", str(tmp_path / "m.png"), "--start", "10,50", "--goal", "110,50"]
    plot_args = ["--plot", str(plot)]
    code, out, err = run(
        capsys,
        *base,
        "--planner",
        "rrt-goal-bias",
        "--step",
        "5",
        "--set",
        "goal_bias=0.2",
        *plot_args,
    )
    assert code == 0, err
    assert "rrt-goal-bias: path found" in out
    assert Image.open(plot).size[0] > 100
    before = plot.read_bytes()
    code, _, err = run(capsys, *base, *plot_args)
    assert code == 2 and "exists" in err and "--force" in err
    assert plot.read_bytes() == before  # nothing overwritten


NCRRT = ["plan", "--planner", "ncrrt"]  # the paper's planner, whose parameters these are


@pytest.mark.parametrize(
    "argv,message",
    [
        (["plan", "--planner", "nope"], "unknown planner 'nope'"),
        (["plan", "--start", "1000,10"], "start (1000, 10) is outside the map"),
        (
            ["plan", "--goal", "250,100"],
            "goal (250, 100) is in an obstacle (cell col 250, row 100)",
        ),
        (["plan", "--start", "1,2,3"], "--start must be X,Y"),
        (["plan", "--start", "a,b"], "--start must be X,Y"),
        (["plan", "--step", "0"], "step must satisfy step > 0"),
        (["plan", "--step", "-1"], "step must satisfy step > 0"),
        (
            ["plan", "--iterations", "0"],
            "max_iterations must satisfy 1 <= max_iterations <= 100_000_000",
        ),
        (["plan", "--planner", "rrt-basic", "--set", "goal_bias=0.5"], "no parameter 'goal_bias'"),
        (["plan", "--planner", "rrt-goal-bias", "--set", "goal_bias=1.5"], "0 <= goal_bias <= 1"),
        (["plan", "--planner", "rrt-goal-bias", "--set", "goal_bias=-0.1"], "0 <= goal_bias <= 1"),
        ([*NCRRT, "--set", "alpha=0"], "alpha >= 1"),
        ([*NCRRT, "--set", "alpha=1.5"], "alpha must be an integer"),
        ([*NCRRT, "--set", "sigma=1"], "0 <= sigma < 1"),
        ([*NCRRT, "--set", "sigma=-0.1"], "0 <= sigma < 1"),
        ([*NCRRT, "--set", "radius=0"], "radius > 0"),
        ([*NCRRT, "--set", "cluster_size=0"], "1 <= cluster_size <= 1_000_000"),
        ([*NCRRT, "--set", "narrow_attempts=0"], "1 <= narrow_attempts <= 1_000_000"),
        ([*NCRRT, "--set", "narrow_test=exact"], "one of cluster, map"),
        (["plan", "--set", "step=nan"], "must be finite"),
        (["plan", "--set", "alpha"], "--set takes NAME=VALUE"),
        (["plan", "--set", "alpha=2", "--set", "alpha=3"], "set twice"),
        (["plan", "--step", "5", "--set", "step=4"], "set twice"),
        (["plan", "missing.png", "--start", "1,1", "--goal", "2,2"], "map file not found"),
        (["plan", "missing.png"], "--start and --goal are required"),
        (["plan", "--plot", "out.txt"], "must end in .png"),
        (["plan", "--plot", "/no/such/folder/x.png"], "does not exist"),
        (["plan", "--seed", "x"], "invalid int value"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_is_one_clear_line_and_exit_2(capsys, argv, message):
    code = None
    try:
        code = main(argv)
    except SystemExit as e:  # argparse's own errors
        code = e.code
    _, err = capsys.readouterr()
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_bad_input_from_a_real_process_has_no_traceback():
    """Through ``python -m ncrrt`` (the package's __main__), which runs the command."""
    p = subprocess.run(
        [sys.executable, "-m", "ncrrt", "plan", "--start", "1000,1"],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.count("\n") == 1


def test_planners_listing(capsys):
    code, out, _ = run(capsys, "planners", "--json")
    d = json.loads(out)
    assert code == 0
    assert set(d) >= {"rrt-basic", "rrt-goal-bias", "rrt-goal-zoom", "ncrrt", "ncrrt-goal-bias"}
    assert d["ncrrt"]["parameters"]["goal_bias"] == 0.0
    assert d["ncrrt-goal-bias"]["parameters"]["goal_bias"] == 0.1
    assert d["rrt-basic"]["parameters"] == {
        "step": 20.0,
        "max_iterations": 1500,
        "max_checks": 0,
        "max_time": 0.0,
        "resolution": None,
        "goal_tolerance": 0.0,
    }
    assert d["ncrrt"]["family"] == "rrt"
    assert d["ncrrt"]["schedule"][0] == {"sampler": "narrow-{narrow_test}", "every": "alpha"}
    code, out, _ = run(capsys, "planners")
    assert "alpha (alpha) = 3" in out and "sigma (sigma) = 0.4" in out


def test_help(capsys):
    with pytest.raises(SystemExit) as e:
        main(["plan", "--help"])
    assert e.value.code == 0
    assert "--start" in capsys.readouterr().out


# ---------------------------------------------------------------- maps
@pytest.mark.parametrize(
    "fmt,mode",
    [
        ("png", "L"),
        ("png", "RGB"),
        ("png", "RGBA"),
        ("bmp", "RGB"),
        ("pgm", "L"),
        ("jpg", "L"),
        ("png", "I;16"),
        ("png", "1"),
    ],
)
def test_image_formats(tmp_path, fmt, mode):
    grey = np.full((20, 30), 255, np.uint8)
    grey[5:10, 10:20] = 0
    if mode == "I;16":
        img = Image.fromarray(grey.astype(np.uint16) * 257)
    elif mode == "1":
        img = Image.fromarray(grey).convert("1")
    else:
        img = Image.fromarray(grey).convert(mode)
    path = tmp_path / f"m.{fmt}"
    img.save(path)
    m = ncrrt.load_map(path)
    assert m.blocked.shape == (20, 30)
    expect = grey < 128
    assert (m.blocked == expect).mean() > 0.97  # JPEG blurs edges a little
    assert m.blocked[7, 15] and not m.blocked[0, 0]


def test_threshold_and_invert(tmp_path):
    grey = np.array([[0, 100, 140, 255]], np.uint8)
    Image.fromarray(grey).save(tmp_path / "g.png")
    assert ncrrt.load_map(tmp_path / "g.png").blocked.tolist() == [[True, True, False, False]]
    assert ncrrt.load_map(tmp_path / "g.png", threshold=0.3).blocked.tolist() == [
        [True, False, False, False]
    ]
    assert ncrrt.load_map(tmp_path / "g.png", invert=True).blocked.tolist() == [
        [False, False, True, True]
    ]
    with pytest.raises(ncrrt.InputError, match="threshold"):
        ncrrt.load_map(tmp_path / "g.png", threshold=0)


def test_transparent_pixels_are_free(tmp_path):
    rgba = np.zeros((4, 4, 4), np.uint8)  # black but fully transparent
    rgba[0, 0] = (0, 0, 0, 255)  # one opaque black pixel
    Image.fromarray(rgba, "RGBA").save(tmp_path / "t.png")
    m = ncrrt.load_map(tmp_path / "t.png")
    assert m.blocked.sum() == 1 and m.blocked[0, 0]


def test_decompression_bomb_is_refused(tmp_path):
    # just over the default limit of 10^8 pixels (a small file: one colour compresses)
    Image.new("1", (10001, 10000), 1).save(tmp_path / "bomb.png")
    with pytest.raises(ncrrt.InputError, match="over the limit"):
        ncrrt.load_map(tmp_path / "bomb.png")
    big = ncrrt.load_map(tmp_path / "bomb.png", max_pixels=10**8 + 10**4)
    assert big.blocked.shape == (10000, 10001) and not big.blocked.any()


def test_not_an_image(tmp_path):
    (tmp_path / "x.png").write_text("hello")
    with pytest.raises(ncrrt.InputError, match="not an image"):
        ncrrt.load_map(tmp_path / "x.png")
    with pytest.raises(ncrrt.InputError, match="folder"):
        ncrrt.load_map(tmp_path)


def test_array_maps_and_world_units():
    b = np.zeros((10, 20), bool)
    b[:, 5] = True
    m = ncrrt.load_map(b)
    assert m.lo.tolist() == [0, 0] and m.hi.tolist() == [20, 10]
    w = ncrrt.GridMap(b, cell_size=0.5, origin=(-1.0, 2.0))
    assert w.hi.tolist() == [9.0, 7.0]
    assert not w.is_free((-1 + 5 * 0.5 + 0.1, 3.0)) and w.is_free((-0.9, 2.1))
    r = ncrrt.plan(w, (-0.9, 2.1), (8.9, 6.9), planner="rrt-basic", step=0.5)
    assert not r.success  # the wall spans the map
    with pytest.raises(ncrrt.InputError, match="2-D"):
        ncrrt.GridMap(np.zeros(5))
    with pytest.raises(ncrrt.InputError, match="cell_size"):
        ncrrt.GridMap(b, cell_size=0)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        (dict(seed=-1), "non-negative"),
        (dict(seed=1.5), "seed must be"),
        (dict(seed=True), "seed must be"),
        (dict(planner="rrt-basic", alpha=3), "has no parameter 'alpha'"),
        (dict(max_iterations=2.5), "must be an integer"),
        (dict(step="big"), "must be a number"),
        (dict(planner="ncrrt", early_stop="maybe"), "true or false"),
    ],
)
def test_python_api_bad_input(demo, kwargs, message):
    with pytest.raises(ncrrt.InputError, match=message):
        ncrrt.plan(demo, (60, 250), (440, 250), **kwargs)


def test_start_goal_errors_name_which_and_where(demo):
    with pytest.raises(ncrrt.InputError, match=r"goal \(600, 5\) is outside the map"):
        ncrrt.plan(demo, (60, 250), (600, 5))
    with pytest.raises(ncrrt.InputError, match="start has 3 coordinates"):
        ncrrt.plan(demo, (60, 250, 1), (440, 250))
    with pytest.raises(ncrrt.InputError, match="not finite"):
        ncrrt.plan(demo, (np.nan, 250), (440, 250))
    sp = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1])
    with pytest.raises(ncrrt.InputError, match="outside the space"):
        ncrrt.plan(sp, (0.5, 0.5, 1.5), (0.1, 0.1, 0.1))
    with pytest.raises(ncrrt.InputError, match="narrow_test='map' needs a grid map"):
        ncrrt.plan(sp, (0.5, 0.5, 0.5), (0.1, 0.1, 0.1), planner="ncrrt", narrow_test="map")
    with pytest.raises(ncrrt.InputError, match="hi must exceed lo"):
        ncrrt.BoxSpace([0, 0], [1, 0])


def test_registry():
    pl = ncrrt.Planner("test-reg", "a test", goal_draw="point", defaults={"goal_bias": 0.3})
    ncrrt.register_planner(pl)
    with pytest.raises(ncrrt.InputError, match="exists"):
        ncrrt.register_planner(pl)
    assert ncrrt.get_planner("test-reg").parameters()["goal_bias"] == 0.3
    with pytest.raises(ncrrt.InputError, match="does not take"):
        ncrrt.Planner("bad", "x", defaults={"alpha": 2})
