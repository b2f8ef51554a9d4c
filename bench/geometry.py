"""How much of each op count is REDIESTRO's general geometry: the same generator on the same arm
with every twist rounded to the nearest multiple of 90 deg (the geometry of the SYMORO+ examples the
issue quotes), everything else (lengths, offsets, full inertia tensors, tool) unchanged.

A right-angle twist makes Rx(alpha) a signed permutation, so each of the twist rotations the
recursions apply (five vectors per joint in Newton-Euler, a symmetric tensor and a first moment per
CRBA step, two matrix columns per frame) costs nothing. Counts only: this arm is not built or timed."""
from __future__ import annotations

import copy

import yaml

from rdm.derive.chain import chain
from rdm.derive.functions import BY_NAME, derive
from rdm.model import parse
from rdm.symbolic import get_backend


def right_angle_variant(path):
    """The robot of `path` with every alpha rounded to a multiple of 90 deg (units of the file)."""
    with open(path) as f:
        data = yaml.safe_load(f)
    data = copy.deepcopy(data)
    quarter = 90.0 if data.get("units", {}).get("angle", "rad") == "deg" else 1.5707963267948966
    for link in data["links"]:
        link["dh"]["alpha"] = round(float(link["dh"]["alpha"]) / quarter) * quarter
    data["name"] = f"{data['name']}_right_angles"
    return parse(data, source=f"{path} (twists rounded to 90 deg)")


def counts(path, functions) -> dict:
    """{function: {'add', 'mul', 'total'}} of the right-angle variant (CasADi back-end, default level)."""
    model = right_angle_variant(path)
    ch = chain(model)
    out = {"twists_deg": [round(l.alpha * 57.29577951308232, 6) for l in model.links]}
    for f in functions:
        c = derive(BY_NAME[f], ch, get_backend("casadi")).count()
        out[f] = {"add": c["add"], "mul": c["mul"], "total": c["add"] + c["mul"]}
    return out
