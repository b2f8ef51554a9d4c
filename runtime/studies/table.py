"""A study's results: the point files (DIR/points/NNNNNNN.json, one per finished point, written
atomically as each point completes), the table made from them (DIR/results.csv and
DIR/results.parquet: one row per point) and a generic plot of the figures against the parameters.

Columns, in order: `point` (the index in the design), the parameters (their names as the spec gives
them), the figures (the spec's collect: columns, then those a point or figures function returns, in
order of first appearance), `status` (done | fault | error | lost), `message`, `seed`, `wall_time_s`
(the point's own computing time), `worker` (host:pid). A figure that is a list or a mapping is
stored as its JSON text; a missing figure is empty (CSV) / null (Parquet).
"""
from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

from rdm.build import write_atomic

STATUSES = ("done", "fault", "error", "lost")
TAIL = ("status", "message", "seed", "wall_time_s", "worker")


def point_path(out: Path, index: int) -> Path:
    return out / "points" / f"{index:07d}.json"


def write_point(out: Path, record: dict) -> Path:
    text = json.dumps(record, default=_plain, allow_nan=True)
    return write_atomic(point_path(out, record["index"]), text + "\n")


def read_points(out: Path) -> dict:
    """{index: record} of the finished points in out/points/ (a file that does not parse, e.g. cut by
    a full disk, is ignored: that point runs again)."""
    found = {}
    for p in sorted((out / "points").glob("*.json")):
        try:
            rec = json.loads(p.read_text())
        except (OSError, ValueError):
            continue
        if isinstance(rec, dict) and isinstance(rec.get("index"), int):
            found[rec["index"]] = rec
    return found


def _plain(x):
    """JSON for numpy scalars and arrays in a point's figures."""
    if hasattr(x, "tolist"):
        return x.tolist()
    raise TypeError(f"not JSON-serialisable: {type(x).__name__}")


def _cell(v):
    if isinstance(v, (list, dict)):
        return json.dumps(v, default=_plain)
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def columns(parameters, collect, records) -> list:
    figs = list(collect)
    for r in records:
        for k in r.get("figures") or {}:
            if k not in figs:
                figs.append(k)
    return ["point", *parameters, *figs, *TAIL]


def rows(parameters, collect, records) -> tuple[list, list]:
    """(column names, rows as lists) of the records sorted by point."""
    cols = columns(parameters, collect, records)
    out = []
    for r in sorted(records, key=lambda r: r["index"]):
        fig = r.get("figures") or {}
        row = {"point": r["index"], **{p: r["params"].get(p) for p in parameters}, **fig,
               **{k: r.get(k) for k in TAIL}}
        out.append([_cell(row.get(c)) for c in cols])
    return cols, out


def _arrow_column(values):
    """A pyarrow array of one column: numbers as float64 (ints stay int64 when all are), bools, text."""
    import pyarrow as pa
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.array(values, pa.bool_())
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.array(values, pa.int64())
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.array([None if v is None else float(v) for v in values], pa.float64())
    return pa.array([None if v is None else v if isinstance(v, str) else json.dumps(v) for v in values], pa.string())


def write_tables(out: Path, cols: list, data: list) -> list:
    """results.csv and results.parquet (each written whole or not at all)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in data:
        w.writerow(["" if v is None else v for v in row])
    table = pa.table({c: _arrow_column([row[i] for row in data]) for i, c in enumerate(cols)})
    return [write_atomic(out / "results.csv", buf.getvalue()),
            write_atomic(out / "results.parquet", lambda f: pq.write_table(table, f))]


def generic_plot(out: Path, name: str, parameters, cols: list, data: list, title: str):
    """NAME.png: each numeric figure (up to six) against the first parameter, coloured by the second;
    None when there is nothing numeric to plot."""
    figs = [c for c in cols[1 + len(parameters):-len(TAIL)]
            if any(isinstance(r[cols.index(c)], (int, float)) and not isinstance(r[cols.index(c)], bool)
                   for r in data)][:6]
    xs = [r[1] for r in data]
    if not figs or not parameters or not all(isinstance(x, (int, float)) for x in xs):
        return None
    plt = pyplot()
    fig, axes = plt.subplots(len(figs), 1, figsize=(7, 2.4 * len(figs) + 0.6), squeeze=False)
    colour = [r[2] for r in data] if len(parameters) > 1 and all(isinstance(r[2], (int, float)) for r in data) else None
    for ax, f in zip(axes[:, 0], figs):
        j = cols.index(f)
        pts = [(x, r[j], colour[i] if colour else 0) for i, (x, r) in enumerate(zip(xs, data))
               if isinstance(r[j], (int, float)) and not isinstance(r[j], bool)]
        sc = ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=[p[2] for p in pts] if colour else None, s=14)
        ax.set_ylabel(f, fontsize=8)
        ax.grid(alpha=0.3)
        if colour:
            fig.colorbar(sc, ax=ax).set_label(parameters[1], fontsize=8)
    axes[-1, 0].set_xlabel(parameters[0])
    fig.suptitle(title, fontsize=9)
    return save_figure(fig, out / f"{name}.png")


def pyplot():
    """matplotlib.pyplot on the Agg back-end (no display)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path: Path) -> Path:
    """`fig` laid out and written to the PNG `path` (whole or not at all), then closed."""
    fig.tight_layout()
    write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110))
    pyplot().close(fig)
    return path
