"""3D workshop path planning: A*, APF and APFA* (Machines 2025, 13(10), 967).

This package knows workshops and paths and nothing of experiments; it never
imports ``rsm_tune``.
"""
from .core import METHOD_LABELS, METHODS, PlanResult, method_params, plan
from .errors import PlanInputError
from .params import DEFAULTS, PARAMS, Params, load_method, load_params, lookup_schedule, resolve_params, schedule_lookup
from .voxelgrid import grid
from .workshop import Workshop, load_workshop, parse_workshop

__all__ = ["METHODS", "METHOD_LABELS", "PlanResult", "method_params", "plan", "PlanInputError", "DEFAULTS",
           "PARAMS", "Params", "load_method", "load_params", "lookup_schedule", "resolve_params", "schedule_lookup",
           "Workshop", "grid", "load_workshop", "parse_workshop"]
