"""rdm: Robot Dynamic Modeling -- robot YAML to optimised, compiled C kernels."""
__version__ = "0.1.0"


def load(path, backend: str = "casadi", out=None, quiet: bool = True):
    """Generate (if needed), build and import the kernels of a robot; see `rdm.loader.Robot`."""
    from .loader import load as _load
    return _load(path, backend=backend, out=out, quiet=quiet)
