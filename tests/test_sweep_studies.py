"""The shipped studies' spec files and reports (runtime/studies): each spec parses to its design; short
versions of the friction-robustness and impedance-selection studies on a 2-worker local cluster; a
parameter that the variants override."""
from __future__ import annotations

import dataclasses
import json
import pytest

from runtime.studies import available, resolve
from runtime.studies.engine import run_study
from runtime.studies.spec import load_spec
from test_sweep import client  # noqa: F401  (the 2-worker local cluster, one per module)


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
    assert sel.parameters == ("task.segments.2.M.z,task.segments.3.M.z", "task.segments.2.B.z,task.segments.3.B.z")
    assert len(sel.points) == 25 and sel.variants == ("m1600-b8000",)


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
    """The study's m/b, set on both force segments of the m1600-b8000 task, reproduce the scenario's
    own m400-b4000 variant (its task file differs only there) to the last bit; m 1600 / b 8000 is the
    slower design (H6-2 against H6-3)."""
    from runtime.studies.engine import jobs
    from runtime.studies.points import simulate_scenario
    spec = load_spec(resolve("impedance-selection"))
    m, b = spec.parameters
    pick = tuple(p for p in spec.points if (p[0][m], p[0][b]) in ((400, 4000), (1600, 8000)))
    s = run_study(dataclasses.replace(spec, points=pick), tmp_path, client=client, quiet=True)
    assert (s["points"], s["done"]) == (2, 2) and s["plots"] == ["impedance-selection.png"]
    recs = {(r["params"][m], r["params"][b]): r["figures"]
            for r in (json.loads(p.read_text()) for p in (tmp_path / "points").glob("*.json"))}
    own = jobs(dataclasses.replace(spec, variants=("m400-b4000",), points=(({}, None),)))[0]
    direct = simulate_scenario(own)[0]["runs"]["m400-b4000"]
    for k in ("response_time_s", "overshoot_n", "static_error_n", "sliding_max_force_error_n"):
        assert recs[(400, 4000)][k] == direct[k], k
    assert recs[(1600, 8000)]["response_time_s"] > 1.5 * recs[(400, 4000)]["response_time_s"]


def test_a_parameter_every_variant_overrides_is_an_error(client, tmp_path):
    from rdm import yamlsafe
    from rdm.errors import RdmInputError
    from runtime.studies.spec import parse_spec
    text = """
study: x
scenario: ch6-force-tracking
variants: [m400-b4000]
grid: {{{path}: [300]}}
collect: {{r: runs.m400-b4000.response_time_s}}
"""
    with pytest.raises(RdmInputError, match="use variants.m400-b4000.task.segments.2.M.z"):
        run_study(parse_spec(yamlsafe.parse(text.format(path="task.segments.2.M.z"), "s.yaml"), tmp_path),
                  tmp_path / "a", client=client, quiet=True)
    spec = parse_spec(yamlsafe.parse(text.format(path="variants.m400-b4000.task.segments.2.M.z"), "s.yaml"), tmp_path)
    from runtime.studies.points import scenario_document
    from runtime.studies.engine import jobs
    doc = scenario_document(jobs(spec)[0])[0]
    seg = doc.data["variants"]["m400-b4000"]["task"]["segments"][1]
    assert seg["M"][2] == 300 and seg["B"][2] == 4000 and isinstance(doc.data["task"], str)
