"""rsm-tune: tune path planners (or any function) by response surface methodology.

The notebook API: :func:`fit` (one response-surface model), :func:`analyze_frame`
(every response of a table), :func:`optimize` (desirability), :func:`load_campaign`
and :func:`run_campaign` (the whole loop).

The names load on first use (PEP 562), so that ``rsm-tune --help`` and the
commands that need no statistics do not pay for numpy, pandas and statsmodels.
"""
import sys
import types
from importlib import import_module

__version__ = "0.2.0"

_EXPORTS = {
    "analyze_frame": "analysis", "load_campaign": "campaign", "Factor": "design", "bbd": "design",
    "ccd": "design", "factorial": "design", "InputError": "errors", "ModelFit": "model", "fit": "model",
    "Goal": "optimize", "Optimum": "optimize", "run_campaign": "workflow",
}

__all__ = sorted([*_EXPORTS, "optimize"])


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rsm_tune' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)


class _Package(types.ModuleType):
    """Keeps ``rsm_tune.optimize`` the function although a submodule of that name exists.

    Importing ``rsm_tune.optimize`` (the module) sets the package attribute; the
    setter keeps the module aside, as the eager ``from .optimize import optimize``
    of earlier versions did by rebinding the name.
    """

    @property
    def optimize(self):
        return import_module(".optimize", __name__).optimize

    @optimize.setter
    def optimize(self, module):
        self.__dict__["_optimize_module"] = module


sys.modules[__name__].__class__ = _Package
