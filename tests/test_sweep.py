"""The sweep engine (runtime/studies, `rdm sweep`) on a local Dask cluster of 2 worker processes:
the results table's schema, resume without recomputing, a faulting point recorded while the study
finishes, a worker killed mid-sweep, a scenario study with a real fault, one-line spec errors.

`probe` is the point function of these studies (the workers import it from this module): it writes
one file per execution into its `log_dir`, so a test counts how often each point ran."""
from __future__ import annotations

import dataclasses
import json
import os
import signal
import time
from pathlib import Path

import pytest

from rdm import yamlsafe
from rdm.cli import main
from rdm.errors import RdmInputError
from runtime.studies.engine import local_client, run_study
from runtime.studies.spec import parse_spec

HERE = Path(__file__).parent


def probe(params: dict, seed) -> dict:
    """y = a * b; raises for a == 13; sleeps `sleep_s`; logs each execution in log_dir."""
    log = Path(params["log_dir"])
    (log / f"{params['a']}-{params['b']}-{os.getpid()}-{time.monotonic_ns()}").touch()
    time.sleep(params.get("sleep_s", 0.0))
    if params["a"] == 13:
        raise ValueError("thirteen")
    return {"y": params["a"] * params["b"], "ok": params["a"] < 3, "label": f"a{params['a']}",
            "vec": [params["a"], params["b"]]}


def run_count(results, robot, summary) -> dict:
    """A figures function: the runs simulated, and the robot's joints."""
    return {"runs": len(results), "dof": robot.dof}


def spec_of(text: str, base: Path = HERE):
    return parse_spec(yamlsafe.parse(text, "spec.yaml"), base)


def probe_spec(log_dir, a="[1, 2, 3, 4]", b="[10, 20]", sleep=0.0, extra=""):
    return spec_of(f"""
study: probe
point: test_sweep:probe
set: {{log_dir: {str(log_dir)!r}, sleep_s: {sleep}}}
grid: {{a: {a}, b: {b}}}
{extra}""")


def executions(log_dir) -> list:
    """(a, b) of every execution, in the order they started."""
    names = sorted(Path(log_dir).iterdir(), key=lambda p: int(p.name.split("-")[3]))
    return [tuple(int(x) for x in p.name.split("-")[:2]) for p in names]


@pytest.fixture(scope="module")
def client():
    """A client of a local cluster of 2 worker processes, one per test module (test_sweep_studies too)."""
    c, cluster = local_client(2)
    yield c
    c.close()
    cluster.close()


def test_results_table_schema(client, tmp_path):
    import pyarrow.parquet as pq
    log = tmp_path / "log"
    log.mkdir()
    summary = run_study(probe_spec(log), tmp_path / "out", client=client, quiet=True)
    out = tmp_path / "out"
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    assert header == ["point", "a", "b", "y", "ok", "label", "vec", "status", "message", "seed", "wall_time_s",
                      "worker"]
    t = pq.read_table(out / "results.parquet")
    assert t.column_names == header
    types = {f.name: str(f.type) for f in t.schema}
    assert types["point"] == "int64" and types["y"] == "int64" and types["ok"] == "bool"
    assert types["status"] == "string" and types["wall_time_s"] == "double" and types["vec"] == "string"
    rows = t.to_pylist()
    assert [r["point"] for r in rows] == list(range(8))
    assert all(r["y"] == r["a"] * r["b"] and r["status"] == "done" and r["message"] is None for r in rows)
    assert json.loads(rows[3]["vec"]) == [rows[3]["a"], rows[3]["b"]]
    s = json.loads((out / "summary.json").read_text())
    assert (s["points"], s["done"], s["failed"]) == (8, 8, 0) == (summary["points"], summary["done"], summary["failed"])
    assert s["plots"] == ["probe.png"] and (out / "probe.png").stat().st_size > 0
    assert len(list((out / "points").glob("*.json"))) == 8


