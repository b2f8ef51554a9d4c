"""runtime.obstacles: the scenario's obstacle list (units, motion) and its one-line errors."""
import math

import numpy as np
import pytest

from rdm.errors import RdmInputError
from runtime.geometry import Cylinder, Sphere
from runtime.obstacles import parse

BALL = {"name": "ball", "sphere": {"center": [600, 200, 900], "radius": 60}, "soi": 160,
        "path": {"knots": [[0.5, [0, 0, 0]], [2, [0, -300, 0]], [3, [100, -300, 0]]]}}
POST = {"name": "post", "cylinder": {"p0": [400, -200, 0], "p1": [400, -200, 1200], "radius": 40}, "soi": 120,
        "path": {"amplitude": [0, 200, 50], "frequency_hz": 0.5, "phase_deg": 30}}


def test_units_and_shapes():
    ball, post = parse([BALL, POST], "s.yaml")
    assert ball.kind == "sphere" and ball.p0 == ball.p1 and np.allclose(ball.p0, [0.6, 0.2, 0.9])
    assert ball.radius == pytest.approx(0.06) and ball.soi == pytest.approx(0.16)
    assert post.omega == pytest.approx(math.pi) and post.phase == pytest.approx(math.radians(30))
    assert isinstance(ball.shape(0.0), Sphere) and isinstance(post.shape(0.0), Cylinder)
    assert parse(None, "s.yaml") == ()
    metres = parse([{"sphere": {"center": [1, 2, 3], "radius": 0.1}, "soi": 0.2}], "s.yaml", length_unit=1.0)[0]
    assert metres.p0 == (1.0, 2.0, 3.0) and metres.name == "obstacle0"


def test_knots_held_outside_and_linear_between():
    ball = parse([BALL], "s.yaml")[0]
    assert np.allclose(ball.motion(0.0)[0], 0) and np.allclose(ball.motion(0.0)[1], 0)   # before: held
    assert np.allclose(ball.motion(9.0)[0], [0.1, -0.3, 0]) and np.allclose(ball.motion(9.0)[1], 0)
    d, v, a = ball.motion(1.25)                       # halfway through the first segment
    assert np.allclose(d, [0, -0.15, 0]) and np.allclose(v, [0, -0.2, 0]) and np.allclose(a, 0)
    p0, p1, vel, _ = ball.at(2.5)
    assert np.allclose(p0, [0.65, -0.1, 0.9]) and np.allclose(p1, p0) and np.allclose(vel, [0.1, 0, 0])


@pytest.mark.parametrize("t", [0.1, 0.7, 1.3, 2.2, 2.9])
def test_velocity_and_acceleration_are_the_derivatives(t):
    """Central finite differences of the displacement (inside knot segments; the sinusoid added)."""
    both = dict(BALL, path={**BALL["path"], "amplitude": [30, 0, -20], "frequency_hz": 0.8})
    for ob in parse([POST, both], "s.yaml"):
        h = 1e-5
        d = [ob.motion(t + k * h)[0] for k in (-1, 0, 1)]
        _, v, a = ob.motion(t)
        assert np.allclose((d[2] - d[0]) / (2 * h), v, atol=1e-8)
        assert np.allclose((d[2] - 2 * d[1] + d[0]) / h**2, a, atol=1e-4)


def _bad(**change):
    entry = {k: v for k, v in dict(POST, **change).items() if v is not None}
    return [BALL, entry]


@pytest.mark.parametrize("raw, field, problem", [
    (_bad(soi=30), "obstacles[1].soi", "must be >= radius (40 mm)"),
    (_bad(cylinder={"p0": [0, 0, 0], "p1": [0, 0, 0], "radius": 5}), "obstacles[1].cylinder.p1", "zero-length axis"),
    (_bad(cylinder={"p0": [0, 0, float("nan")], "p1": [0, 0, 1], "radius": 5}), "obstacles[1].cylinder.p0[2]", "finite"),
    (_bad(cylinder={"p0": [0, 0, 0], "p1": [0, 0, 1], "radius": -5}), "obstacles[1].cylinder.radius", ">= 0"),
    (_bad(cylinder={"p0": [0, 0, 0], "p1": [0, 0, 1]}), "obstacles[1].cylinder.radius", "missing"),
    (_bad(soi=None), "obstacles[1].soi", "missing"),
    (_bad(colour="red"), "obstacles[1].colour", "unknown key"),
    (_bad(cylinder=None, box={"size": 1}), "obstacles[1].box", "unknown key"),
    (_bad(cylinder=None), "obstacles[1]", "exactly one of sphere, cylinder, capsule"),
    (_bad(sphere={"center": [0, 0, 0], "radius": 1}), "obstacles[1]", "exactly one of"),
    (_bad(path={"knots": [[0, [0, 0, 0]], [0, [1, 0, 0]]]}), "obstacles[1].path.knots[1][0]", "must increase"),
    (_bad(path={"knots": [[0, [0, 0]]]}), "obstacles[1].path.knots[0]", "expected [time_s, [x, y, z]]"),
    (_bad(path={"knots": [[0, [0, 0, "a"]]]}), "obstacles[1].path.knots[0][1][2]", "expected a number"),
    (_bad(path={"frequency_hz": 1}), "obstacles[1].path", "give knots and/or amplitude"),
    (_bad(path={"knots": [[0, [0, 0, 0]]], "frequency_hz": 1}), "obstacles[1].path.amplitude", "missing"),
    (_bad(path={"amplitude": [0, 0, 1], "frequency_hz": -1}), "obstacles[1].path.frequency_hz", ">= 0"),
    (_bad(name="ball"), "obstacles[1].name", "duplicate obstacle name"),
    ([BALL] * 9, "obstacles", "at most 8 obstacles"),
    ({"ball": BALL}, "obstacles", "expected a list"),
])
def test_bad_input_is_one_line(raw, field, problem):
    with pytest.raises(RdmInputError) as e:
        parse(raw, "s.yaml")
    assert e.value.field == field and problem in e.value.problem and e.value.source == "s.yaml"
    assert "\n" not in str(e.value)
