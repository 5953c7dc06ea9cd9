"""Toy targets for campaign tests (copied beside the test campaigns)."""
import json
import math
import os
import sys
import time


def quad(p):
    x, y = p["x"], p["y"]
    return {"out": 10 - (x - 0.5) ** 2 - 2 * (y + 0.25) ** 2 + 0.5 * x * y + p.get("shift", 0.0), "other": x + y,
            "other_time": 0.0}


def flaky(p):
    if p["x"] > 0.5:
        raise RuntimeError("boom at high x")
    if p["y"] < -0.5:
        return {"out": float("nan")}
    if p["y"] > 0.5:
        return {"other": 1.0}
    return {"out": 1.0}


def sleepy(p):
    if p["x"] > 0.5:
        time.sleep(5)
    return {"out": p["x"]}


def logged(p):
    time.sleep(p.get("sleep", 0.05))
    with open(p["log"], "a") as fh:
        fh.write(json.dumps([p["x"], p["y"], p["z"]]) + "\n")
    return {"out": p["x"] + 2 * p["y"] + 3 * p["z"]}


def killer(p):
    if p["x"] > 0.5 and p["y"] > 0.5:
        os._exit(3)
    return {"out": p["x"] - p["y"]}


def aborts(p):
    """quad, but the process aborts (SIGABRT, as a crashing C extension would) at x > 0.5 and y > 0.5."""
    if p["x"] > 0.5 and p["y"] > 0.5:
        os.abort()
    return quad(p)


def prints(p):
    """quad, printing to stdout and stderr (through Python's text streams and the byte buffer below one)."""
    print(f"planning at x = {p['x']:.3f}")
    sys.stderr.write("warning: a noisy target\n")
    sys.stdout.buffer.write(b"raw bytes\n")
    return quad(p)


def prints_then_fails(p):
    """prints, failing at x > 0.5 and y > 0.5 after a long last word on stderr."""
    out = prints(p)
    if p["x"] > 0.5 and p["y"] > 0.5:
        print("giving up now: " + "z" * 5000, file=sys.stderr)
        raise RuntimeError("no path")
    return out


def once_then_ok(p):
    marker = p["marker_file"] + f".{p['x']}.{p['y']}"
    if not os.path.exists(marker):
        open(marker, "w").close()
        raise RuntimeError("first attempt fails")
    return {"out": 1.0}


def busy(p):
    t = time.perf_counter()
    s = 0.0
    while time.perf_counter() - t < p.get("ms", 50) / 1000:
        s += math.sqrt(s + 1.0)
    return {"out": s * 0 + p.get("x", 0.0)}


def trivial(p):
    return {"out": p.get("x", 0.0)}


not_callable = 5


ARM_LEVEL = {"fast": 1.0, "slow": 3.0, "mid": 2.0}


def arm_metric(p):
    """Deterministic per arm and scenario: the study's zero-variance case."""
    return {"m": ARM_LEVEL[p["kind"]] + p.get("offset", 0.0), "const": 5.0}


def exits(p):
    if p["x"] > 0.5:
        raise SystemExit(4)
    return {"out": p["x"]}


def counted(p):
    """Sleeps, then appends its x, y to the file ``p['log']`` (to count executions)."""
    time.sleep(p.get("sleep", 0.3))
    with open(p["log"], "a") as fh:
        fh.write(f"{p['x']},{p['y']}\n")
    return {"out": p["x"] + p["y"]}


def from_file(p):
    with open(p["data_file"]) as fh:
        shift = float(fh.read())
    return {"out": p["x"] + 2 * p["y"] + shift}


def many_keys(p):
    out = {f"extra_{i}": float(i) for i in range(200_000)}
    out["out"] = p["x"] - p["y"]
    return out


def quad_defaults(p):
    """quad with defaults for its factors (x -0.5, y 0.5); a flight with shift above 5 finds no path."""
    if p.get("shift", 0.0) > 5:
        raise RuntimeError("planner status no_path")
    x, y = p.get("x", -0.5), p.get("y", 0.5)
    return {"out": 10 - (x - 0.5) ** 2 - 2 * (y + 0.25) ** 2 + 0.5 * x * y + p.get("shift", 0.0), "other": x + y}


def shift_sampler(fixed, count, seed):
    """Random scenarios for quad_defaults: a shift each; logs its calls beside this file."""
    import random
    with open(os.path.join(os.path.dirname(__file__), "sampler_calls.log"), "a") as fh:
        fh.write(f"{count} {seed}\n")
    rng = random.Random(seed)
    return [{"name": f"s{i}", "shift": round(rng.uniform(-1, 1), 3)} for i in range(count)]