def test_faulting_point_recorded(client, tmp_path):
    log = tmp_path / "log"
    log.mkdir()
    s = run_study(probe_spec(log, a="[1, 13, 2]", b="[1]"), tmp_path / "out", client=client, quiet=True)
    assert (s["points"], s["done"], s["failed"]) == (3, 2, 1)
    rec = json.loads((tmp_path / "out" / "points" / "0000001.json").read_text())
    assert rec["status"] == "error" and rec["message"].startswith("ValueError: thirteen")
    assert sorted(executions(log)) == [(1, 1), (2, 1), (13, 1)]


def test_resume_does_not_recompute(client, tmp_path):
    log = tmp_path / "log"
    log.mkdir()
    spec = probe_spec(log, a="[1, 2, 3, 4, 5, 6]", b="[1, 2]", sleep=0.05)
    out = tmp_path / "out"

    def interrupt(rec, client):
        if len(list((out / "points").glob("*.json"))) >= 4:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        run_study(spec, out, client=client, quiet=True, on_record=interrupt)
    time.sleep(0.5)                                  # the tasks in flight finish or are released
    first = {json.loads(p.read_text())["index"] for p in (out / "points").glob("*.json")}
    assert 4 <= len(first) < 12
    with pytest.raises(RdmInputError, match="--resume"):          # never overwritten silently
        run_study(spec, out, client=client, quiet=True)
    before = len(executions(log))
    s = run_study(spec, out, client=client, quiet=True, resume=True)
    assert (s["points"], s["done"]) == (12, 12)
    rerun = executions(log)[before:]
    assert len(rerun) == 12 - len(first)                           # exactly the missing points ran
    grid = [(a, b) for a in range(1, 7) for b in (1, 2)]
    assert not {grid[i] for i in first} & set(rerun)
    s2 = run_study(spec, out, client=client, quiet=True, resume=True)              # nothing left: no run
    assert s2["done"] == 12 and len(executions(log)) == before + len(rerun)
    other = probe_spec(log, a="[1, 2]", b="[1]")                                   # another design
    with pytest.raises(RdmInputError, match="another study"):
        run_study(other, out, client=client, quiet=True, resume=True)


def test_killed_worker_points_completed(client, tmp_path):
    log = tmp_path / "log"
    log.mkdir()
    spec = probe_spec(log, a="[1, 2, 3, 4, 5, 6, 7, 8]", b="[1, 2]", sleep=0.4)
    killed = []

    def kill_one(rec, client):
        if not killed:
            pids = client.run(os.getpid)
            victim = next(p for a, p in pids.items() if p != int(rec["worker"].split(":")[1]))
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)
    s = run_study(spec, tmp_path / "out", client=client, quiet=True, on_record=kill_one)
    assert killed and (s["points"], s["done"], s["failed"]) == (16, 16, 0)
    ran = executions(log)
    assert set(ran) == {(a, b) for a in range(1, 9) for b in (1, 2)}
    assert len(ran) > 16 or any(p.name.split("-")[2] == str(killed[0]) for p in log.iterdir())
    client.wait_for_workers(2, timeout=30)           # the nanny restarted it


SCENARIO_SPEC = """
study: short
scenario: impedance-step
set: {duration_s: 1.0}
grid:
  sensor.nan_at_s: [50, 0.6]
  task.segments.1.M.z: [257, 300]
collect:
  error: runs.default.segments.1.max_position_error_m
  fault: runs.default.fault
figures: test_sweep:run_count
"""


def test_scenario_study_with_a_fault(client, tmp_path):
    s = run_study(spec_of(SCENARIO_SPEC), tmp_path / "out", client=client, quiet=True)
    assert (s["points"], s["done"], s["failed"]) == (4, 2, 2)
    recs = [json.loads(p.read_text()) for p in sorted((tmp_path / "out" / "points").glob("*.json"))]
    assert [r["status"] for r in recs] == ["done", "done", "fault", "fault"]
    assert all("t = 0.6" in r["message"] for r in recs[2:])
    assert all(r["robot_loads"] == 1 for r in recs)                  # the robot loaded once per worker
    assert recs[0]["figures"]["error"] != recs[1]["figures"]["error"]    # M_z reached the loop
    assert all(r["figures"]["runs"] == 1 and r["figures"]["dof"] == 7 for r in recs)   # the figures function


