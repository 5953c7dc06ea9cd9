"""rsm-tune: tune path planners (or any function) by response surface methodology.

The notebook API: :func:`fit` (one response-surface model), :func:`analyze_frame`
(every response of a table), :func:`optimize` (desirability), :func:`load_campaign`
and :func:`run_campaign` (the whole loop).
"""
from .analysis import analyze_frame
from .campaign import load_campaign
from .design import Factor, bbd, ccd, factorial
from .errors import InputError
from .model import ModelFit, fit
from .optimize import Goal, Optimum, optimize
from .workflow import run_campaign

__all__ = ["Factor", "Goal", "InputError", "ModelFit", "Optimum", "analyze_frame", "bbd", "ccd", "factorial", "fit",
           "load_campaign", "optimize", "run_campaign"]
