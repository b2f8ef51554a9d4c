"""rdm: Robot Dynamic Modeling -- robot YAML to optimised, compiled C kernels."""
__version__ = "0.1.0"


def load(path, backend: str = "casadi", out=None, quiet: bool = True, level: int = 3):
    """Generate (if needed), build and import the kernels of a robot; see `rdm.loader.Robot`.
    `level` is the optimisation level (rdm.derive.chain.LEVELS; 3 = all)."""
    from .loader import load as _load
    return _load(path, backend=backend, out=out, quiet=quiet, level=level)
