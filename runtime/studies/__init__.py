"""Parameter studies on Dask: `rdm sweep SPEC.yaml|NAME --out DIR [--scheduler ADDRESS] [--workers N]
[--resume]` (issue 12). One module per concern: spec (the spec file and its design: grid or seeded
Monte Carlo), points (one point as a worker runs it), engine (dask.distributed, persistence, resume,
progress), table (the point files, results.csv / results.parquet, the generic plot), and one module
per shipped study, each with its spec file here (NAME.yaml):

- impedance-stability: the sampled 1-D impedance loop of (6.3.7) over an (omega_n, xi) grid at
  T_s = 5 ms, simulated, against the complete Routh region of (6.3.8) (Fig. 6.2, THESIS-SPEC D.1);
- friction-robustness: Monte Carlo over the friction-model error and the sensor noise on the
  Table 5-3 task, modified against original AHIC (the force-error distribution);
- impedance-selection: the Chapter 6 test case (ch6-force-tracking, Fig. 6.4) over the force axis'
  m/b choices (response time, overshoot, sliding error).
"""
from __future__ import annotations

from pathlib import Path

from ..files import resolve_shipped, shipped

HERE = Path(__file__).parent
# a shipped study's name -> its module (point / figures / report functions)
HOOKS = {"impedance-stability": "runtime.studies.impedance_stability",
         "friction-robustness": "runtime.studies.friction_robustness",
         "impedance-selection": "runtime.studies.impedance_selection"}


def available() -> list:
    return shipped(HERE)


def resolve(name: str) -> Path:
    """A shipped study's spec file, or the path of a spec file."""
    return resolve_shipped(HERE, name, "spec", "study")