def quad_logged(p):
    """quad_defaults that appends one line per call to ``p["log"]`` and sleeps ``p["sleep"]`` first."""
    time.sleep(p.get("sleep", 0.0))
    with open(p["log"], "a") as fh:
        fh.write(json.dumps({k: p.get(k) for k in ("x", "y", "shift")}) + "\n")
    return quad_defaults({k: v for k, v in p.items() if k not in ("log", "sleep")})


def hill(p):
    """A hill in four factors whose top, y = 100 at (3, 2, 0, 0), lies outside the box [-1, 1]^4."""
    x1, x2, x3, x4 = p["x1"], p["x2"], p.get("x3", 0.0), p.get("x4", 0.0)
    return {"y": 100 - (x1 - 3) ** 2 - 0.5 * (x2 - 2) ** 2 - 0.25 * x3 ** 2 - x4 ** 2}


def hill_logged(p):
    """hill, appending one line per call to calls.log beside this file."""
    with open(os.path.join(os.path.dirname(__file__), "calls.log"), "a") as fh:
        fh.write(json.dumps({k: p.get(k) for k in ("x1", "x2")}) + "\n")
    return hill(p)


def undefined_other(p):
    """quad's out, and ``other`` undefined (None) where x > 0.5."""
    out = quad(p)
    return {**out, "other": None if p["x"] > 0.5 else out["other"]}


def interrupts(p):
    """Raises KeyboardInterrupt itself (no signal) where x > 0.5, as a target's own code might."""
    if p["x"] > 0.5:
        raise KeyboardInterrupt
    return {"out": p["x"]}


def sigint_self(p):
    """Sends its own process a real SIGINT where x > 0.5: a Ctrl-C that arrives while the target runs."""
    import signal
    if p["x"] > 0.5:
        os.kill(os.getpid(), signal.SIGINT)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:  # the handler raises here, at once
            time.sleep(0.01)
    return {"out": p["x"]}


def quad_checked(p):
    """quad_defaults with a ``validate`` hook that knows one more parameter, ``tilt`` (ignored)."""
    return quad_defaults({k: v for k, v in p.items() if k != "tilt"})


def _quad_checked_validate(p):
    unknown = set(p) - {"x", "y", "shift", "tilt", "seed"}
    if unknown:
        raise ValueError(f"unknown parameter(s): {', '.join(sorted(unknown))}")


quad_checked.validate = _quad_checked_validate


def quad_seeded(p):
    """quad_defaults as a random target (issue 24): it needs ``p["seed"]`` (KeyError without one) and
    declares ``seeded``; ``drawn`` is the first ``random.Random(seed).random()``, so that a test can tell
    which seed a run received, and ``out`` moves by at most 1e-3 with it."""
    import random
    drawn = random.Random(p["seed"]).random()
    out = quad_defaults({k: v for k, v in p.items() if k != "seed"})
    return {**out, "out": out["out"] + 1e-3 * (drawn - 0.5), "drawn": drawn}


quad_seeded.seeded = lambda p: True


def always_raises(p):
    """Fails every run (issue 24): a noisy function that never returns."""
    raise RuntimeError(f"toy failure at x = {p.get('x')}")


def raises_at_defaults(p):
    """quad_defaults, except that a run without ``x`` (the target's defaults) raises (issue 24)."""
    if "x" not in p:
        raise RuntimeError("no default for x")
    return quad_defaults(p)


def quad_seconds(p):
    """quad_defaults's out as a runtime in seconds, ``t = out / 1000`` (5 to 10 ms): the reports show it in ms."""
    return {"t": quad_defaults(p)["out"] / 1000}


def wide(p):
    """Six responses, each quad tilted its own way: a report with many figures to draw (issue 24's Ctrl-C)."""
    out = quad(p)["out"]
    return {f"r{i}": out + i * p["x"] - (i % 3) * p["y"] ** 2 for i in range(6)}


def hang_or_die(p):
    """Sleeps a little and logs; at (high x, high y) kills its worker, at (low x, low y) hangs for 9 s."""
    time.sleep(p.get("sleep", 0.25))
    if p["x"] > 0.5 and p["y"] > 0.5:
        os._exit(3)
    if p["x"] < -0.5 and p["y"] < -0.5:
        time.sleep(9)
    with open(p["log"], "a") as fh:
        fh.write(f"{p['x']},{p['y']}\n")
    return {"out": p["x"] + 2 * p["y"]}


