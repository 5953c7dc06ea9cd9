"""Targets for the campaign benchmark."""
import math


def trivial(p):
    return {"y": p["x"]}


def cpu(p):
    """Spin the CPU for about ``ms`` milliseconds (a fixed amount of work, not a sleep)."""
    n = int(p.get("ms", 50) * 20_000)
    s = 0.0
    for i in range(n):
        s += math.sqrt(i)
    return {"y": s * 0.0 + p["x"]}


def free(p):
    """A target that costs nothing (the scale benchmark's)."""
    return {"out": p["a"]}
