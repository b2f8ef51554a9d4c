"""`rdm report`: the op count of every generated function beside the thesis' Table A-2, as Markdown."""
from __future__ import annotations

from pathlib import Path

from .generate import generate, read_manifest
from .loader import _default_out
from .model import load_model

# Table A-2 of the thesis (RDM on REDIESTRO): function -> (additions, multiplications) or total only.
TABLE_A2 = {
    "pose_jacobian_jdot": ("Forward Kinematics (pose + J + J̇q̇)", 322, 420),
    "inverse_dynamics": ("Inverse dynamics", None, None, 1150),
    "angle_axis_rates": ("Angle-axis derivative to ω, ω̇", 144, 206),
    "mass_matrix": ("Inertia matrix", 962, 1185),
    "bias_forces": ("Coriolis + gravity + external force", 505, 536),
    "rr_products": ("RR", None, None, 434),
    "gravity": ("Gravity vector", 148, 226),
    "coriolis": ("Coriolis", 495, 531),
}


def thesis_total(name):
    row = TABLE_A2.get(name)
    if row is None:
        return None
    return row[3] if len(row) == 4 else row[1] + row[2]


def thesis_text(name):
    """Table A-2 as printed: 'add + mul = total' or 'total (add+mul)'; None if not in the table."""
    row = TABLE_A2.get(name)
    if row is None:
        return None
    return f"{thesis_total(name)} ({row[1]} + {row[2]})" if len(row) == 3 else f"{row[3]}"


def table(manifest: dict) -> str:
    lines = ["| function | add | mul | total | sin/cos/sqrt | thesis RDM (Table A-2) | ratio |",
             "|---|---:|---:|---:|---|---|---:|"]
    for name, info in manifest["functions"].items():
        ops = info["ops"]
        calls = ", ".join(f"{k} {v}" for k, v in sorted(ops["calls"].items())) or "-"
        row = TABLE_A2.get(name)
        if row is None:
            th, ratio = "-", "-"
        else:
            tot = thesis_total(name)
            th = f"{row[1]} + {row[2]} = {tot}" if len(row) == 3 else f"{tot} (add+mul)"
            ratio = f"{ops['total'] / tot:.2f}"
        lines.append(f"| `{name}` | {ops['add']} | {ops['mul']} | {ops['total']} | {calls} | {th} | {ratio} |")
    return "\n".join(lines)


def report(robot="robots/rediestro.yaml", backend="casadi", out=None) -> str:
    model = load_model(robot)
    d = generate(model, backend=backend, out=Path(out) if out else _default_out(robot), quiet=True, source=robot)
    m = read_manifest(d)
    head = (f"## Operation counts: {model.name} ({model.dof} dof, {backend} back-end, key {m['build_key']})\n\n"
            "Counted on the emitted C (add = + - and negation, mul = * /). Ratio = rdm / thesis.\n")
    note = ("\n\nThesis RR (434) counts the products given J; `rr_products` here also computes J from q.")
    return head + "\n" + table(m) + (note if model.name == "rediestro" else "")