def flights(p):
    """A toy 'planner' on flights of different lengths (``length``) and difficulty (``z``) with a known mean and
    spread of its path-length ratio to the reference (``method: ref``, which flies exactly ``length``):
    ratio = 1 + m(x, y) + z v(x), m = 0.1 + 0.2 (x - 0.5)^2 + 0.1 y^2, v = 0.2 - 0.1 x."""
    length, z = float(p["length"]), float(p.get("z", 0.0))
    if p.get("method") == "ref":
        return {"path_length": length, "clearance": 1.0}
    x, y = float(p.get("x", 0.0)), float(p.get("y", 0.0))
    m, v = 0.1 + 0.2 * (x - 0.5) ** 2 + 0.1 * y ** 2, 0.2 - 0.1 * x
    return {"path_length": length * (1 + m + z * v), "clearance": 1.0 + 0.1 * x}


LEVEL_OFFSET = {"a": 0.0, "b": 3.0, "c": 1.0}
LEVEL_SLOPE = {"a": 0.0, "b": 0.5, "c": 0.0}


def levels(p):
    """A surface per level of the categorical factor ``lv``: best at level b, x = 0.55, y = -0.2 (3.2125)."""
    x, y, lv = p["x"], p["y"], p["lv"]
    return {"out": LEVEL_OFFSET[lv] - (x - 0.3) ** 2 - (y + 0.2) ** 2 + LEVEL_SLOPE[lv] * x}


def gears(p):
    """out = 2 g - (x - 0.2 g)^2 - y^2 for the categorical factor ``gear``, declared as the numbers 1, 2, 3: arithmetic
    on the level (text would raise TypeError). Best at gear 3, x = 0.6, y = 0 (out 6)."""
    g = p["gear"]
    if not isinstance(g, int) or isinstance(g, bool):
        raise TypeError(f"gear must be a whole number, got {g!r}")
    return {"out": 2 * g - (p["x"] - 0.2 * g) ** 2 - p["y"] ** 2}


def levels_or_fail(p):
    """:func:`levels`, failing at level a's corner x = y = 1."""
    if p["lv"] == "a" and p["x"] == 1 and p["y"] == 1:
        raise RuntimeError("no path at this corner")
    return levels(p)


def ramp_seeded(p):
    """out = 10 + x + 1e-4 y plus noise of 1e-3 (U(-0.5, 0.5)) from the run's seed: x is certain, y and every
    other term so weak that a backward reduction's alpha_out decides whether they stay."""
    import random
    return {"out": 10 + p["x"] + 1e-4 * p["y"] + 1e-3 * (random.Random(p["seed"]).random() - 0.5)}


ramp_seeded.seeded = lambda p: True


def constant(p):
    """A quadratic ``out`` beside a response ``c`` that is 5 on every run (issue 35, item 7)."""
    x, y = p["x"], p["y"]
    return {"out": 10 - x ** 2 - 2 * y ** 2 + 0.3 * x + p.get("shift", 0.0), "c": 5.0}


def rate(p):
    """A success rate that reaches 1 at high x (all flights succeed) beside a quadratic ``out`` (issue 34: a
    bounded response whose unbounded model predicts above 1)."""
    x, y = p["x"], p["y"]
    return {"out": 10 - (x - 0.8) ** 2 - y ** 2, "success": min(1.0, 0.85 + 0.2 * x + 0.05 * y)}


def valley(p):
    """Issue 36's toy with a known control x noise interaction: y = (x - z)^2 plus noise of SD 0.01 from
    the run's seed, z the flight's feature (its ``z``); the best x on a flight is its z.  ``clear`` = 1 - x z:
    a limit ``clear >= lower`` that the mean flight meets where the flight with the largest z breaks it."""
    import random
    x, z = float(p.get("x", 0.5)), float(p["z"])
    noise = random.Random(p["seed"]).gauss(0.0, 0.01)
    return {"y": (x - z) ** 2 + noise, "clear": 1.0 - x * z + noise}


valley.seeded = lambda p: True
valley.features = lambda scenario, fixed: {"z": float(scenario["z"])}


def valley_sampler(fixed, count, seed):
    """Held-out flights for :func:`valley`: z uniform on [0, 1]."""
    import random
    rng = random.Random(seed)
    return [{"name": f"f{i}", "z": round(rng.uniform(0, 1), 4)} for i in range(count)]
