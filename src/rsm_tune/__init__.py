"""rsm-tune: tune path planners (or any function) by response surface methodology.

The notebook API: :func:`fit` (one response-surface model), :func:`analyze_frame`
(every response of a table), :func:`optimize` (desirability), :func:`load_campaign`
and :func:`run_campaign` (the whole loop), :func:`run_study` (a comparison).  Every
type these return is exported here too, and the contracts of the plug-in points
(:class:`Target`, :class:`Sampler`, :class:`FiguresHook`, :class:`Executor`) with
:class:`RunStatus`.

The names load on first use (PEP 562), so that ``rsm-tune --help`` and the
commands that need no statistics do not pay for numpy, pandas and statsmodels.
"""
import sys
import types
from importlib import import_module

__version__ = "0.4.0"

_EXPORTS = {
    # the notebook API
    "analyze_frame": "analysis", "load_campaign": "campaign", "bbd": "design", "ccd": "design",
    "factorial": "design", "fit": "model", "run_campaign": "workflow", "run_study": "study",
    "load_study": "study", "confirm": "confirm", "run_tuners": "tuning", "fracfact": "design", "pb": "design",
    "alias_structure": "aliases", "steepest_path": "steepest", "evaluate_design": "evaluation",
    "evaluate_campaign": "evaluation", "parse_constraint": "region",
    # the types those functions take and return
    "Analysis": "analysis", "Campaign": "campaign", "Factor": "factors", "InputError": "errors",
    "Goal": "goals", "GoalKind": "goals", "ModelFit": "modelfit", "FitStatistics": "modelfit",
    "LackOfFit": "modelfit", "StationaryPoint": "stationary", "Prediction": "modelfit", "Predictor": "modelfit",
    "ModelSpec": "modelspec", "SpecStack": "modelspec", "AnalysisOptions": "analysisoptions",
    "AnalysisChanges": "analysisoptions",
    "Optimum": "optimum", "Solution": "optimum", "Confirmation": "confirm", "ResponseCheck": "confirm",
    "RunSummary": "workflow", "StepContext": "stepcontext", "Study": "study", "StudyRun": "study",
    "RunOutcome": "execution", "ExecutorSettings": "executors", "Store": "store", "TunersRun": "tuning",
    "Problem": "tuners", "Tuned": "tuners", "Evaluation": "tuners", "AliasStructure": "aliases",
    "Curvature": "modelfit", "SteepestPath": "steepest", "PathStep": "steepest",
    "DesignEvaluation": "evaluation", "Region": "region", "LinearConstraint": "region",
    "ValidationResult": "validationresult", "ComparisonResult": "comparison", "MetricVerdict": "comparison",
    "TunerResult": "tunerresult", "TunerVerdict": "tunerresult", "Verdict": "verdicts",
    "OptimumVerdict": "verdicts", "Schedule": "schedule", "ScheduledGains": "schedule",
    "PairedTest": "pairedtests", "PairedEffect": "pairedtests", "Tost": "pairedtests", "BoxCox": "transforms",
    "BoxCoxCurve": "transforms", "MethodEntry": "tunerresult", "MethodTest": "tunerresult",
    "StoredAnalysis": "storedanalysis", "StoredFit": "storedanalysis", "HeldoutTest": "validationresult",
    "FlightCheck": "flightlimits", "Held": "flightlimits", "Death": "store",
    # the contracts a plug-in implements
    "RunStatus": "contracts", "Target": "contracts", "Sampler": "contracts", "FiguresHook": "contracts",
    "Executor": "contracts",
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