@pytest.mark.parametrize("text, field", [
    ("study: x\npoint: test_sweep:probe\ngrid: {a: [1]}\n"
     "random: {samples: 2, seed: 1, parameters: {a: {uniform: [0, 1]}}}", "grid"),
    ("study: x\nscenario: table5-3\ngrid: {controller.kp: [1]}", "collect"),
    ("study: x\nscenario: nope\ngrid: {a: [1]}\ncollect: {f: runs.x}", "scenario"),
    ("study: x\npoint: test_sweep:probe\nrandom: {samples: 2, seed: 1, parameters: {a: {gauss: [0, 1]}}}",
     "random.parameters.a"),
    ("study: x\npoint: test_sweep:probe\ngrid: {a: {start: 0, stop: 1, num: 1}}", "grid.a"),
    ("study: x\npoint: test_sweep:probe\ngrid: {a..b: [1]}", "grid.a..b"),
    ("study: x\npoint: nope\ngrid: {a: [1]}", "point"),
    ("study: x\nscenario: table5-3\ngrid: {a: [1]}\nfigures: impedance-stability", "figures"),
    ("study: x\npoint: test_sweep:probe\ngrid: {a: [1]}\nwhat: 1", "what"),
])
def test_spec_errors_name_the_field(text, field):
    with pytest.raises(RdmInputError) as e:
        spec_of(text)
    assert e.value.field.split(": ")[-1] == field and "\n" not in str(e.value)


@pytest.mark.parametrize("body, field", [
    ("grid: {controller.kpp: [1]}\ncollect: {f: runs.modified.fault}", "controller.kpp"),
    ("grid: {task.segments.9.M.z: [1]}\ncollect: {f: runs.modified.fault}", "task.segments.9.M.z"),
    ("grid: {controller.kp: [1]}\ncollect: {f: runs.nope.fault}", "collect.f"),
])
def test_cli_bad_parameter_is_one_line(tmp_path, capsys, body, field):
    spec = tmp_path / "s.yaml"
    spec.write_text(f"study: x\nscenario: table5-3\n{body}\n")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("rdm: ") and field in err, err
    assert not (tmp_path / "out" / "results.csv").exists()


def test_task_file_round_trip():
    """A task file read into the YAML form the paths edit parses back to the same segments."""
    from runtime import task as task_mod
    from runtime.studies.points import task_document
    src = Path(__file__).parent.parent / "runtime" / "scenarios" / "table5-3.pptf"
    t = task_mod.load_task(src)
    doc = yamlsafe.Document({"task": task_document(t)}, {}, "x")
    again = task_mod.parse_yaml_task(doc, ("task",))
    strip = [{k: v for k, v in vars(s).items() if k != "line"} for s in t.segments]
    assert strip == [{k: v for k, v in vars(s).items() if k != "line"} for s in again.segments]


def _free_port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_killed_scheduler_then_resume(client, tmp_path):
    """A sweep on an external cluster (--scheduler) whose scheduler is killed stops with a fault that
    says --resume; resuming on another cluster runs only the points without a record."""
    import subprocess
    import sys
    from rdm.errors import RdmFault
    log = tmp_path / "log"
    log.mkdir()
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])}
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env}
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--no-dashboard"], **quiet)
    workers = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", f"tcp://127.0.0.1:{port}",
                                "--nworkers", "2", "--nthreads", "1", "--no-dashboard"], **quiet)
    try:
        spec = probe_spec(log, a="[1, 2, 3, 4, 5, 6, 7, 8]", b="[1, 2]", sleep=0.3)
        out = tmp_path / "out"

        def kill_scheduler(rec, client):
            if len(list((out / "points").glob("*.json"))) == 3:
                sched.send_signal(signal.SIGKILL)
        with pytest.raises(RdmFault, match="--resume"):
            run_study(spec, out, scheduler=f"tcp://127.0.0.1:{port}", quiet=True, on_record=kill_scheduler)
    finally:
        for p in (workers, sched):
            p.kill()
            p.wait()
    kept = {json.loads(p.read_text())["index"] for p in (out / "points").glob("*.json")}
    assert len(kept) == 3
    before = len(executions(log))
    s = run_study(spec, out, client=client, quiet=True, resume=True)
    assert (s["done"], s["ran"]) == (16, 13) and len(executions(log)) - before == 13


