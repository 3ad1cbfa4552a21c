"""Real maps: ROS YAML, MovingAI .map/.scen, image arrays; inflation and clearance; the CLI.

Every map here is written by the test itself, small, in the file's own format.
"""

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

import ncrrt
from ncrrt import clearance as C
from ncrrt.cli import main
from ncrrt.defaults import GRID_SAMPLER
from ncrrt.formats import MidGreyWarning
from ncrrt.formats import image as fimage
from ncrrt.formats.movingai import read_scen

ROS_YAML = "image: {image}\nresolution: {res}\norigin: [{ox}, {oy}, {yaw}]\n{extra}"


def write_ros(tmp_path, img, *, res=0.1, ox=0.0, oy=0.0, yaw=0.0, extra="", name="m"):
    """Save `img` (uint8 array, or a PIL image) and a YAML naming it; return the YAML."""
    pic = img if isinstance(img, Image.Image) else Image.fromarray(np.asarray(img, np.uint8))
    suffix = ".png" if pic.mode in ("LA", "RGBA") else ".pgm"
    pic.save(tmp_path / f"{name}{suffix}")
    y = tmp_path / f"{name}.yaml"
    text = ROS_YAML.format(image=f"{name}{suffix}", res=res, ox=ox, oy=oy, yaw=yaw, extra=extra)
    y.write_text(text)
    return y


def write_map(tmp_path, rows, header=None, name="a.map"):
    h, w = len(rows), len(rows[0])
    head = header if header is not None else f"type octile\nheight {h}\nwidth {w}\n"
    p = tmp_path / name
    p.write_text(head + "map\n" + "\n".join(rows) + "\n")
    return p


# ---------------------------------------------------------------- ROS
LEVELS = np.array([[0, 50, 89, 90, 150, 204, 205, 230, 254, 255]], np.uint8)


def ros_classes(x, negate=False, occ=0.65, free=0.196):
    p = x / 255.0 if negate else (255.0 - x) / 255.0
    return p < free, p > occ


