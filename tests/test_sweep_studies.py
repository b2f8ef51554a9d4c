"""The shipped studies' spec files and reports (runtime/studies): each spec parses to its design, the
response measures of impedance-selection against closed forms, and short versions of the
friction-robustness and impedance-selection studies on a 2-worker local cluster."""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from runtime.studies import available, resolve
from runtime.studies.engine import local_client, run_study
from runtime.studies.impedance_selection import response_measures
from runtime.studies.spec import load_spec


@pytest.fixture(scope="module")
def client():
    c, cluster = local_client(2)
    yield c
    c.close()
    cluster.close()


def test_shipped_specs():
    assert available() == ["friction-robustness", "impedance-selection", "impedance-stability"]
    st = load_spec(resolve("impedance-stability"))
    assert st.parameters == ("xi", "omega_n") and len(st.points) == 1500 and st.fixed["T_s"] == 0.005
    fr = load_spec(resolve("friction-robustness"))
    assert fr.design == "random" and len(fr.points) == 100
    scales = [p["controller.friction_scale"] for p, _ in fr.points]
    assert 0 <= min(scales) < 0.1 and 1.9 < max(scales) <= 2
    assert len({seed for _, seed in fr.points}) == 100                    # each sample its own noise
    assert load_spec(resolve("friction-robustness")).points == fr.points    # seeded: the same design
    sel = load_spec(resolve("impedance-selection"))
    assert sel.parameters == ("task.segments.2.M.z", "task.segments.2.B.z") and len(sel.points) == 30


def test_response_measures_closed_forms():
    t = np.linspace(0, 10, 100_001)
    tau = 0.7                                          # first order: 5 % settling at tau ln 20
    m = response_measures(t, 20 * (1 - np.exp(-t / tau)), 20.0)
    assert m["response_time_s"] == pytest.approx(tau * math.log(20), abs=2e-4) and m["overshoot_pct"] == 0
    zeta, wn = 0.3, 4.0                                # second order: overshoot exp(-pi zeta / sqrt(1 - zeta^2))
    wd = wn * math.sqrt(1 - zeta ** 2)
    f = -15 * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t)))
    m = response_measures(t, f, -15.0)
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)), rel=1e-6)
    assert m["response_time_s"] < 10 and abs(f[t >= m["response_time_s"]] + 15).max() <= 0.75 + 1e-12
    assert response_measures(t, 20 * t / 20, 20.0)["response_time_s"] is None      # outside the band at the end


def test_short_friction_robustness(client, tmp_path):
    spec = load_spec(resolve("friction-robustness"))
    spec = dataclasses.replace(spec, points=spec.points[:4])
    s = run_study(spec, tmp_path, client=client, quiet=True)
    assert s["points"] == 4 and s["done"] + s["failed"] == 4
    for v in ("original", "modified"):
        stats = s["max_abs_force_error_n"][v]
        assert stats["n"] + s["faults"][v] == 4 and 0 <= stats["median"] <= stats["max"]
    assert s["plots"] == ["friction-robustness.png"] and (tmp_path / "friction-robustness.png").exists()
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    assert header[1:3] == ["controller.friction_scale", "sensor.noise_n"] and "modified_err_60n" in header


def test_short_impedance_selection(client, tmp_path):
    """On the kinematic plant the AHIC follows the impedance it is given: response time and overshoot
    as the ideal response's (runtime/ideal.py, solved exactly): within 2 % + a controller period (the
    settling time of an oscillating response jumps by a half period where a peak meets the band's
    edge) and 2 % of the desired force."""
    spec = load_spec(resolve("impedance-selection"))
    pick = [p for p in spec.points if p[0]["task.segments.2.M.z"] in (22.8, 400) and
            p[0]["task.segments.2.B.z"] in (955, 4000)]
    s = run_study(dataclasses.replace(spec, points=tuple(pick)), tmp_path, client=client, quiet=True)
    assert (s["points"], s["done"]) == (4, 4)
    recs = [json.loads(p.read_text()) for p in sorted((tmp_path / "points").glob("*.json"))]
    for r in recs:
        f = r["figures"]
        assert abs(f["response_time_s"] - f["ideal_response_time_s"]) <= 0.02 * f["ideal_response_time_s"] + 0.005, r
        assert abs(f["overshoot_pct"] - f["ideal_overshoot_pct"]) < 2.0, r
    light = next(r for r in recs if r["params"] == {"task.segments.2.M.z": 400, "task.segments.2.B.z": 955})
    heavy = next(r for r in recs if r["params"] == {"task.segments.2.M.z": 400, "task.segments.2.B.z": 4000})
    assert light["figures"]["overshoot_pct"] > 50 > heavy["figures"]["overshoot_pct"]     # b damps the loop
    assert s["best"] is not None and s["plots"] == ["impedance-selection.png"]
