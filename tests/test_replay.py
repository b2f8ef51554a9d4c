"""runtime.replay: the self-contained HTML replay, rendered in headless Chromium (Debian's `chromium`).

The page must draw the arm, not only load: the DOM Chromium dumps after running the page carries the
number of shapes drawn (== arm primitives + obstacles), and the screenshot has pixels of the arm's and
the obstacle's colours. Without chromium these tests skip, except under CI (env CI set), where they
fail: .ci/run and `make test` install it.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from dataclasses import dataclass

import matplotlib.image
import numpy as np
import pytest

import rdm
from runtime import obstacles, replay
from runtime.avoidance import place_primitives
from runtime.views import ARM, OBSTACLE

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
Q_ISO = np.radians([0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76])
SIZE = (900, 700)


@dataclass
class FakeRun:
    """What the replay reads of a runtime.avoidance.Run."""
    t: np.ndarray
    log: dict
    pairs: list
    obstacles: tuple


@pytest.fixture(scope="module")
def robot():
    return rdm.load("rediestro")


def _run(robot, nk=600, sweep_deg=30.0):
    t = np.arange(nk) * 0.01
    q = Q_ISO + np.outer(np.sin(np.pi * t / t[-1]), np.radians([sweep_deg, 0, 0, -20, 0, 0, 0]))
    obs = obstacles.parse([{"name": "ball", "sphere": {"center": [300, 500, 1000], "radius": 80}, "soi": 200},
                           {"name": "post", "cylinder": {"p0": [600, 0, 300], "p1": [600, 0, 1300], "radius": 40},
                            "soi": 120}], "test")
    names = [n for n, _ in place_primitives(robot, Q_ISO)]
    gap = 0.1 - 0.05 * np.sin(np.pi * t / t[-1])
    log = {"q": q, "Pd": np.array([robot.forward_kinematics(x)[0] for x in q]), "gap_min": gap,
           "pair_min": np.zeros(nk, int), "n_active": np.ones(nk, int), "n_overlap": np.zeros(nk, int)}
    return FakeRun(t, log, [(names[-1], "ball")], obs)


@pytest.fixture(scope="module")
def page(robot, tmp_path_factory):
    runs = {"ca_off": _run(robot), "ca_on": _run(robot, sweep_deg=-30.0)}
    path = tmp_path_factory.mktemp("replay") / "replay.html"
    replay.write_replay(path, robot, runs, "test </script> <b>replay</b> & more")
    return path, runs


def _chromium(path, *args, fragment=""):
    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing under CI (.ci/run installs Debian's chromium)")
        pytest.skip("chromium is not installed (make test installs it when run as root; apt-get install chromium)")
    # as root Chromium needs --no-sandbox; a private profile keeps parallel runs apart
    cmd = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           f"--user-data-dir={path.parent / 'profile'}", "--virtual-time-budget=5000", *args,
           path.as_uri() + fragment]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def _body(dom: str) -> dict:
    m = re.search(r"<body([^>]*)>", dom)
    assert m, dom[:500]
    return dict(re.findall(r'data-(\w+)="([^"]*)"', m.group(1)))


def test_page_is_self_contained(page):
    path, runs = page
    text = path.read_text()
    assert not re.search(r"(src|href)\s*=|https?://|@import|url\(", text.replace("http://www.w3.org", ""))
    data = json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', text, re.S)
                      .group(1).replace("<\\/", "</"))
    assert "test &lt;/script&gt; &lt;b&gt;replay&lt;/b&gt; &amp; more" in text      # the title escaped in HTML
    assert "</script> <b>" not in text and data["title"] == "test </script> <b>replay</b> & more"
    assert [r["name"] for r in data["runs"]] == list(runs)
    for r, run in zip(data["runs"], runs.values()):
        assert len(r["frames"]) <= replay.MAX_FRAMES and len(r["t"]) == len(r["frames"])
        assert np.all(np.diff(r["t"]) > 0)
        k = int(np.argmin(run.log["gap_min"]))
        assert run.t[k] in r["t"]                                  # the closest instant is a frame
        assert len(r["frames"][0]) == 6 * len(r["shapes"])


def test_chromium_draws_the_arm(page, robot):
    path, runs = page
    res = _chromium(path, "--dump-dom")
    assert res.returncode == 0, res.stderr[-2000:]
    body = _body(res.stdout)
    n_prims = len(robot.model.collision.primitives)
    n_obs = len(runs["ca_off"].obstacles)
    assert int(body["drawn"]) == n_prims + n_obs
    assert int(body["soi"]) == n_obs                              # both obstacles have an SOI larger than them
    assert body["variant"] == "ca_off" and body["frame"] == "0"


def test_chromium_address_selects_variant_and_frame(page):
    path, _ = page
    res = _chromium(path, "--dump-dom", fragment="#run=1&frame=40")
    assert res.returncode == 0, res.stderr[-2000:]
    body = _body(res.stdout)
    assert body["variant"] == "ca_on" and body["frame"] == "40"


def _near(img, hex_colour, tol=4):
    rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])
    return np.all(np.abs(img[..., :3].astype(int) - rgb) <= tol, axis=-1)


def test_chromium_screenshot_shows_arm_and_obstacle(page):
    path, _ = page
    shot = path.parent / "shot.png"
    res = _chromium(path, f"--screenshot={shot}", f"--window-size={SIZE[0]},{SIZE[1]}")
    assert res.returncode == 0 and shot.exists(), res.stderr[-2000:]
    img = (matplotlib.image.imread(shot) * 255).round().astype(int)
    assert img.shape[:2] == (SIZE[1], SIZE[0])
    arm, obstacle = _near(img, ARM), _near(img, OBSTACLE)
    assert arm.sum() > 0.01 * arm.size, arm.sum()                 # the arm covers a good part of the view
    assert obstacle.sum() > 200, obstacle.sum()
    colours = np.unique(img[..., :3].reshape(-1, 3), axis=0)
    assert len(colours) > 50                                      # not a blank page