def test_ros_thresholds_and_unknown(tmp_path):
    y = write_ros(tmp_path, LEVELS, extra="negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    free, occ = ros_classes(LEVELS[0].astype(float))
    assert occ.tolist() == [True, True, True, False, False, False, False, False, False, False]
    assert free.tolist() == [False] * 6 + [False, True, True, True]
    m = ncrrt.load_map(y)
    assert m.blocked[0].tolist() == (~free).tolist()  # unknown counts as blocked
    m2 = ncrrt.load_map(y, unknown_free=True)
    assert m2.blocked[0].tolist() == occ.tolist()
    y3 = write_ros(tmp_path, LEVELS, extra="occupied_thresh: 0.3\nfree_thresh: 0.25\n", name="t")
    assert ncrrt.load_map(y3).blocked[0].tolist() == [True] * 5 + [False] * 5  # p<0.25: x>191


def test_ros_negate(tmp_path):
    y = write_ros(tmp_path, LEVELS, extra="negate: 1\n")
    free, occ = ros_classes(LEVELS[0].astype(float), negate=True)
    assert free.tolist() == [True] + [False] * 9  # 50 / 255 = 0.19608 is not below 0.196
    assert occ.tolist() == [False] * 5 + [True] * 5  # x / 255 > 0.65: x >= 166
    assert ncrrt.load_map(y).blocked[0].tolist() == (~free).tolist()
    assert ncrrt.load_map(y, unknown_free=True).blocked[0].tolist() == occ.tolist()


def test_ros_trinary_scale_and_raw(tmp_path):
    la = np.zeros((1, 3, 2), np.uint8)
    la[0, :, 0] = 255  # white: free
    la[0, :, 1] = (255, 0, 128)  # opaque, transparent, half
    pic = Image.fromarray(la, "LA")
    tri = ncrrt.load_map(write_ros(tmp_path, pic, name="tri"))
    assert tri.blocked[0].tolist() == [False, False, False]  # trinary reads colour only
    sc = ncrrt.load_map(write_ros(tmp_path, pic, extra="mode: scale\n", name="sc"))
    assert sc.blocked[0].tolist() == [False, True, True]  # transparent = unknown
    sc_free = ncrrt.load_map(tmp_path / "sc.yaml", unknown_free=True)
    assert sc_free.blocked[0].tolist() == [False, False, False]
    # scale: intermediate occupancy is neither free nor occupied
    mid = ncrrt.load_map(write_ros(tmp_path, [[128, 255]], extra="mode: scale\n", name="mid"))
    assert mid.blocked[0].tolist() == [True, False]
    raw = np.array([[0, 10, 19, 30, 64, 66, 100, 101, 255]], np.uint8)
    r = ncrrt.load_map(write_ros(tmp_path, raw, extra="mode: raw\nnegate: 1\n", name="raw"))
    assert r.blocked[0].tolist() == [False, False, False, True, True, True, True, True, True]
    r2 = ncrrt.load_map(tmp_path / "raw.yaml", unknown_free=True)
    assert r2.blocked[0].tolist() == [False, False, False, False, False, True, True, False, False]


def test_unknown_space_is_not_free_by_default(tmp_path):
    # a map_saver-style map: mostly unknown grey (205), a free room (254), walls (0)
    img = np.full((60, 80), 205, np.uint8)
    img[10:30, 10:40] = 254
    img[10:30, 10] = 0
    y = write_ros(tmp_path, img)
    with pytest.warns(MidGreyWarning, match=r"m.pgm: 8\d% of the pixels are mid-grey"):
        plain = ncrrt.load_map(tmp_path / "m.pgm")  # read as a plain image
    assert plain.free_fraction > 0.99
    m = ncrrt.load_map(y)
    assert m.free_fraction == pytest.approx(20 * 29 / (60 * 80))
    with pytest.raises(ncrrt.InputError, match="in an obstacle"):
        ncrrt.plan(m, (2.5, 2.5), (7.5, 5.5))  # the goal is in unknown space


def test_ros_origin_and_flip(tmp_path):
    img = np.full((4, 5), 254, np.uint8)
    img[1, 3] = 0  # image row 1 (from the top), column 3
    m = ncrrt.load_map(write_ros(tmp_path, img, res=0.1, ox=1.0, oy=2.0))
    assert m.y_up and m.units == "m" and m.lo.tolist() == [1.0, 2.0]
    assert m.hi.tolist() == pytest.approx([1.5, 2.4])
    x, y = m.pixel_center(3, 1)
    assert (x, y) == pytest.approx((1.35, 2.25))  # 4 - 1 - 0.5 = 2.5 pixels up
    assert not m.is_free((x, y)) and m.is_free((1.35, 2.15)) and m.is_free((1.35, 2.35))
    assert m.to_pixel((x, y)) == (3, 1)
    assert m.blocked[2, 3] and m.blocked.sum() == 1  # stored with row 0 at the bottom
    # messages name the file's own pixel, not the stored (flipped) row
    assert m.describe_cell(*m.cell_of((x, y))) == "image pixel col 3, row 1 (row 0 at the top)"
    plain = ncrrt.load_map(tmp_path / "m.pgm", threshold=0.5)
    assert plain.describe_cell(*plain.cell_of((3.5, 1.5))) == "cell col 3, row 1"
    assert plain.blocked[1, 3]


@given(
    rows=st.integers(1, 30),
    cols=st.integers(1, 30),
    y_up=st.booleans(),
    s=st.sampled_from([0.05, 0.1, 1.0, 2.5]),
    ox=st.floats(-50, 50),
    oy=st.floats(-50, 50),
    data=st.data(),
)
def test_round_trip_pixel_world_pixel(rows, cols, y_up, s, ox, oy, data):
    m = ncrrt.GridMap(np.zeros((rows, cols), bool), cell_size=s, origin=(ox, oy), y_up=y_up)
    c = data.draw(st.integers(0, cols - 1))
    r = data.draw(st.integers(0, rows - 1))
    x, y = m.pixel_center(c, r)
    assert m.to_pixel((x, y)) == (c, r)
    assert m.contains((x, y))
    cc, rr = m.to_pixel(np.array([[x, y], [x, y]]))
    assert cc.tolist() == [c, c] and rr.tolist() == [r, r]
    assert m.cell_of((x, y)) == (c, rows - 1 - r if y_up else r)


@pytest.mark.parametrize(
    "text,message",
    [
        ("image: m.pgm\nresolution: 0.1\n", "missing key"),
        ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n", "yaw 0.5 is not 0"),
        ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "resolution must be positive"),
        ("image: m.pgm\nresolution: x\norigin: [0, 0, 0]\n", "resolution must be a finite"),
        ("image: m.pgm\nresolution: 0.1\norigin: 3\n", r"origin must be \[x, y, yaw\]"),
        ("image: nope.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "does not exist"),
        ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fuzzy\n", "mode must be"),
        ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", "negate must be"),
        (
            "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n",
            "free_thresh <= occupied_thresh",
        ),
        ("image: [m.pgm\n", "not valid YAML"),
        ("- a\n- b\n", "must be a mapping"),
    ],
)
def test_bad_ros_files(tmp_path, text, message):
    Image.fromarray(np.full((3, 3), 254, np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "bad.yaml").write_text(text)
    with pytest.raises(ncrrt.InputError, match=message):
        ncrrt.load_map(tmp_path / "bad.yaml")
    with pytest.raises(ncrrt.InputError, match="threshold, invert"):
        ncrrt.load_map(tmp_path / "bad.yaml", threshold=0.5)


@pytest.mark.parametrize(
    "res,origin",
    [
        ("5e-2", "[-1e1, 0, 0]"),
        ("5.0e-2", "[-1.0e+1, 0.0, 0]"),
        ('"0.05"', "['-10', 0, 0.]"),
        ("!!float 5e-2", "[-10, 0, 0]"),
        ("0.5e-1", "[-1E1, 0e0, -0.0]"),
    ],
)
def test_ros_numbers_as_ros_reads_them(tmp_path, res, origin):
    Image.fromarray(np.full((3, 4), 254, np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "a.yaml").write_text(f"image: m.pgm\nresolution: {res}\norigin: {origin}\n")
    m = ncrrt.load_map(tmp_path / "a.yaml")
    assert m.cell_size == pytest.approx(0.05) and m.origin == (-10.0, 0.0)
    assert m.hi.tolist() == pytest.approx([-9.8, 0.15])


def test_ros_errors_show_a_short_value(tmp_path):
    Image.fromarray(np.full((3, 3), 254, np.uint8)).save(tmp_path / "m.pgm")
    long = "x" * 5000
    (tmp_path / "a.yaml").write_text(f"image: m.pgm\nresolution: {long}\norigin: [0, 0]\n")
    with pytest.raises(ncrrt.InputError, match="resolution must be a finite number") as e:
        ncrrt.load_map(tmp_path / "a.yaml")
    assert len(str(e.value)) < len(str(tmp_path)) + 150
    (tmp_path / "a.yaml").write_text("image: m.pgm\nresolution: 1e999\norigin: [0, 0]\n")
    with pytest.raises(ncrrt.InputError, match="resolution must be a finite number, got inf"):
        ncrrt.load_map(tmp_path / "a.yaml")
    head = "image: m.pgm\nresolution: 0.1\norigin: [0, 0]\n"
    (tmp_path / "a.yaml").write_text(head + "x: 1" + "0" * 5000)
    with pytest.raises(ncrrt.InputError, match="not valid YAML"):
        ncrrt.load_map(tmp_path / "a.yaml")  # an int of more digits than Python converts


# ---------------------------------------------------------------- MovingAI
def test_movingai_characters_and_orientation(tmp_path):
    m = ncrrt.load_map(write_map(tmp_path, ["..G.S", ".@O..", "TW..."]))
    assert m.units == "cells" and not m.y_up and m.cell_size == 1.0
    assert m.blocked.astype(int).tolist() == [[0, 0, 0, 0, 0], [0, 1, 1, 0, 0], [1, 1, 0, 0, 0]]
    assert not m.is_free((1.5, 1.5)) and m.is_free((2.5, 0.5))  # x = column, y = row


def test_movingai_variants(tmp_path):
    rows = ["....", ".@@.", "...."]
    want = ncrrt.load_map(write_map(tmp_path, rows)).blocked
    no_type = write_map(tmp_path, rows, header="height 3\nwidth 4\n", name="b.map")
    assert np.array_equal(ncrrt.load_map(no_type).blocked, want)
    crlf = tmp_path / "c.map"
    crlf.write_bytes(
        b"type octile\r\nwidth 4\r\nheight 3\r\nmap\r\n"
        + b"\r\n".join(r.encode() for r in rows)
        + b"\r\n\r\n"
    )
    assert np.array_equal(ncrrt.load_map(crlf).blocked, want)
    own = write_map(
        tmp_path, ["__#_", "_##_"], header="height 2\nwidth 4\nfree _\nobstacle #\n", name="d.map"
    )
    assert ncrrt.load_map(own).blocked.astype(int).tolist() == [[0, 0, 1, 0], [0, 1, 1, 0]]


@pytest.mark.parametrize(
    "header,rows,message",
    [
        ("type octile\nheight 2\nwidth 3\n", ["...", ".x."], "character 'x' at column 1"),
        ("type octile\nheight 3\nwidth 3\n", ["...", "..."], "height 3, the map has 2 rows"),
        ("type octile\nheight 2\nwidth 3\n", ["...", "...."], "line 6: row of 4 characters"),
        ("type octile\nwidth 3\n", ["..."], "no 'height' line"),
        ("type octile\nheight 1\nwidth 3\ncolour blue\n", ["..."], "is not a MovingAI header line"),
        ("type octile\nheight zero\nwidth 3\n", ["..."], "height must be a positive"),
    ],
)
def test_bad_movingai_files(tmp_path, header, rows, message):
    with pytest.raises(ncrrt.InputError, match=message):
        ncrrt.load_map(write_map(tmp_path, rows, header=header))


def test_movingai_without_map_line(tmp_path):
    rows = ["..@.", "@...", "...."]
    want = ncrrt.load_map(write_map(tmp_path, rows)).blocked
    for head in ("type octile\nheight 3\nwidth 4\n", "width 4\n\nheight 3\n"):
        (tmp_path / "x.map").write_text(head + "\n".join(rows) + "\n")
        assert np.array_equal(ncrrt.load_map(tmp_path / "x.map").blocked, want)
    (tmp_path / "x.map").write_text("type octile\nheight 3\nwidth 4\n" + "\n".join(rows[:2]))
    with pytest.raises(ncrrt.InputError, match="height 3, the map has 2 rows"):
        ncrrt.load_map(tmp_path / "x.map")
    for text in ("type octile\nheight 1\n.\n", "type octile\nheight 1\nwidth 1\n", ""):
        (tmp_path / "x.map").write_text(text)
        with pytest.raises(ncrrt.InputError, match=r"no 'map' line|is not a MovingAI header"):
            ncrrt.load_map(tmp_path / "x.map")


def test_movingai_line_ends_and_line_numbers(tmp_path):
    rows = ["....", ".@@.", "...."]
    want = ncrrt.load_map(write_map(tmp_path, rows)).blocked
    mixed = b"height 3\r\nwidth 4\r\nmap\r\n....\r\n.@@.\n....\n  \n\r\n\n"
    (tmp_path / "m.map").write_bytes(mixed)
    assert np.array_equal(ncrrt.load_map(tmp_path / "m.map").blocked, want)
    (tmp_path / "m.map").write_bytes(b"height 3\nwidth 4\nmap\n....\n.@@.\n...x\n")
    with pytest.raises(ncrrt.InputError, match=r"line 6: character 'x' at column 3"):
        ncrrt.load_map(tmp_path / "m.map")
    (tmp_path / "m.map").write_bytes(b"height 3\nwidth 4\n....\n.@\n....\n")  # no map line
    with pytest.raises(ncrrt.InputError, match=r"line 4: row of 2 characters"):
        ncrrt.load_map(tmp_path / "m.map")
    (tmp_path / "m.map").write_bytes(b"height 2\nwidth 4\nmap\n....\n...  \n")
    with pytest.raises(ncrrt.InputError, match=r"line 5: row of 5 characters"):
        ncrrt.load_map(tmp_path / "m.map")  # spaces that end a row are part of it


def test_movingai_size_is_checked_from_the_header(tmp_path):
    (tmp_path / "big.map").write_text("type octile\nheight 100000\nwidth 100000\nmap\n....\n")
    with pytest.raises(ncrrt.InputError, match="over the limit of 100,000,000"):
        ncrrt.load_map(tmp_path / "big.map")
    p = write_map(tmp_path, ["...."] * 3)
    with pytest.raises(ncrrt.InputError, match="over the limit of 11"):
        ncrrt.load_map(p, max_pixels=11)
    assert ncrrt.load_map(p, max_pixels=12).blocked.shape == (3, 4)


SCEN = "version 1\n0\ta.map\t6\t4\t0\t0\t5\t3\t6.41421\n1\ta.map\t6\t4\t5\t0\t0\t3\t7.24264\n"


def test_scen_queries(tmp_path):
    (tmp_path / "a.scen").write_text(SCEN)
    q = read_scen(tmp_path / "a.scen")
    assert len(q) == 2 and q[1].index == 1 and q[1].bucket == 1 and q[1].map == "a.map"
    assert (q[0].start, q[0].goal) == ((0.5, 0.5), (5.5, 3.5))
    assert q[0].optimal_length == pytest.approx(6.41421)
    (tmp_path / "s.scen").write_text("version 1.0\n0 a.map 6 4 0 0 5 3 6.4\n")
    assert read_scen(tmp_path / "s.scen")[0].goal == (5.5, 3.5)
    for text, message in [
        ("0\ta.map\t6\t4\t0\t0\t5\t3\t6\n", "starts with 'version 1'"),
        ("version 2\n", "is not 1 or 1.0"),
        ("version 1\n0\ta.map\t6\t4\t0\t0\t5\n", "9 fields"),
        ("version 1\n0\ta.map\t6\t4\t0\t0\t6\t3\t1\n", "outside the 6 x 4 map"),
        ("version 1\n0\ta.map\t6\t4\t0\t0\t5\tq\t1\n", "must be numbers"),
    ]:
        (tmp_path / "b.scen").write_text(text)
        with pytest.raises(ncrrt.InputError, match=message):
            read_scen(tmp_path / "b.scen")


# ---------------------------------------------------------------- arrays and images
def test_uint8_arrays_need_a_stated_meaning():
    img = np.full((4, 6), 255, np.uint8)
    img[:, 2] = 0
    with pytest.raises(ncrrt.InputError, match="ambiguous"):
        ncrrt.load_map(img)
    with pytest.raises(ncrrt.InputError, match="must be boolean"):
        ncrrt.GridMap(img)
    m = ncrrt.load_map(img, threshold=0.5)  # grey levels: 255 = white = free
    assert m.blocked[:, 2].all() and m.blocked.sum() == 4
    assert ncrrt.load_map(img, threshold=0.5, invert=True).blocked.sum() == 20
    assert ncrrt.load_map(img != 0, invert=True).blocked.sum() == 4
    with pytest.raises(ncrrt.InputError, match=r"must lie in \[0, 1\]"):
        ncrrt.load_map(np.full((2, 2), 3.0), threshold=0.5)
    with pytest.raises(ncrrt.InputError, match="needs no threshold"):
        ncrrt.load_map(img == 0, threshold=0.5)


def test_images_by_map_servers_trinary_rule(tmp_path):
    Image.fromarray(LEVELS).save(tmp_path / "t.pgm")
    free, occ = ros_classes(LEVELS[0].astype(float))
    tri = ncrrt.load_map(tmp_path / "t.pgm", trinary=True)
    assert tri.blocked[0].tolist() == (~free).tolist()  # unknown blocked, as map_server
    assert not tri.y_up and tri.units == "px"
    loose = ncrrt.load_map(tmp_path / "t.pgm", trinary=True, unknown_free=True)
    assert loose.blocked[0].tolist() == occ.tolist()
    neg = ncrrt.load_map(tmp_path / "t.pgm", trinary=True, invert=True)
    assert neg.blocked[0].tolist() == (~ros_classes(LEVELS[0] / 1.0, negate=True)[0]).tolist()
    own = ncrrt.load_map(tmp_path / "t.pgm", free_thresh=np.float32(0.25), occupied_thresh=0.3)
    assert own.blocked[0].tolist() == [True] * 5 + [False] * 5  # as the ROS test above
    only = ncrrt.load_map(tmp_path / "t.pgm", occupied_thresh=0.9, unknown_free=True)
    assert only.blocked[0].tolist() == ros_classes(LEVELS[0] / 1.0, occ=0.9)[1].tolist()
    # the same rule as a ROS map of the same image
    y = write_ros(tmp_path, LEVELS, name="same")
    assert ncrrt.load_map(y).blocked[::-1].tolist() == tri.blocked.tolist()
    arr = ncrrt.load_map(LEVELS, trinary=True)  # grey arrays too
    assert arr.blocked.tolist() == tri.blocked.tolist()
    for kw, message in [
        ({"trinary": True, "threshold": 0.5}, "either threshold or the trinary rule"),
        ({"free_thresh": 0.7}, "free_thresh <= occupied_thresh"),
        ({"occupied_thresh": float("nan")}, "occupied_thresh must be a finite number"),
        ({"unknown_free": True}, "unknown_free is for ROS maps"),
        ({"free_thresh": "low"}, "free_thresh must be a number"),
        ({"threshold": True}, "threshold must be a number"),
    ]:
        with pytest.raises(ncrrt.InputError, match=message):
            ncrrt.load_map(tmp_path / "t.pgm", **kw)
    with pytest.raises(ncrrt.InputError, match="the trinary rule"):
        ncrrt.load_map(y, trinary=True)  # a ROS map carries its own
    with pytest.raises(ncrrt.InputError, match="needs no threshold or trinary"):
        ncrrt.load_map(LEVELS < 100, trinary=True)


def test_mid_grey_read_as_free_warns_once_in_one_line(tmp_path):
    import warnings

    img = np.full((10, 10), 255, np.uint8)
    img[:, :2] = 0
    img[0, 2:] = 150  # 8 of 100 pixels mid-grey and free: no warning
    Image.fromarray(img).save(tmp_path / "a.png")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ncrrt.load_map(tmp_path / "a.png")
        ncrrt.load_map(tmp_path / "a.png", trinary=True)
        img[1, 2:4] = 205  # 10 of 100: a warning, unless the trinary rule or a threshold
        Image.fromarray(img).save(tmp_path / "a.png")  # blocks them
        ncrrt.load_map(tmp_path / "a.png", trinary=True)
        ncrrt.load_map(tmp_path / "a.png", threshold=0.81)
    with pytest.warns(MidGreyWarning) as got:
        ncrrt.load_map(tmp_path / "a.png")
    assert len(got) == 1 and "\n" not in str(got[0].message)
    assert "10% of the pixels are mid-grey" in str(got[0].message)
    assert "trinary=True" in str(got[0].message) and got[0].filename == __file__
    with pytest.warns(MidGreyWarning, match="the map array: 10%"):
        ncrrt.load_map(img, threshold=0.5)
    img[:, :2] = 255  # invert: 0.196 <= grey <= 0.65 is the band; 150 / 255 is in it
    with pytest.warns(MidGreyWarning, match="10%"):
        ncrrt.load_map(np.where(img == 205, 150, img).astype(np.uint8), threshold=0.9, invert=True)


@pytest.mark.filterwarnings("ignore::ncrrt.formats.MidGreyWarning")
@pytest.mark.parametrize("mode", ["L", "1", "LA", "RGB", "RGBA", "P", "I;16", "I", "F"])
def test_row_blocks_give_the_whole_image_rule(tmp_path, monkeypatch, mode):
    rng = np.random.default_rng(3)
    grey = rng.integers(0, 256, (23, 17)).astype(np.uint8)
    if mode in ("LA", "RGBA"):
        px = rng.integers(0, 256, (23, 17, len(mode))).astype(np.uint8)
        img = Image.fromarray(px, mode)
    elif mode == "RGB":
        img = Image.fromarray(rng.integers(0, 256, (23, 17, 3)).astype(np.uint8), "RGB")
    elif mode == "I;16":
        img = Image.fromarray(grey.astype(np.uint16) * 257)
    elif mode in ("I", "F"):
        img = Image.fromarray(grey.astype(np.int32 if mode == "I" else np.float32) * 200)
    else:
        img = Image.fromarray(grey).convert(mode)
    assert img.mode == mode
    name = "b.tiff" if mode in ("I", "F") else "b.png"
    img.save(tmp_path / name)
    want = fimage.to_grey(Image.open(tmp_path / name)) < 0.5  # the whole image at once
    y = write_ros(tmp_path, img if mode not in ("I", "F", "P") else grey, name="r")
    ros_want = ncrrt.load_map(y).blocked
    mai = write_map(tmp_path, ["".join(".@"[int(v)] for v in row) for row in want])
    monkeypatch.setattr(fimage, "BLOCK_PIXELS", 40)  # blocks of 2 rows, the last of one
    assert np.array_equal(ncrrt.load_map(tmp_path / name).blocked, want)
    assert np.array_equal(ncrrt.load_map(y).blocked, ros_want)
    assert np.array_equal(ncrrt.load_map(mai).blocked, want)
    arr = np.asarray(Image.open(tmp_path / name).convert("L")) if mode == "L" else grey
    assert np.array_equal(ncrrt.load_map(arr, threshold=0.5).blocked, arr < 127.5)


def test_missing_and_unreadable_files(tmp_path):
    for name in ("none.yaml", "none.map", "none.png"):
        with pytest.raises(ncrrt.InputError, match="not found"):
            ncrrt.load_map(tmp_path / name)
    with pytest.raises(ncrrt.InputError, match="unknown_free is for ROS maps"):
        ncrrt.load_map(write_map(tmp_path, ["."]), unknown_free=True)


# ---------------------------------------------------------------- inflation and clearance
def square_distance(c, r, oc, orow):
    """Distance between the closed unit squares of cells (c, r) and (oc, orow)."""
    return math.hypot(max(abs(c - oc) - 1, 0), max(abs(r - orow) - 1, 0))


def test_inflation_rule_against_brute_force():
    rng = np.random.default_rng(5)
    for _ in range(6):
        b = rng.random((9, 11)) < 0.08
        r = float(rng.uniform(0.2, 3.5))
        got = C.inflate_blocked(b, r)
        obst = [
            (c, rr)
            for rr in range(-1, 10)
            for c in range(-1, 12)
            if not (0 <= rr < 9 and 0 <= c < 11) or b[rr, c]
        ]
        for rr in range(9):
            for c in range(11):
                near = min(square_distance(c, rr, oc, orow) for oc, orow in obst)
                assert got[rr, c] == (near < r), (rr, c, r)


def test_both_inflation_paths_agree(monkeypatch):
    rng = np.random.default_rng(2)
    b = rng.random((60, 70)) < 0.03
    for r in (0.5, 1.0, 2.0, 3.7, 6.0, 9.5):
        fast = C.inflate_blocked(b, r)
        monkeypatch.setattr(C, "_ROW_PASS_MAX", 0)
        edt = C.inflate_blocked(b, r)
        monkeypatch.undo()
        assert np.array_equal(fast, edt), r


def brute_clearance(m, path, per_segment=400):
    """Minimum over densely sampled path points of the exact point-to-square distance."""
    b = np.pad(m.blocked, 1, constant_values=True)
    rr, cc = np.nonzero(b)
    x0 = m.lo[0] + (cc - 1) * m.cell_size
    y0 = m.lo[1] + (rr - 1) * m.cell_size
    p = np.asarray(path, float)
    t = np.linspace(0, 1, per_segment)[:, None]
    pts = np.concatenate([a + t * (q - a) for a, q in itertools.pairwise(p)])
    dx = np.maximum(np.maximum(x0[None] - pts[:, :1], 0), pts[:, :1] - (x0[None] + m.cell_size))
    dy = np.maximum(np.maximum(y0[None] - pts[:, 1:], 0), pts[:, 1:] - (y0[None] + m.cell_size))
    return float(np.hypot(dx, dy).min())


def test_path_clearance_against_brute_force():
    rng = np.random.default_rng(9)
    for _ in range(15):
        m = ncrrt.GridMap(rng.random((12, 15)) < 0.1, cell_size=0.5, origin=(-1.0, 2.0))
        path = m.lo + rng.random((4, 2)) * (m.hi - m.lo)
        exact = C.path_clearance(m, path)
        brute = brute_clearance(m, path)
        step = float(np.max(np.linalg.norm(np.diff(path, axis=0), axis=1))) / 399
        assert exact <= brute + 1e-9
        assert exact >= brute - step / 2 - 1e-9


def test_path_clearance_known_values():
    b = np.zeros((11, 11), bool)
    b[5, 5] = True
    m = ncrrt.GridMap(b)
    assert C.path_clearance(m, [(4.5, 4.0)]) == pytest.approx(math.hypot(0.5, 1.0))
    assert C.path_clearance(m, [(1.0, 5.5), (3.0, 5.5)]) == pytest.approx(1.0)  # the left edge
    assert C.path_clearance(m, [(2.5, 5.5), (8.5, 5.5)]) == 0.0  # through the obstacle
    assert C.path_clearance(m, [(3.5, 3.0), (7.5, 3.0)]) == pytest.approx(2.0)
    assert C.path_clearance(m, [(-1.0, 5.0)]) == 0.0  # outside the map
    assert m.inflate(0.5).path_clearance([(4.5, 4.0)]) == pytest.approx(math.hypot(0.5, 1.0))


def test_inflated_map_keeps_the_robot_clear():
    b = np.zeros((30, 40), bool)
    b[10:20, 15:18] = True
    m = ncrrt.GridMap(b, cell_size=0.1, units="m")
    mi = m.inflate(0.25)
    assert mi.base is m and mi.robot_radius == 0.25 and mi.blocked.sum() > b.sum()
    assert np.array_equal(m.inflate(0).blocked, b)
    rng = np.random.default_rng(0)
    free = np.argwhere(~mi.blocked)
    for r, c in free[rng.choice(len(free), 40)]:
        corner = mi.lo + np.array([c, r]) * 0.1 + rng.random(2) * 0.1  # anywhere in the cell
        assert C.path_clearance(mi, [corner]) >= 0.25 - 1e-12
    r = ncrrt.plan(
        mi, (0.4, 1.5), (3.6, 1.5), planner="rrt-goal-bias", seed=1, step=0.4, max_iterations=5000
    )
    assert r.success and C.path_clearance(mi, r.path) >= 0.25 - 1e-12
    with pytest.raises(ncrrt.InputError, match="robot_radius"):
        m.inflate(-1)


# ---------------------------------------------------------------- planning in world units
def segment_pixels_free(points, pixel_free, spacing):
    for a, b in itertools.pairwise(points):
        n = max(2, int(np.linalg.norm(b - a) / spacing) + 2)
        for t in np.linspace(0, 1, n):
            if not pixel_free(a + t * (b - a)):
                return False
    return True


def office_image():
    """A 100 x 160 px map_saver-style office: walls, two doors, unknown outside."""
    img = np.full((100, 160), 205, np.uint8)
    img[5:95, 5:155] = 254
    img[5:95, [5, 154]] = 0
    img[[5, 94], 5:155] = 0
    img[5:95, 80] = 0
    img[20:32, 80] = 254  # a door, 0.6 m at 0.05 m per pixel
    img[50:94, 40] = 0
    img[70:82, 40] = 254
    return img


def test_ros_plan_in_world_units_passes_an_image_check(tmp_path):
    img = office_image()
    y = write_ros(tmp_path, img, res=0.05, ox=-3.0, oy=1.0)
    m = ncrrt.load_map(y, robot_radius=0.1)
    start, goal = (-2.0, 2.0), (3.5, 5.0)
    params = m.suggested_params(ncrrt.get_planner("ncrrt").parameters())
    r = ncrrt.plan(m, start, goal, planner="ncrrt", seed=3, max_iterations=5000, **params)
    assert r.success and r.path[0].tolist() == list(start) and r.path[-1].tolist() == list(goal)
    H = img.shape[0]

    def pixel_free(p):  # independent: world -> image pixel (row 0 at the top) -> grey value
        col = math.floor((p[0] + 3.0) / 0.05)
        row = H - 1 - math.floor((p[1] - 1.0) / 0.05)
        return 0 <= col < 160 and 0 <= row < H and img[row, col] == 254

    assert segment_pixels_free(r.path, pixel_free, 0.005)
    assert C.path_clearance(m, r.path) >= 0.1 - 1e-12


def test_movingai_plan_passes_a_character_check(tmp_path):
    rows = ["." * 20 for _ in range(12)]
    rows = [r[:9] + "@" + r[10:] if 0 < i < 11 else r for i, r in enumerate(rows)]
    p = write_map(tmp_path, rows)
    m = ncrrt.load_map(p)
    r = ncrrt.plan(m, (2.5, 6.5), (17.5, 6.5), seed=0, max_iterations=5000)
    assert r.planner == GRID_SAMPLER and r.params["step"] == m.suggested_params()["step"]

    def cell_free(q):
        c, rr = math.floor(q[0]), math.floor(q[1])
        return 0 <= c < 20 and 0 <= rr < 12 and rows[rr][c] == "."

    assert r.success and segment_pixels_free(r.path, cell_free, 0.01)


def random_free_pairs(m, n, rng):
    from scipy import ndimage

    labels, _ = ndimage.label(~m.blocked)
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == big)
    out = []
    for _ in range(n):
        (r0, c0), (r1, c1) = cells[rng.choice(len(cells), 2, replace=False)]
        out.append((m.cell_center(c0, r0), m.cell_center(c1, r1)))
    return out


@pytest.mark.parametrize("fmt", ["movingai", "ros"])
def test_suggested_defaults_succeed_with_k_5000(tmp_path, fmt):
    rng = np.random.default_rng(11)
    if fmt == "movingai":  # a 32 x 32 map with random blocks, as the MovingAI random maps
        grid = np.where(rng.random((32, 32)) < 0.2, "@", ".")
        m = ncrrt.load_map(write_map(tmp_path, ["".join(r) for r in grid]))
    else:
        m = ncrrt.load_map(write_ros(tmp_path, office_image(), res=0.05), robot_radius=0.1)
    pairs = random_free_pairs(m, 10, rng)
    for planner in ("rrt-basic", "ncrrt"):
        params = m.suggested_params(ncrrt.get_planner(planner).parameters())
        ok = sum(
            ncrrt.plan(m, s, g, planner=planner, seed=i, max_iterations=5000, **params).success
            for i, (s, g) in enumerate(pairs)
        )
        assert ok >= 10 * 0.95, (planner, ok)
    assert ncrrt.demo_map().suggested_params() == {}  # pixel maps keep the paper's values


def test_default_planner_fits_the_map(tmp_path):
    from ncrrt.defaults import BOX_PLANNER, GRID_SAMPLER, default_planner, grid_step
    from ncrrt.goals import Disc

    mai = ncrrt.load_map(write_map(tmp_path, ["......", ".@@@@.", "......"]))
    ros = ncrrt.load_map(write_ros(tmp_path, office_image(), res=0.05), robot_radius=0.1)
    demo = ncrrt.demo_map()
    for m in (mai, ros, demo):  # every grid map, goal regions too (two trees take them)
        assert default_planner(m) == GRID_SAMPLER
        assert default_planner(m, goal_tolerance=0.5) == GRID_SAMPLER
        assert default_planner(m, Disc((1.0, 1.0), 0.5)) == GRID_SAMPLER
    assert grid_step(mai) == mai.suggested_params()["step"]  # world units: the suggested one
    r = ncrrt.plan(mai, (0.5, 0.5), (5.5, 2.5), seed=1, max_iterations=5000)
    assert r.success and r.planner == GRID_SAMPLER
    assert r.params["step"] == mai.suggested_params()["step"]
    r = ncrrt.plan(mai, (0.5, 0.5), (5.5, 2.5), seed=1, max_iterations=5000, goal_tolerance=0.5)
    assert r.success and r.planner == GRID_SAMPLER
    named = ncrrt.plan(mai, (0.5, 0.5), (5.5, 2.5), planner="rrt-basic", max_iterations=5000)
    assert named.planner == "rrt-basic" and named.chosen_by is None  # a named planner wins
    # the paper's planners keep their values when named
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="ncrrt", seed=1)
    assert r.params["step"] == 20.0 and r.params["radius"] == 20.0
    assert default_planner(ncrrt.BoxSpace([0, 0], [1, 1], lambda p: True)) == BOX_PLANNER


def aisles_map(tmp_path):
    """A 400 x 240 MovingAI warehouse: shelf rows 3 cells deep and 150 long, aisles 6
    wide between them, 25-cell cross aisles."""
    b = np.zeros((240, 400), bool)
    for y in range(25, 215, 9):
        for x in range(25, 226, 175):
            b[y : y + 3, x : x + 150] = True
    return ncrrt.load_map(write_map(tmp_path, ["".join("@" if v else "." for v in r) for r in b]))


def test_map_defaults_succeed_where_the_paper_planner_does_not(tmp_path):
    # Queries from aisle to aisle (cells with a shelf within 6 cells above and below):
    # the default's sampling planner alone (a named budget: no fallback) with the
    # suggested step reaches 95% with K = 5000; the paper's one-tree planner does not.
    m = aisles_map(tmp_path)
    B = m.blocked
    aisle = [
        (c, r)
        for r in range(1, 239)
        for c in range(400)
        if not B[r, c] and B[max(0, r - 6) : r, c].any() and B[r + 1 : r + 7, c].any()
    ]
    rng = np.random.default_rng(5)
    pairs = []
    for _ in range(20):
        (c0, r0), (c1, r1) = (aisle[i] for i in rng.choice(len(aisle), 2, replace=False))
        pairs.append((m.cell_center(c0, r0), m.cell_center(c1, r1)))
    runs = [ncrrt.plan(m, s, g, seed=i, max_iterations=5000) for i, (s, g) in enumerate(pairs)]
    assert {r.planner for r in runs} == {GRID_SAMPLER}
    assert sum(r.success for r in runs) >= 19
    paper = sum(
        ncrrt.plan(m, s, g, planner="ncrrt", seed=i, max_iterations=5000).success
        for i, (s, g) in enumerate(pairs)
    )
    assert paper < 19, paper


# ---------------------------------------------------------------- plot
def test_plot_draws_ros_maps_up_with_metre_axes(tmp_path):
    from ncrrt.plot import draw_map, pyplot

    img = np.full((4, 6), 254, np.uint8)
    img[0, 0] = 0  # top-left of the image
    m = ncrrt.load_map(write_ros(tmp_path, img, res=0.5, ox=1.0, oy=2.0))
    plt = pyplot()
    fig, ax = plt.subplots()
    draw_map(ax, m)
    assert ax.get_ylim() == (2.0, 4.0) and ax.get_xlim() == (1.0, 4.0)
    assert ax.get_xlabel() == "x [m]"
    im = ax.images[0]
    assert im.origin == "lower" and im.get_array()[3, 0] == 0.0  # row 3 is the top (y 3.5-4)
    fig2, ax2 = plt.subplots()
    draw_map(ax2, ncrrt.demo_map())
    assert ax2.get_ylim() == (500.0, 0.0)  # pixel maps: y down, as before
    plt.close(fig)
    plt.close(fig2)


# ---------------------------------------------------------------- CLI
def test_cli_plan_ros_in_metres(tmp_path, capsys):
    y = write_ros(tmp_path, office_image(), res=0.05, ox=0.0, oy=0.0)
    code = main(
        [
            "plan",
            str(y),
            "--start",
            "1.5,2.0",
            "--goal",
            "6.0,3.5",
            "--robot-radius",
            "0.2",
            "--json",
            "--plot",
            str(tmp_path / "p.png"),
        ]
    )
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    assert d["path"][0] == [1.5, 2.0] and d["path"][-1] == [6.0, 3.5]
    assert d["clearance"] >= 0.2
    assert (tmp_path / "p.png").stat().st_size > 0


def test_cli_plan_scen_query_and_info(tmp_path, capsys):
    p = write_map(tmp_path, ["......", ".@@@@.", "......", "......"])
    (tmp_path / "a.scen").write_text(SCEN)
    assert main(["plan", str(p), "--scen", str(tmp_path / "a.scen"), "--query", "1"]) == 0
    out = capsys.readouterr().out
    assert "path found" in out and "clearance" in out
    assert main(["info", str(p)]) == 0
    out = capsys.readouterr().out
    assert f"{p}: 6 x 4 cells, origin (0, 0)" in out and "cells of" not in out
    assert "1 component(s) (4-connected)" in out
    assert "free: 83.3%" in out and f"default planner: {GRID_SAMPLER}, then lazy-theta" in out
    b = write_map(tmp_path, ["..@...", "..@...", "@@@...", "......"], name="b.map")
    assert main(["info", str(b), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["components"] == 2 and d["units"] == "cells"


@pytest.mark.parametrize(
    "args,message",
    [
        (["plan", "{d}/bad.yaml", "--start", "1,1", "--goal", "2,2"], "missing key"),
        (["plan", "{d}/bad.map", "--start", "1,1", "--goal", "2,2"], "character '?'"),
        (["info", "{d}/none.map"], "not found"),
        (["plan", "{d}/a.map", "--scen", "{d}/a.scen", "--query", "5"], "queries 0 to 1"),
        (["plan", "{d}/a.map", "--scen", "{d}/a.scen"], "needs --query"),
        (["plan", "{d}/w.map", "--scen", "{d}/a.scen", "--query", "0"], "is for a 6 x 4 map"),
    ],
)
def test_cli_bad_files_exit_2_with_one_line(tmp_path, capsys, args, message):
    (tmp_path / "bad.yaml").write_text("image: m.pgm\n")
    write_map(tmp_path, ["..?"], name="bad.map")
    write_map(tmp_path, ["......"] * 4)
    write_map(tmp_path, ["..."], name="w.map")
    (tmp_path / "a.scen").write_text(SCEN)
    code = main([a.format(d=tmp_path) for a in args])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and message in err