def test_cli_runs_a_study_on_its_own_local_cluster(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text("study: tiny\npoint: impedance-stability\nset: {duration_s: 5}\n"
                    "grid: {xi: [0.5, 1.0], omega_n: [20, 70, 120]}\nreport: impedance-stability\n")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    err = capsys.readouterr()
    assert "6 of 6 points done, 0 failed" in err.out and "2 workers" in err.out
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    # xi = 0.5: 70 rad/s inside both (71.1 exact, 76.4 Pade); xi = 1: 70 between (64.7 < 70 < 76.4)
    assert s["agreement"] == pytest.approx(5 / 6) and s["agreement_exact_delay"] == 1.0
    header = (tmp_path / "out" / "results.csv").read_text().splitlines()[0].split(",")
    assert header[:5] == ["point", "xi", "omega_n", "stable_simulated", "stable_analytic"]
    assert (tmp_path / "out" / "tiny.png").stat().st_size > 10_000
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2", "--resume"]) == 0
    assert "6 of 6 points done" in capsys.readouterr().out


def test_progress_a_line_a_second_off_a_terminal():
    import io
    from runtime.studies.engine import Progress
    s = io.StringIO()
    p = Progress(50, 10, s)                            # 10 points recorded before (a resumed study)
    p.done = 10
    for k in range(39):
        p.update("done" if k % 4 else "error")
    assert s.getvalue() == ""                          # within the first second: no line
    p.last -= 1.0
    p.update("done")                                   # a second later: one line
    p.update("", force=True)                           # the end: always
    assert s.getvalue().splitlines() == ["rdm: sweep: 50/50 points, done 40, failed 10, ETA 0 s"] * 2


def test_point_whose_worker_dies_past_the_retries_is_lost_then_resumed(client, tmp_path, monkeypatch):
    """With no reschedulings allowed, the point running on a killed worker is recorded `lost` (and
    any point already queued on it; the study finishes); --resume runs them again."""
    import runtime.studies.engine as engine
    monkeypatch.setattr(engine, "RETRIES", 0)
    log = tmp_path / "log"
    log.mkdir()
    spec = probe_spec(log, a="[1, 2, 3, 4, 5, 6]", b="[1]", sleep=0.3)
    spec = dataclasses.replace(spec, points=tuple(({**p, "sleep_s": 1.5} if p["a"] == 1 else p, s)
                                                  for p, s in spec.points))
    killed = []

    def kill_the_slow_one(rec, client):
        slow = [p for p in log.iterdir() if p.name.startswith("1-1-")]
        if slow and not killed:
            killed.append(int(slow[0].name.split("-")[2]))
            os.kill(killed[0], signal.SIGKILL)
    c0, cluster = engine.local_client(2)
    try:
        s = run_study(spec, tmp_path / "out", client=c0, quiet=True, on_record=kill_the_slow_one)
    finally:
        c0.close()
        cluster.close()
    lost = s["statuses"]["lost"]                      # the point it ran, and any already queued on it
    assert killed and s["points"] == 6 and lost >= 1 and s["done"] + lost == 6
    rec = json.loads((tmp_path / "out" / "points" / "0000000.json").read_text())
    assert rec["status"] == "lost" and "--resume" in rec["message"]
    monkeypatch.setattr(engine, "RETRIES", 3)
    s = run_study(spec, tmp_path / "out", client=client, quiet=True, resume=True)
    assert (s["done"], s["ran"]) == (6, lost)
