"""The tables, figure lists and sentences that README.md and the pages of docs/ quote from the committed
reports, made from the reports' JSON.

    python tools/readme.py --check    # exit 1 naming each block that differs from the reports
    python tools/readme.py --write    # rewrite every block from the reports

A block is the text between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->`` in README.md or a page
of docs/ (the two comments at the same indentation, which the block's lines take too; NAME in lower case,
digits and hyphens, so that the upper-case NAME of this text is not a block). A block may stand in any of
those files, once among them all, and moves with its text. Each NAME has a function below that reads the
reports under reports/ and returns the block's text, or is written by a benchmark from its own output
(:data:`WRITTEN_BY`: this tool leaves those as they are); numbers are never typed here, only the formats
and, where a page sets our figures beside a paper's, the paper's published values. Links a block makes
are written from the checkout's root and made relative to the file that holds it (``../`` in docs/).
``mkdocs build`` runs :func:`stale` first (tools/docsite.py) and fails on a block that differs.
Exit codes: 0 every block matches (or was written), 1 a block differs (``--check``), 2 a block or a report
is missing or malformed.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
import textwrap
from functools import lru_cache
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
MINUS = "\u2212"
BLOCK = re.compile(r"^(?P<indent>[ \t]*)<!-- generated: (?P<name>[a-z0-9-]+) -->\n(?P<body>.*?)"
                   r"^(?P=indent)<!-- end: (?P=name) -->$", re.M | re.S)
MARKER = re.compile(r"<!-- (generated|end): ([a-z0-9-]+) -->")


class ReadmeError(Exception):
    """A block or a report that cannot be made: exit 2."""


# --- reading the reports -------------------------------------------------------------------------------

@lru_cache(maxsize=None)
def report(folder: str, name: str):
    """reports/FOLDER/NAME, parsed (JSON or YAML)."""
    path = ROOT / "reports" / folder / name
    try:
        text = path.read_text()
    except OSError as exc:
        raise ReadmeError(f"{path.relative_to(ROOT)}: cannot be read ({exc.strerror})") from None
    return json.loads(text) if name.endswith(".json") else yaml.safe_load(text)


def runs_csv(folder: str) -> list[dict]:
    with open(ROOT / "reports" / folder / "runs.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def factors(folder: str) -> dict[str, dict]:
    """The campaign's factors by name (with ``symbol``, ``units``, ``levels``)."""
    return {f["name"]: f for f in report(folder, "campaign.yaml")["factors"]}


# --- number formats ------------------------------------------------------------------------------------

def sig(v: float, n: int) -> str:
    """``v`` to ``n`` significant digits, trailing zeros kept (0.890, 11.5, 0.010)."""
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else str(v)
    decimals = n - 1 - math.floor(math.log10(abs(v)))
    return f"{v:.{max(decimals, 0)}f}"


def g(v, n: int) -> str:
    """``n`` significant digits, trailing zeros dropped (Design-Expert's ANOVA)."""
    return "" if v is None else f"{v:.{n}g}"


def pvalue(p, bold: bool = False) -> str:
    """Design-Expert's four decimals (``< 0.0001`` below), bold when significant at 0.05 if ``bold``."""
    if p is None:
        return ""
    text = "< 0.0001" if p < 1e-4 else f"{p:.4f}"
    return f"**{text}**" if bold and p < 0.05 else text


def p2(p: float) -> str:
    """A p-value to two significant digits (0.021, 0.20), ``< 0.0001`` below that."""
    return "< 0.0001" if p < 1e-4 else sig(p, 2)


def signed(v: float, decimals: int, minus: str = MINUS) -> str:
    text = f"{v:+.{decimals}f}"
    return minus + text[1:] if text.startswith("-") else text


def unsigned_minus(v: float, decimals: int) -> str:
    """No plus sign, a typographic minus (an effect size, a correlation)."""
    text = f"{v:.{decimals}f}"
    return MINUS + text[1:] if text.startswith("-") else text


def ms(seconds: float) -> str:
    """A runtime in ms: two decimals below 10 ms, one above (0.04, 6.57, 49.0)."""
    v = seconds * 1e3
    return f"{v:.2f}" if v < 10 else f"{v:.1f}"


def pct(v) -> str:
    if v is None:
        return "n/a"
    return "0.0 %" if round(v, 1) == 0 else f"{v:+.1f} %"


def interval(mean: float, ci, decimals: int) -> str:
    return f"{signed(mean, decimals)} [{signed(ci[0], decimals)}, {signed(ci[1], decimals)}]"


def table(headers: list[str], align: str, rows: list[list[str]]) -> str:
    """A Markdown table; ``align`` one letter a column: ``l`` left (``---``), ``r`` right (``---:``)."""
    rule = ["---" if a == "l" else "---:" for a in align]
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join(rule) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(line.replace("|  |", "| |").replace("|  |", "| |") for line in lines)


# --- model terms ---------------------------------------------------------------------------------------

def symbols(folder: str) -> dict[str, str]:
    return {name: f.get("symbol", name) for name, f in factors(folder).items()}


def anova_label(term: str, sym: dict[str, str]) -> str:
    """Design-Expert's source names: ``B: k_rep``, ``BC``, ``C²``."""
    if term.endswith("^2"):
        return sym[term[:-2]] + "\u00b2"
    if ":" in term:
        return "".join(sorted(sym[t] for t in term.split(":")))
    return f"{sym[term]}: {term}" if term in sym else term


def term_words(term: str) -> str:
    """A model term in words: ``range``, ``range x goal_bias``, ``range²``."""
    if term.endswith("^2"):
        return term[:-2] + "\u00b2"
    return " x ".join(term.split(":"))


def anova(folder: str, response: str, mean_square: bool = True, last: str = "Cor Total") -> str:
    """A response's ANOVA from analysis.json, its rows down to ``last``."""
    sym = symbols(folder)
    rows = []
    for row in report(folder, "analysis.json")["responses"][response]["anova"]:
        cells = [anova_label(row["source"], sym), g(row["ss"], 5), str(row["df"])]
        cells += [g(row["ms"], 5)] if mean_square else []
        rows.append(cells + [g(row["f"], 4), pvalue(row["p"], bold=row["source"] != "Lack of Fit")])
        if row["source"] == last:
            break
    headers = ["Source", "Sum of Squares", "df"] + (["Mean Square"] if mean_square else []) + ["F-value", "p-value"]
    return table(headers, "l" + "r" * (len(headers) - 1), rows)


# --- the blocks ----------------------------------------------------------------------------------------

def apfa_ccd_anova() -> str:
    return anova("apfa-ccd", "path_length")


#: the paper's section 5 fit statistics (Machines 2025, 13(10), 967; its ANOVA tables), as it gives them
PAPER_FIT = {"path_length": {"Model F": "18.59", "Lack-of-fit p": "0.0863", "Adjusted R²": "n/a in the text",
                             "Predicted R²": "close to adjusted", "Adequate precision": "18.777"},
             "runtime": {"Model F": "7.66", "Lack-of-fit p": "0.087", "Adjusted R²": "n/a",
                         "Predicted R²": "0.1537", "Adequate precision": "10.077"}}


def _lack_of_fit(r: dict) -> str:
    if r["lack_of_fit"]:
        return pvalue(r["lack_of_fit"]["p"])
    note = r.get("lack_of_fit_note") or ""
    return "not estimable (zero pure error)" if "pure error is zero" in note else "not estimable"


def apfa_ccd_fit() -> str:
    responses = report("apfa-ccd", "analysis.json")["responses"]
    ours = {}
    for name in PAPER_FIT:
        r = responses[name]
        model_f = next(row["f"] for row in r["anova"] if row["source"] == "Model")
        ours[name] = {"Model F": g(model_f, 4), "Lack-of-fit p": _lack_of_fit(r),
                      "Adjusted R²": f"{r['fit']['adj_r2']:.4f}", "Predicted R²": f"{r['fit']['pred_r2']:.4f}",
                      "Adequate precision": f"{r['fit']['adeq_precision']:.3f}"}
    ln = " (ln)" if responses["runtime"]["transform"] == "log" else ""
    rows = [[stat, PAPER_FIT["path_length"][stat], ours["path_length"][stat], PAPER_FIT["runtime"][stat],
             ours["runtime"][stat]] for stat in PAPER_FIT["path_length"]]
    return table(["", "paper, L", "ours, L", "paper, T", f"ours, T{ln}"], "lrrrr", rows)


def apfa_ccd_fit_words() -> str:
    """The walkthrough's sentences on the three models' fit: the length model's predicted against adjusted R²,
    the runtime model's F beside the paper's and its lack of fit, the clearance model's R²."""
    r = report("apfa-ccd", "analysis.json")["responses"]
    length, runtime, clear = (r[n] for n in ("path_length", "runtime", "min_clearance_m"))
    gap = length["fit"]["adj_r2"] - length["fit"]["pred_r2"]
    well = gap <= 0.2 and length["fit"]["adeq_precision"] > 4
    model_f = next(row["f"] for row in runtime["anova"] if row["source"] == "Model")
    stronger = model_f > float(PAPER_FIT["runtime"]["Model F"])
    ln = "ln T" if runtime["transform"] == "log" else "T"
    lof = runtime["lack_of_fit"]
    lof_words = "Its lack of fit is not significant."
    if lof and lof["p"] < 0.05:
        lof_words = ("Its lack of fit is significant because its pure error is tiny next to the structure that a "
                     f"quadratic in {ln} misses: the spread of the medians of 7 plans at the centre.")
    weak = clear["fit"]["pred_r2"] < 0.5
    return prose(
        f"{'As in the paper, the' if well else 'Unlike the paper, the'} length model predicts "
        f"{'well' if well else 'poorly'}: predicted R² ({length['fit']['pred_r2']:.2f}) is "
        f"{'within' if gap <= 0.2 else 'more than'} 0.2 of adjusted R² ({length['fit']['adj_r2']:.2f}), and adequate "
        f"precision is {length['fit']['adeq_precision']:.0f} {'>' if length['fit']['adeq_precision'] > 4 else '<='} 4. "
        f"Our runtime model ({ln}) is {'far stronger' if stronger else 'no stronger'} than the paper's (F "
        f"{model_f:.0f} against {PAPER_FIT['runtime']['Model F']}), because the attraction and the step size now set "
        f"how many nodes the search expands. {lof_words} The clearance model is "
        f"{'the weak one' if weak else 'usable'} (adjusted R² {clear['fit']['adj_r2']:.2f}, predicted "
        f"{clear['fit']['pred_r2']:.2f}" + ("; the report flags it): the closest approach is a step function of the "
                                           "route." if weak else ")."))


def _value(v: float, units: str | None) -> str:
    return f"{v:g}" + (f" {units}" if units else "")


def apfa_ccd_claims() -> str:
    fs = factors("apfa-ccd")
    rows = []
    for c in report("apfa-ccd", "analysis.json")["claims"]:
        units = fs[c["factor"]].get("units")
        moved = f"{c['factor']} {c['from']:g} -> {_value(c['to'], units)}"
        at = ", ".join(f"{k} = {v:g}" for k, v in c["at"].items()) or "the centre"
        rows.append([c["response"].replace("_", " "), moved, at, f"{c['change_pct']:+.0f} %",
                     pct(c["predicted_pct"]), "yes" if c["agrees"] else "no"])
    return table(["response", "factor moved", "at", "paper", "our model", "agrees"], "lllrrl", rows)


def _absent(a: dict, response: str) -> list[str]:
    """The campaign's factors that no term of a response's reduced model holds."""
    held = {part.split("^")[0] for t in a["responses"][response]["terms"] for part in t["term"].split(":")}
    return [f for f in factors("apfa-ccd") if f not in held]


def apfa_ccd_claims_words() -> str:
    """The sentences under the claims table: how many of the paper's stated effects agree in sign and which,
    what the attraction does to runtime, the factors the length and runtime models leave out, and what a
    longer step does to the length, each from analysis.json's claims and models."""
    a = report("apfa-ccd", "analysis.json")
    claims = a["claims"]
    agree = [c for c in claims if c["agrees"]]
    n, k = len(agree), len(claims)
    which = "; ".join(f"the effect of `{c['factor']}` on {RESPONSE_WORDS.get(c['response'], c['response'])} "
                      f"({pct(c['predicted_pct'])} against the paper's {c['change_pct']:+.0f} %)" for c in agree)
    head = (f"{NUMBER_WORDS.get(n, n)} of {NUMBER_WORDS.get(k, k).lower()} agree{'s' if n == 1 else ''} in sign"
            + (f": {which}." if agree else ".") + (" The others do not:" if n < k else ""))
    items = []
    att = [c for c in claims if c["factor"] == "k_att" and c["response"] == "runtime" and not c["agrees"]]
    if att and all(c["predicted_pct"] < 0 < c["change_pct"] for c in att):
        items.append(f"`k_att` now acts in its own right, but it makes the search faster (runtime "
                     f"{att[0]['predicted_pct']:+.0f} %), as the paper's description says (\"reach the goal faster\"), "
                     "not slower, as its stated effects say.")
    gone = [(r, fs) for r in ("path_length", "runtime") if (fs := _absent(a, r))]
    if gone:
        said = [f"the {RESPONSE_WORDS.get(r, r).replace(' ', '-')} model {'has ' if i == 0 else ''}no "
                + " or ".join(f"`{f}`" for f in fs) + f" term{'s' if len(fs) > 1 else ''}"
                for i, (r, fs) in enumerate(gone)]
        items.append(_cap(", and ".join(said)) + ".")
    step = [c for c in claims if c["factor"] == "step" and c["response"] == "path_length"]
    if step and all(c["predicted_pct"] < 0 < c["change_pct"] for c in step):
        slightly = " slightly" if all(abs(c["predicted_pct"]) < 5 for c in step) else ""
        items.append(f"A longer base step shortens our paths{slightly}, where the paper's grow.")
    return with_list(head, items) if items else prose(head)


#: the paper's Table 7 (Machines 2025, 13(10), 967, section 6), for the arms it has
PAPER_TABLE7 = {"APF": ["42.0 m", "10.31 s (1.33 x A*)", "84"], "A*": ["36.2 m", "7.75 s (1)", "27"],
                "APFA* tuned": ["35.8 m", "5.64 s (0.73 x A*)", "179"]}
ARM_NAMES = {"APFA*": "APFA* (defaults)"}
REFERENCE_ARM = "A*"


def _bold_if(text: str, yes: bool) -> str:
    return f"**{text}**" if yes else text


def planners_table7() -> str:
    data = report("planners", "comparison.json")
    m, best = data["metrics"], {k: v["best"] for k, v in data["verdicts"].items()}
    ref = m["runtime_s"]["summary"][REFERENCE_ARM]["mean"]
    rows = []
    for arm in data["arms"]:
        t = m["runtime_s"]["summary"][arm]["mean"]
        ratio = "1" if arm == REFERENCE_ARM else f"{t / ref:.3f} x {REFERENCE_ARM}"
        ours = [_bold_if(f"{m['length_m']['summary'][arm]['mean']:.2f} m", best["length_m"] == arm),
                _bold_if(f"{ms(t)} ms ({ratio})", best["runtime_s"] == arm),
                f"{m['expanded_nodes']['summary'][arm]['mean']:,.0f}",
                f"{m['min_clearance_m']['summary'][arm]['mean']:.3f} m"]
        rows.append([ARM_NAMES.get(arm, arm), *PAPER_TABLE7.get(arm, ["", "", ""]), *ours])
    headers = ["", "paper: length", "paper: time", "paper: nodes", "ours: length", "ours: time", "ours: expanded",
               "ours: min clearance"]
    return table(headers, "l" + "r" * 7, rows)


def _label(name: str, analysis: dict) -> str:
    """A suite response in words: ``ln runtime ratio (mean)``, ``ln SD of the clearance``."""
    words = {"path_length_ratio": "path-length ratio", "runtime_ratio": "runtime ratio", "min_clearance_m": "clearance"}
    r = analysis["responses"][name]
    ln = "ln " if r["transform"] == "log" else ""
    if name.endswith("_sd") and name[:-3] in words:
        return f"{ln}SD of the {words[name[:-3]]}"
    return f"{ln}{words.get(name, name)} (mean)"


def robust_models() -> str:
    a = report("apfa-ccd-robust", "analysis.json")
    rows = [[_label(n, a), f"{r['fit']['adj_r2']:.4f}", f"{r['fit']['pred_r2']:.4f}",
             f"{r['fit']['adeq_precision']:.1f}"] for n, r in a["responses"].items()]
    return table(["model", "adjusted R²", "predicted R²", "adequate precision"], "lrrr", rows)


def _mean(v: float, decimals: int) -> str:
    return "1" if v == 1 else f"{v:.{decimals}f}"


def robust_heldout() -> str:
    v = report("apfa-ccd-robust", "validation.json")
    points = list(v["points"])
    spec = [("path_length_ratio", "path-length ratio", 4), ("runtime_ratio", "runtime ratio", 3),
            ("min_clearance_m", "clearance (m)", 3)]
    blocks = [(label, v["responses"][name]["summary"], v["responses"][name]["tests"], d) for name, label, d in spec]
    blocks.append(("D", v["desirability"]["summary"], v["desirability"]["tests"], 3))
    rows = []
    for label, summary, tests, d in blocks:
        t = next(t for t in tests if t["against"] == "defaults")
        diff = interval(t["mean_diff"], t["ci95"], d)
        rows.append([label, *(_mean(summary[p]["mean"], d) for p in points), _bold_if(diff, label == "D"),
                     unsigned_minus(t["effect_size"], 2), p2(t["p_t"])])
    headers = ["response", *points, "tuned − defaults [95 % CI]", "d_z", "p"]
    return table(headers, "l" + "r" * len(points) + "lrr", rows)


def _pm(s: dict | None, decimals: int) -> str:
    """A mean ± SD over seeds; ``n/a`` for a method whose runs failed (no value, not 0)."""
    if not s or s.get("mean") is None:
        return "n/a"
    if s["n"] < 2 or s["sd"] is None:
        return f"{s['mean']:.{decimals}f}"
    return f"{s['mean']:.{decimals}f} ± {s['sd']:.{decimals}f}"


def tuners_table() -> str:
    t = report("tuners", "tuners.json")
    columns = [("training_desirability", 3), ("desirability", 3), ("path_length_ratio", 3), ("runtime_ratio", 3),
               ("min_clearance_m", 3), ("path_length_ratio_sd", 4)]
    rows = [[name, *(_pm(m["summary"].get(k), d) for k, d in columns)] for name, m in t["methods"].items()]
    headers = ["method", "training D", "held-out D", "length ratio", "runtime ratio", "clearance (m)",
               "SD of the length ratio"]
    return table(headers, "lrrrrrr", rows)


def holm(ps: list[float]) -> list[float]:
    """Holm's step-down adjustment of ``ps``, in their order: the i-th smallest times (m - i), never below the
    one before it, at most 1 (the family-wise error of the m tests taken together)."""
    order = sorted(range(len(ps)), key=lambda i: ps[i])
    out, running = [1.0] * len(ps), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(ps) - rank) * ps[i]))
        out[i] = running
    return out


def tuners_pairs() -> str:
    tests = report("tuners", "tuners.json")["tests"]
    rows = [[f"{t['a']} − {t['b']}", interval(t["mean_diff"], t["ci95"], 3), unsigned_minus(t["effect_size"], 2),
             p2(t["p_t"]), p2(h), f"{t['power']:.2f}", f"{t['n_needed']:,}"]
            for t, h in zip(tests, holm([t["p_t"] for t in tests]))]
    return table(["", "difference in D [95 % CI]", "d_z", "p (t)", "p (Holm)", "power", "flights for 80 % power"],
                 "llrrrrr", rows)


#: decimals of each factor in the steepest-descent table
STEEPEST_DECIMALS = {"k_att": 1, "k_rep": 0, "step": 2, "rho0": 2}


#: the tuner comparison's methods in words
TUNER_WORDS = {"rsm": "`rsm`", "random": "random search", "lhs-gp": "the GP surrogate", "tpe": "TPE", "smac": "SMAC3",
               "rsm-schedule": "`rsm-schedule`", "defaults": "the defaults"}


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:]


def _pair(tests: list[dict], a: str, b: str) -> tuple[float, list[float], dict]:
    """The paired test of ``a`` against ``b``, as ``a − b`` (its difference, CI and the test)."""
    for t in tests:
        if (t["a"], t["b"]) == (a, b):
            return t["mean_diff"], t["ci95"], t
        if (t["a"], t["b"]) == (b, a):
            return -t["mean_diff"], [-t["ci95"][1], -t["ci95"][0]], t
    raise ReadmeError(f"reports/tuners/tuners.json: no test of {a} against {b}")


def tuners_words() -> str:
    """The tuner walkthrough's paragraph: who beats RSM, the best held-out D beside the others, the lead's
    power, the schedule against RSM's single gains, and who loses by more than chance."""
    data = report("tuners", "tuners.json")
    tests, methods = data["tests"], data["methods"]
    held = {m: v["summary"]["desirability"]["mean"] for m, v in methods.items()}
    train = {m: v["summary"]["training_desirability"]["mean"] for m, v in methods.items()}
    word = lambda m: TUNER_WORDS.get(m, f"`{m}`")  # noqa: E731
    n = len(data["heldout_scenarios"])
    beats = {m: _pair(tests, m, "rsm") for m in methods if m != "rsm"}
    beat = [m for m, (d, _, t) in beats.items() if d > 0 and t["p_t"] < 0.05]
    first = (f"{_cap(_and([word(m) for m in beat]))} beat{'s' if len(beat) == 1 else ''} RSM by more than chance"
             if beat else "No method beats RSM by more than chance")
    best = max(held, key=held.get)
    others = _and([f"{held[m]:.3f} for {word(m)}" for m in sorted(held, key=held.get, reverse=True) if m != best])
    tuners = [m for m in methods if m != "defaults"]
    lowest = min(tuners, key=train.get) == best
    text = (f"{first} on the {n} held-out flights. {_cap(word(best))} has the best held-out D "
            f"({held[best]:.3f}, against {others}), with "
            + (f"the lowest training D of the tuners ({train[best]:.3f})" if lowest else
               f"a training D of {train[best]:.3f}"))
    if best == "smac":
        text += (": it evaluates a configuration one flight at a time and keeps an incumbent only once it has raced "
                 "it over the flights, which here carried over to new flights best")
    text += "."
    if best != "rsm":
        rivals = [m for m in ("rsm", "rsm-schedule") if m != best and m in methods]
        leads = [(m, *_pair(tests, best, m)) for m in rivals]
        said = [f"over {'RSM' if m == 'rsm' else 'the schedule'}, {d:+.3f}" +
                (f" [{signed(ci[0], 3)}, {signed(ci[1], 3)}]" if m == "rsm" else "") + f" (p {p2(t['p_t'])})"
                for m, d, ci, t in leads]
        if all(t["p_t"] >= 0.05 for _, _, _, t in leads):
            need = sorted(t["n_needed"] for _, _, _, t in leads)
            text += (f" But its lead {', and '.join(said)}, needs {need[0]:,} to {need[-1]:,} flights for 80 % power."
                     if len(need) > 1 else f" But its lead {said[0]} needs {need[0]:,} flights for 80 % power.")
        else:
            text += f" Its lead {', and '.join(said)}."
    if "rsm-schedule" in methods:
        d, _, t = _pair(tests, "rsm-schedule", "rsm")
        text += (f" The schedule (each held-out flight flying the gains its features look up) is {d:+.3f} over RSM's "
                 f"single gains (p {p2(t['p_t'])})")
        link = "docs/suite.md#flights-as-noise-variables-features-limits-on-every-flight-gain-schedules"
        text += (": the features model finds real gain x flight interactions (see [Flights as noise "
                 f"variables]({link})), but on these flights they are too small to pay." if t["p_t"] >= 0.05 else ".")
    lost = {m: [w for w in methods if w != m and _pair(tests, w, m)[0] > 0 and _pair(tests, w, m)[2]["p_t"] < 0.05]
            for m in methods}
    losers = [m for m, ws in lost.items() if ws]
    if not losers:
        text += " No method loses by more than chance."
    for m in losers:
        ps = sorted(_pair(tests, w, m)[2]["p_t"] for w in lost[m])
        span = p2(ps[0]) if len(ps) == 1 else f"{p2(ps[0])} to {p2(ps[-1])}"
        only = "only " if len(losers) == 1 else ""
        verb = "lose" if word(m).endswith("defaults") else "loses"  # the defaults are plural
        text += (f" {_cap(only + word(m))} {verb} by more than chance, to "
                 f"{_and([word(w) for w in sorted(lost[m], key=lambda w: _pair(tests, w, m)[2]['p_t'])])} (p {span}).")
    return prose(text + _holm_words(tests, word))


def _holm_words(tests: list[dict], word) -> str:
    """What the pairs say taken together: which stay below 0.05 after Holm's adjustment over all of them."""
    adjusted = holm([t["p_t"] for t in tests])
    kept = sorted((h, t) for h, t in zip(adjusted, tests) if h < 0.05)
    first = min(zip(adjusted, tests), key=lambda x: x[1]["p_t"])
    if not kept:
        h, t = first
        return (f" Each of these is one test at 0.05; taken together, the {len(tests)} pairs leave none below 0.05 "
                f"after Holm's adjustment (the smallest, {word(t['a'])} against {word(t['b'])}, p {p2(t['p_t'])}, "
                f"becomes {p2(h)}).")
    pairs = _and([f"{word(t['a'])} against {word(t['b'])} (p {p2(h)})" for h, t in kept])
    return f" After Holm's adjustment over the {len(tests)} pairs, {pairs} stay below 0.05."


def sequential_steepest() -> str:
    s, fs = report("apfa-sequential", "steepest.json"), factors("apfa-sequential")
    walked = [p for p in s["path"] if p.get("observed") is not None]
    best = min(p["observed"] for p in walked)
    rows = [[str(p["step"]), *(f"{p['actual'][f]:.{d}f}" for f, d in STEEPEST_DECIMALS.items()),
             f"{p['predicted']:.2f}", _bold_if(f"{p['observed']:.2f}", p["observed"] == best) if len(walked) > 1
             else f"{p['observed']:.2f}"] for p in walked]
    names = [f + (f" ({fs[f]['units']})" if fs[f].get("units") else "") for f in STEEPEST_DECIMALS]
    headers = ["step", *names, "predicted L (m)", "observed L (m)"]
    return table(headers, "r" * len(headers), rows)


def _tuned(folder: str) -> str:
    point = report(folder, "optimum.json")["solutions"][0]["factors_actual"]
    return ", ".join(f"{v:.4g}" for v in point.values())


def _confirmed(folder: str) -> str:
    r = report(folder, "confirmation.json")["responses"]
    return (f"{r['path_length']['observed_mean']:.2f} m, {ms(r['runtime']['observed_mean'])} ms, "
            f"{r['min_clearance_m']['observed_mean']:.3f} m")


def _heldout(folder: str) -> tuple[str, str, str, int]:
    v = report(folder, "validation.json")
    d = v["desirability"]["summary"]
    t = next(t for t in v["desirability"]["tests"] if t["against"] == "defaults")
    s = {name: r["summary"]["tuned"]["mean"] for name, r in v["responses"].items()}
    return (f"{d['tuned']['mean']:.3f}, {d['defaults']['mean']:.3f}",
            f"{signed(t['mean_diff'], 2, '-')}, p {p2(t['p_t'])}, {p2(t['p_wilcoxon'])}",
            f"{s['path_length']:.2f} m, {ms(s['runtime'])} ms, {s['min_clearance_m']:.3f} m", len(v["scenarios"]))


def _sequential_runs() -> tuple[str, str]:
    """The planner runs to the answer and the confirmation runs of the screen, steepest descent and stage 2."""
    counts, per_stage, stages = _sequential_counts()
    return (" + ".join(map(str, counts)) + f" = {sum(counts)}", f"{stages * per_stage} ({per_stage} a stage)")


def _sequential_counts() -> tuple[list[int], int, int]:
    """The runs of the screen, the steepest path and each block of stage 2; the confirmation runs a stage and
    the stages that confirmed."""
    screen = len(runs_csv("apfa-sequential"))
    path = sum(p.get("runs") or 0 for p in report("apfa-sequential", "steepest.json")["path"]
               if p.get("observed") is not None)
    blocks: dict[str, int] = {}
    for row in runs_csv("apfa-sequential-2"):
        blocks[row["block"]] = blocks.get(row["block"], 0) + 1
    counts = [screen, path, *(blocks[b] for b in sorted(blocks, key=int))]
    per_stage = report("apfa-sequential-2", "confirmation.json")["runs"]
    return counts, per_stage, 1 + len(blocks)


def sequential_curvature() -> str:
    """The screen's curvature in words: the centre runs' path beside the corners', the curvature SS beside the
    model's, and whether the test has an F."""
    folder = "apfa-sequential"
    r = report(folder, "analysis.json")["responses"]["path_length"]
    c = r["curvature"]
    names = list(factors(folder))
    corners = [float(row["path_length"]) for row in runs_csv(folder)
               if all(abs(float(row[f"{n}_coded"])) == 1 for n in names)]
    model_ss = next(row["ss"] for row in r["anova"] if row["source"] == "Model")
    big = c["ss"] > model_ss
    side = ("shorter than every corner's" if c["mean_center"] < min(corners) else
            "longer than every corner's" if c["mean_center"] > max(corners) else "among the corners'")
    test = ("For path length the test has no F (the planner is deterministic, so the centre runs repeat exactly "
            "and pure error is zero); for runtime, whose repeats differ, it is" if c["f"] is None else
            f"For path length the test gives F = {c['f']:.3g} (p {p2(c['p'])}), as it does for runtime")
    return prose(
        f"Its curvature is {'large' if big else 'small'}: the centre runs' path ({c['mean_center']:.2f} m) is {side} "
        f"({min(corners):.2f} to {max(corners):.2f} m), SS_curvature {c['ss']:.2f} against a Model SS of "
        f"{model_ss:.2f}. {test} (`Curvature` row of the ANOVA, `curvature` in analysis.json).")


def _more(a: float, b: float, more: str, less: str) -> str:
    return more if a > b else less


def sequential_words() -> str:
    """The sequential walkthrough's paragraph setting the sequential answer beside the one-shot CCD's."""
    counts, per_stage, stages = _sequential_counts()
    one_runs, one_confirms = len(runs_csv("apfa-ccd")), report("apfa-ccd", "confirmation.json")["runs"]
    extra = sum(counts) - one_runs
    extra_all = extra + stages * per_stage - one_confirms
    conf = {f: {n: r["observed_mean"] for n, r in report(f, "confirmation.json")["responses"].items()}
            for f in ("apfa-ccd", "apfa-sequential-2")}
    held = {f: report(f, "validation.json") for f in ("apfa-ccd", "apfa-sequential-2")}
    tuned = {f: {n: r["summary"]["tuned"]["mean"] for n, r in v["responses"].items()} for f, v in held.items()}
    dees = {f: v["desirability"]["summary"]["tuned"]["mean"] for f, v in held.items()}
    tests = {f: _vs(v["desirability"]["tests"]) for f, v in held.items()}
    one, seq = "apfa-ccd", "apfa-sequential-2"
    dl = conf[seq]["path_length"] - conf[one]["path_length"]
    dt = 100 * (tuned[seq]["runtime"] / tuned[one]["runtime"] - 1)
    dc = 100 * (tuned[seq]["min_clearance_m"] - tuned[one]["min_clearance_m"])
    dlen = 100 * (tuned[seq]["path_length"] / tuned[one]["path_length"] - 1)
    same = abs(dees[seq] - dees[one]) < 0.01
    d_words = "the same" if same else _more(dees[seq], dees[one], "higher", "lower")
    ts, to = tests[seq], tests[one]
    seq_sig = ts["p_t"] < 0.05
    one_sig = ("is in the t-test" if to["p_t"] < 0.05 else "is not in the t-test") + \
        f" (p {p2(to['p_t'])}) and {'in' if to['p_wilcoxon'] < 0.05 else 'not in'} the Wilcoxon test " \
        f"(p {p2(to['p_wilcoxon'])})"
    edges = [f"`{e['factor']}`" for e in report(seq, "optimum.json")["verdict"].get("at_limits") or []]
    box = (f"Its optimum lies on the stage-2 box's edge in {_and(edges)}: another `recentre --at optimum` would be "
           "the next stage." if edges else "Its optimum lies inside the stage-2 box.")
    return prose(
        f"For {extra} more planner runs ({extra_all} more counting both sides' confirmation runs), the sequential "
        f"answer flies the paper's flight {abs(dl):.2f} m {_more(0, dl, 'shorter', 'longer')} with "
        f"{_more(conf[seq]['min_clearance_m'], conf[one]['min_clearance_m'], 'more', 'less')} clearance, and on the "
        f"{len(held[seq]['scenarios'])} held-out flights it plans {abs(dt):.0f} % {_more(dt, 0, 'slower', 'faster')} "
        f"and keeps {abs(dc):.0f} cm {_more(dc, 0, 'more', 'less')} clearance, for paths {abs(dlen):.1f} % "
        f"{_more(dlen, 0, 'longer', 'shorter')}; its held-out desirability is {d_words} ({dees[seq]:.3f} against "
        f"{dees[one]:.3f}), {'and' if seq_sig == (to['p_t'] < 0.05) else 'but'} its gain over the defaults is "
        f"{'significant' if seq_sig else 'not significant'} (p {p2(ts['p_t'])}), where the one-shot CCD's {one_sig}. "
        f"{box} Runtime is measured, so these figures move a little from run to run (the committed reports are "
        "one run).")


def sequential_beside_ccd() -> str:
    runs, confirms = _sequential_runs()
    one, seq = _heldout("apfa-ccd"), _heldout("apfa-sequential-2")
    rows = [["planner runs to the answer (design + path)", str(len(runs_csv("apfa-ccd"))), runs],
            ["confirmation runs", str(report("apfa-ccd", "confirmation.json")["runs"]), confirms],
            ["tuned " + ", ".join(factors("apfa-ccd")), _tuned("apfa-ccd"), _tuned("apfa-sequential-2")],
            ["confirmed on the paper's flight: length, runtime, clearance", _confirmed("apfa-ccd"),
             _confirmed("apfa-sequential-2")],
            [f"held-out D ({one[3]} flights): tuned, defaults", one[0], seq[0]],
            ["tuned against defaults on held-out D (paired t, Wilcoxon)", one[1], seq[1]],
            ["held-out length, runtime, clearance (tuned)", one[2], seq[2]]]
    return table(["", "one-shot CCD", "sequential"], "lrr", rows)


def rrtstar_models() -> str:
    a = report("rrtstar-ccd", "analysis.json")["responses"]
    rows, df = [], []
    for name, r in a.items():
        terms = [term_words(t["term"]) for t in r["terms"] if t["term"] != "Intercept"]
        lof = r["lack_of_fit"]
        df += [lof["pure_error_df"]] if lof else []
        label = ("ln " if r["transform"] == "log" else "") + name.replace("_", " ")
        rows.append([label, ", ".join(terms) or "the mean", f"{r['fit']['adj_r2']:.3f}", f"{r['fit']['pred_r2']:.3f}",
                     f"p = {p2(lof['p'])}" if lof else _lack_of_fit(r)])
    span = f"{min(df)} to {max(df)}" if df and min(df) != max(df) else (str(df[0]) if df else "no")
    headers = ["response", "model terms kept (backward)", "adj R²", "pred R²", f"lack of fit ({span} pure-error df)"]
    return table(headers, "llrrl", rows)


def _confirm_words(r: dict, show, unit: str) -> str:
    """A confirmation outside its interval: ``above its interval ([3.20, 4.13] ms: worse than predicted)``."""
    side = "above" if r["observed_mean"] > r["pi"][1] else "below"
    how = ": worse than predicted" if "worse" in r["verdict"] else ""
    return f"{side} its interval ([{show(r['pi'][0])}, {show(r['pi'][1])}]{unit}{how})"


def rrtstar_optimum() -> str:
    """The RRT* walkthrough's paragraph on the replicates' spread, the optimum and its confirmation."""
    folder = "rrtstar-ccd"
    a = report(folder, "analysis.json")["responses"]["path_length"]["fit"]
    o, c = report(folder, "optimum.json"), report(folder, "confirmation.json")
    best, fs = o["solutions"][0], factors(folder)
    edges = {e["factor"] for e in o["verdict"].get("at_limits") or []}
    gains = [f"`{k}` {sig(v, 3) if k != 'range' else f'{v:.1f}'}" + (f" {fs[k]['units']}" if fs[k].get("units") else "")
             + (" (the box's edge)" if k in edges else "") for k, v in best["factors_actual"].items()]
    pred = {k: v["mean"] for k, v in best["predicted"].items()}
    r = c["responses"]
    fine = [n.replace("path_", "") for n, x in r.items() if x["pass"]]
    shows = {"runtime": (ms, " ms"), "path_length": (lambda v: f"{v:.2f}", " m")}
    off = [f"{n.replace('path_', '')} {_confirm_words(x, *shows.get(n, (lambda v: f'{v:.2f}', '')))}"
           for n, x in r.items() if not x["pass"]]
    verdicts = f"{_and(fine)} within their prediction intervals" + (f", {_and(off)}" if off else "")
    return prose(
        "The replicates' spread is most of RRT*'s variation: path length barely depends on the parameters (a "
        f"{a['std_dev']:.2f} m standard deviation a run around {a['mean']:.1f} m). The optimum is {_and(gains)} (D = "
        f"{best['desirability']['overall']:.3f}; predicted {pred['path_length']:.2f} m, {ms(pred['runtime'])} ms, "
        f"success {pred['success']:.2f}); its {c['runs']} confirmation runs found "
        f"{r['path_length']['observed_mean']:.2f} m in {ms(r['runtime']['observed_mean'])} ms: {verdicts}.")


def rrtstar_heldout() -> str:
    """The RRT* walkthrough's paragraph on the tuned RRT* against OMPL's defaults and RRTConnect on its
    held-out flights."""
    v = report("rrtstar-ccd", "validation.json")
    r, d = v["responses"], v["desirability"]
    n = len(v["scenarios"])
    s = {name: x["summary"] for name, x in r.items()}
    solved = {p: round(x["mean"] * x["n"]) for p, x in s["success"].items()}
    length, runtime, success = (_vs(r[name]["tests"]) for name in ("path_length", "runtime", "success"))
    gain, conn = _vs(d["tests"]), "RRTConnect"

    def pp(p: float) -> str:
        return "p < 0.0001" if p < 1e-4 else f"p = {p2(p)}"

    shorter = s["path_length"]["tuned"]["mean"] < s["path_length"]["defaults"]["mean"]
    no = "no " if length["p_t"] >= 0.05 or not shorter else ""
    faster = s["runtime"]["tuned"]["mean"] < s["runtime"]["defaults"]["mean"]
    dees = d["summary"]
    drawn = report("rrtstar-ccd", "campaign.yaml")["validation"]["scenarios"]
    reach = v["points"]["tuned"]["params"]["range"]
    seed = f" (seed {drawn['random']['seed']})" if isinstance(drawn, dict) and "random" in drawn else ""
    return prose(
        f"On {n} held-out flights{seed} the tuned RRT* plans {no}shorter paths than RRT* at OMPL's defaults "
        f"({s['path_length']['tuned']['mean']:.2f} against {s['path_length']['defaults']['mean']:.2f} m over the "
        f"flights each solved; paired over the {length['n']} both solved, {pp(length['p_t'])}) "
        f"{'but' if no else 'and'} {'faster' if faster else 'slower'} ({ms(s['runtime']['tuned']['mean'])} against "
        f"{ms(s['runtime']['defaults']['mean'])} ms, paired {pp(runtime['p_t'])}), and solves "
        f"{'only ' if solved['tuned'] < solved['defaults'] else ''}{solved['tuned']} of {n} flights against "
        f"{solved['defaults']} ({pp(success['p_t'])}): a {reach:g} m range reaches the goal of the paper's flight in "
        f"250 iterations, not of every longer one. Its held-out desirability is "
        f"{'nonetheless higher' if dees['tuned']['mean'] > dees['defaults']['mean'] else 'lower'} "
        f"({dees['tuned']['mean']:.2f} against {dees['defaults']['mean']:.2f}, {pp(gain['p_t'])}), and {conn}'s, "
        f"which solves {solved[conn]} of the {n} and plans in {ms(s['runtime'][conn]['mean'])} ms, is "
        f"{dees[conn]['mean']:.2f}.")


def ompl_choice_words() -> str:
    """The planner-choice walkthrough's reading of its models, its answer and the answer's confirmation."""
    folder = "ompl-planner-choice"
    a = report(folder, "analysis.json")["responses"]
    o, c = report(folder, "optimum.json"), report(folder, "confirmation.json")
    rows = {n: {row["source"]: row for row in r["anova"]} for n, r in a.items()}
    times: dict[str, list[float]] = {}
    for row in runs_csv(folder):
        if row["status"] == "ok" and row["runtime"]:
            times.setdefault(row["planner"], []).append(float(row["runtime"]))
    median = {k: sorted(v)[len(v) // 2] if len(v) % 2 else sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1]) / 2
              for k, v in times.items()}
    best = o["solutions"][0]["factors_actual"]
    chosen = best["planner"]
    others = sorted((k for k in median if k != chosen), key=median.get)
    ratio = [median[k] / median[chosen] for k in others]
    edges = {e["factor"]: e["limit"] for e in o["verdict"].get("at_limits") or []}
    length, runtime, success = a["path_length"], rows["runtime"], rows["success"]
    kept = [t["term"] for t in length["terms"] if t["term"] != "Intercept"]
    conf = c["responses"]["runtime"]

    def edge(factor: str, unit: str = "", which: str = "the box's") -> str:
        at = f"{best[factor]:g}{unit}"
        return f"{at}, {which} edge" if factor in edges else at

    notes = [
        ("**Path length does not depend on the planner or its settings** over these flights at 250 iterations: "
         f"backward elimination removes every term (the model is the mean, {length['fit']['mean']:.2f} m; its verdict "
         f"is *{length['verdict']['trust']}*, which here means \"no factor matters\", not \"no answer\"): RRT*'s "
         "and BIT*'s rewiring buys nothing in 250 iterations.") if not kept else
        f"**Path length depends on {_and(kept)}** over these flights at 250 iterations.",
        f"**Runtime is the planner** (F = {runtime['planner']['f']:.0f} on {runtime['planner']['df']} df): "
        f"{PLANNER_NAMES[chosen]} plans about {ratio[0]:.0f} to {ratio[-1]:.0f} times faster than "
        f"{_and([PLANNER_NAMES[k] for k in others])} (the design runs' median plans); the planner x range row "
        f"({runtime['planner:range']['df']} df, p = {p2(runtime['planner:range']['p'])}) is RRTConnect planning "
        "faster with longer motions.",
        "**Success** depends on `range` and `goal_bias` for RRT* only: the planner x range and planner x goal_bias "
        f"rows ({success['planner:range']['df']} df each, p = {p2(success['planner:range']['p'])} and "
        f"{p2(success['planner:goal_bias']['p'])}) are where RRTConnect and BIT*, which solve every flight, are flat "
        "(their coefficients cancel the main effects'); RRT* needs long motions.",
        f"So: **{PLANNER_NAMES[chosen]}**, with the {'longest' if edges.get('range') == 'high' else 'chosen'} "
        f"`range` ({edge('range', ' m')}, which the report names: widen the range in the campaign file); the "
        f"`goal_bias` that tuned.yaml carries ({edge('goal_bias', which='the other')}) is where the "
        "model's common range x goal_bias term happens to put it and means nothing to RRTConnect, which does not "
        f"take the parameter. tuned.yaml holds `planner: {chosen}`: `rsm-tune plan experiments/workshop.yaml "
        "--params reports/ompl-planner-choice/tuned.yaml` plans with RRTConnect (and says on stderr that "
        "RRTConnect does not read `goal_bias`), and `rsm-tune export ... --to moveit` drops `goal_bias` for it "
        "with a warning (`--to ros2` or `json` keeps it), which says the same. The "
        f"{c['runs']} confirmation runs averaged {ms(conf['observed_mean'])} ms against {ms(conf['predicted'])} ms "
        f"predicted (PI {ms(conf['pi'][0])} to {ms(conf['pi'][1])} ms), {'within' if conf['pass'] else 'outside'} it, "
        "on an idle machine (the design runs' median plan: "
        + _and([f"{PLANNER_NAMES[k]}'s {ms(median[k])} ms" for k in [chosen, *others]])
        + "); the runtime's size is still a measurement of the day, and the ranking of the planners the robust "
          "part."]
    return "\n".join(bullet(n) for n in notes)


def warehouse_ccd_words() -> str:
    """The warehouse walkthrough's paragraph on its campaign: each model's fit and verdict, the confirmation,
    the optimum and its edges, and the held-out flights against APFA*'s defaults."""
    folder = "warehouse-ccd"
    a, o = report(folder, "analysis.json")["responses"], report(folder, "optimum.json")
    c, v, fs = report(folder, "confirmation.json")["responses"], report(folder, "validation.json"), factors(folder)
    fits = [f"{RESPONSE_WORDS.get(n, n)} (adjusted R² {r['fit']['adj_r2']:.2f}, predicted {r['fit']['pred_r2']:.2f}: "
            f"*{r['verdict']['trust']}*)" for n, r in a.items()]
    verdicts: dict[str, list[str]] = {}
    for n, r in c.items():
        said = ("within the prediction interval" if r["pass"] else
                "worse than predicted" if "worse" in r["verdict"] else
                r["verdict"].removeprefix("outside: ").replace("the PI", "the prediction interval"))
        verdicts.setdefault(said, []).append(RESPONSE_WORDS.get(n, n))
    confirmed = _and([f"{said} for {_and(ns)}" for said, ns in verdicts.items()])
    best = o["solutions"][0]
    gains = ", ".join(f"`{k}` {x:.3g}" + (f" {fs[k]['units']}" if fs[k].get("units") else "")
                      for k, x in best["factors_actual"].items())
    edges = o["verdict"].get("at_limits") or []
    where = (f"sits at {NUMBER_WORDS.get(len(edges), len(edges)).lower()} edge{'s' if len(edges) > 1 else ''} of the "
             "box" if edges else "lies inside the box")
    names = " and the `recentre` and `steepest` commands" if edges else ""
    d, gain = v["desirability"]["summary"], _vs(v["desirability"]["tests"])
    length = v["responses"]["path_length"]["summary"]
    better = gain["p_t"] < 0.05 and gain["mean_diff"] > 0
    close = 100 * (length["defaults"]["mean"] / length["A*"]["mean"] - 1)
    why = (": in this warehouse the flights are short and open, and APFA*'s defaults already fly within "
           f"{math.ceil(close * 10) / 10:.1f} % of A*'s length. That is the answer the validation exists to give."
           if not better else ".")
    return prose(
        f"The campaign ([reports/{folder}/](reports/{folder}/report.md), {len(runs_csv(folder))} runs) fits "
        f"{_and(fits)}. Its confirmation runs came out {confirmed}. Its optimum {where} ({gains}; D = "
        f"{best['desirability']['overall']:.3g}){', and the report names them' + names if edges else ''}. On the "
        f"{len(v['scenarios'])} held-out flights the tuned gains {'do better than' if better else 'do no better than'} "
        f"APFA*'s defaults (held-out D {d['tuned']['mean']:.3f} against {d['defaults']['mean']:.3f}, paired p "
        f"{p2(gain['p_t'])}; path length {length['tuned']['mean']:.2f} against {length['defaults']['mean']:.2f} m)"
        f"{why}")


def _arm_table(folder: str, arms: dict[str, str], columns: list[str], bold_best: bool) -> str:
    """Arms (name: label) of a comparison: the chosen columns' means, and the flights each solved; with
    ``bold_best`` the shortest mean length in bold."""
    data = report(folder, "comparison.json")
    m, n = data["metrics"], len(data["scenarios"])
    formats = {"length_m": ("length (m)", lambda v: f"{v:.2f}"), "runtime_s": ("runtime (ms)", ms),
               "expanded_nodes": ("expanded", lambda v: f"{v:,.0f}"),
               "min_clearance_m": ("min clearance (m)", lambda v: f"{v:.3f}"),
               "risk_points": ("risk points", lambda v: f"{v:.1f}")}
    bold = {"length_m": data["verdicts"]["length_m"]["best"]} if bold_best else {}
    rows = []
    for arm, label in arms.items():
        means = [m[c]["summary"].get(arm, {}).get("mean") for c in columns]
        cells = [_bold_if(formats[c][1](v), bold.get(c) == arm) if v is not None else "n/a"
                 for c, v in zip(columns, means)]
        solved = round((m["length_m"]["summary"].get(arm, {}).get("success_rate") or 0) * n)
        rows.append([label, *cells, str(solved)])
    headers = ["arm", *(formats[c][0] for c in columns), "flights solved"]
    return table(headers, "l" + "r" * (len(headers) - 1), rows)


def planners_suite_rrt() -> str:
    arms = {"A*": "A*", "APFA* tuned": "APFA* tuned (paper flight)", "RRTConnect": "RRTConnect",
            "RRT*": "RRT* (OMPL's defaults)", "RRT* tuned": "RRT* tuned (paper flight)"}
    return _arm_table("planners-suite", arms, ["length_m", "runtime_s", "min_clearance_m", "risk_points"],
                      bold_best=True)


def warehouse_planners() -> str:
    arms = {"A*": "A*", "APFA*": "APFA* (defaults)", "APFA* tuned": "APFA* tuned (warehouse)",
            "RRTConnect": "RRTConnect, 250 iterations", "RRT*": "RRT*, 250 iterations"}
    return _arm_table("warehouse-planners", arms, ["length_m", "runtime_s", "expanded_nodes", "min_clearance_m"],
                      bold_best=False)


ORDINALS = {2: "a half", 3: "a third", 4: "a quarter", 5: "a fifth", 6: "a sixth", 7: "a seventh", 8: "an eighth",
            9: "a ninth", 10: "a tenth", 11: "an eleventh", 12: "a twelfth"}


def _part(ratio: float) -> str:
    """A share in words: ``a seventh`` for 1/7 (to the nearest whole denominator), else a percentage."""
    whole = round(1 / ratio) if ratio > 0 else 0
    return ORDINALS.get(whole, f"{100 * ratio:.0f} %")


def warehouse_planners_words() -> str:
    """The warehouse comparison in words: APFA*'s length and time against A*'s, and the flights the sampling
    planners miss."""
    data = report("warehouse-planners", "comparison.json")
    m, n = data["metrics"], len(data["scenarios"])
    length = {a: s["mean"] for a, s in m["length_m"]["summary"].items()}
    time = {a: s["mean"] for a, s in m["runtime_s"]["summary"].items()}
    solved = {a: round(s["success_rate"] * n) for a, s in m["length_m"]["summary"].items()}
    apfa = ["APFA*", "APFA* tuned"]
    pcts = sorted(100 * (length[a] / length["A*"] - 1) for a in apfa)
    sampling = [a for a in data["arms"] if a not in ("A*", *apfa)]
    missed = [n - solved[a] for a in sampling]
    return prose(
        f"APFA* plans a path as long as A*'s ({pcts[0]:+.1f} to {pcts[1]:+.1f} %) in "
        f"{_part(time['APFA*'] / time['A*'])} of its time at its defaults and "
        f"{_part(time['APFA* tuned'] / time['A*'])} tuned. The sampling planners fly "
        "any-angle paths, shorter than the grid's (their means are over the flights each solved), but at 250 "
        f"iterations they miss {_and([str(k) for k in missed])} of the {n} flights.")


def traffic_planners_words() -> str:
    """The warehouse traffic comparison in words: each arm's least distance to the moving obstacles and its
    arrival, means over the flights, and the arms that met the traffic (a least distance under the UAV's
    radius) on a flight."""
    data = report("warehouse-dynamic-planners", "comparison.json")
    m, n = data["metrics"], len(data["scenarios"])
    near = {a: s["mean"] for a, s in m["min_dynamic_clearance_m"]["summary"].items()}
    arrival = {a: s["mean"] for a, s in m["arrival_s"]["summary"].items()}
    order = sorted(near, key=near.get)
    return prose(
        f"Over the {n} flights the least distance to the traffic averaged "
        + _and([f"{near[a]:.2f} m for {a}" for a in order])
        + f" (the UAV's radius is {_traffic_radius()} m); the arrivals averaged "
        + _and([f"{arrival[a]:.1f} s for {a}" for a in sorted(arrival, key=arrival.get)]) + ".")


TRAFFIC_WORDS = {"arrival_s": "arrival", "collisions": "collisions", "min_dynamic_clearance_m": "the least distance to "
                 "the traffic", "arrival_s_sd": "the arrival's spread across the traffic"}


def traffic_campaign_words() -> str:
    """The tuned receding-horizon campaign among the warehouse's traffic in words: its models and verdicts, the
    optimum and its edges, the confirmation, and the held-out flights against the baselines."""
    folder = "warehouse-dynamic"
    a, o = report(folder, "analysis.json")["responses"], report(folder, "optimum.json")
    c, v, fs = report(folder, "confirmation.json")["responses"], report(folder, "validation.json"), factors(folder)
    fits = [f"{TRAFFIC_WORDS[n]} (adjusted R² {r['fit']['adj_r2']:.3f}, predicted {r['fit']['pred_r2']:.3f})"
            for n, r in a.items() if n in TRAFFIC_WORDS]
    best = o["solutions"][0]["factors_actual"]
    gains = ", ".join(f"`{k}` {best[k]:.3g}" + (f" {fs[k]['units']}" if fs[k].get("units") else "")
                      for k in best if k not in ("speed_mps", "replan_every_s"))
    edges = [e["factor"] for e in o["verdict"].get("at_limits") or []]
    inside = all(r["pass"] for r in c.values())
    trusted = all(a[n]["verdict"]["trust"] == "use" for n in TRAFFIC_WORDS if n in a)
    r, d = v["responses"], v["desirability"]
    mean = {n: {pt: s["mean"] for pt, s in r[n]["summary"].items()} for n in ("arrival_s", "collisions")}
    dd = {pt: s["mean"] for pt, s in d["summary"].items()}
    others = [pt for pt in v["points"] if pt != "tuned"]
    said = {"defaults": "SIPP-APFA* told the traffic at 1 m/s (the target's defaults: the oracle)",
            "defaults receding": "APFA*'s default gains flown blind, replanning every second at 1 m/s",
            "centre": "the design centre", "A* receding": "receding A* replanning every second at 1 m/s"}
    called = any(t["p_t"] is not None and t["p_t"] < 0.05 for t in d["tests"])
    rows = [f"{said.get(pt, pt)} {mean['arrival_s'][pt]:.1f} s, {mean['collisions'][pt]:.2g} collisions a flight, "
            f"D {dd[pt]:.3f} (paired p {p2(_vs(d['tests'], pt)['p_t'])})" for pt in others]
    return prose(
        f"The campaign ([reports/{folder}/](reports/{folder}/report.md), {len(runs_csv(folder))} runs) fits "
        f"{_and(fits)}, {'every model one to use' if trusted else 'not every model one to use'}. Its optimum flies "
        f"at {best['speed_mps']:.3g} m/s and replans every {best['replan_every_s']:.3g} s, with {gains}"
        + (f"; {_and([f'`{e}`' for e in edges])} sit at an edge of the box" if edges else "")
        + (" (replanning more often than the box allows is the next thing to try, with `recentre`)"
           if "replan_every_s" in edges else "") + ". Its "
        f"confirmation runs came out {'within every prediction interval' if inside else 'outside an interval'}. "
        f"On the {len(v['scenarios'])} held-out flights (traffic at speeds no training run saw) the tuned point "
        f"arrived in {mean['arrival_s']['tuned']:.1f} s on average with {mean['collisions']['tuned']:.2g} collisions "
        f"a flight and held-out D {dd['tuned']:.3f}, against: " + "; ".join(rows) + "."
        + (f" No difference in D is significant at 0.05 over {len(v['scenarios'])} flights." if not called else ""))


def _traffic_radius() -> float:
    """The UAV radius of the traffic comparison's flights (experiments/warehouse_traffic.yaml's ``uav``)."""
    return yaml.safe_load((ROOT / "experiments" / "warehouse_traffic.yaml").read_text())["uav"]["radius"]


def _separated(tukey: list[dict]) -> list[tuple[str, str]]:
    return [(x["a"], x["b"]) for x in tukey if x["reject"]]


def _tukey_words(metric: dict, name: str) -> str:
    pairs = _separated(metric["tukey"])
    if not pairs:
        return f"no pair in {name}"
    froms: dict[str, list[str]] = {}
    for a, b in pairs:
        froms.setdefault(a, []).append(b)
    return f"in {name} " + "; ".join(f"{a} from {_and(bs)}" for a, bs in froms.items())


def suite_planners_words() -> str:
    """The suite walkthrough's reading of the planner comparison over random flights: who solves every flight,
    the blocked ANOVA of each metric with the tuned arms beside A*, and Tukey's HSD."""
    data = report("planners-suite", "comparison.json")
    m, n = data["metrics"], len(data["scenarios"])
    mean = {k: {a: s["mean"] for a, s in v["summary"].items()} for k, v in m.items()}
    solved = {a: round(s["success_rate"] * n) for a, s in m["length_m"]["summary"].items()}
    missed = [a for a in data["arms"] if solved[a] < n]
    tuned, robust = "APFA* tuned", "APFA* robust"

    def blocked(k: str) -> str:
        b = m[k]["blocked"]
        return f"F = {b['f']:.2f}, p = {p2(b['p'])}"

    def differ(k: str) -> str:
        return "the arms differ" if m[k]["blocked"]["p"] < 0.05 else "the arms do not differ by more than chance"

    misses = _and([f"{a} ({n - solved[a]} of the {n} flights without an exact solution within its budget)"
                   for a in missed])
    first = (f"Over the {n} random pairs of [reports/planners-suite/](reports/planners-suite/report.md), every "
             f"planner but {misses} reaches the goal on every flight." if missed else
             f"Over the {n} random pairs of [reports/planners-suite/](reports/planners-suite/report.md), every "
             "planner reaches the goal on every flight.")
    if "APF" not in missed:
        first += (" APF does so too now that free space is exact (before, 20 % of its flights ended in a local "
                  f"minimum), but it flies much longer paths ({mean['length_m']['APF']:.1f} m on average).")
    seps = [_tukey_words(m["length_m"], "length"), _tukey_words(m["min_clearance_m"], "clearance"),
            _tukey_words(m["runtime_s"], "runtime")]
    longer = sorted(100 * (mean["length_m"][a] / mean["length_m"]["A*"] - 1) for a in (tuned, robust))
    times = [mean["runtime_s"]["A*"] / mean["runtime_s"][a] for a in (tuned, robust)]
    risk = mean["risk_points"]
    heading = mean["total_yaw_change_deg"]
    clear = mean["min_clearance_m"]
    most = max(clear, key=clear.get)
    notes = [
        f"Length: {differ('length_m')} ({blocked('length_m')}; APF {mean['length_m']['APF']:.1f} m, RRT* "
        f"{mean['length_m']['RRT*']:.1f} m). A* averages {mean['length_m']['A*']:.2f} m, APFA* tuned for the paper's "
        f"flight {mean['length_m'][tuned]:.2f} m and APFA* tuned for the suite {mean['length_m'][robust]:.2f} m: on "
        f"unseen flights the tuned paths are {longer[0]:.1f} to {longer[1]:.1f} % longer than A*'s.",
        f"Runtime: the tuned arms plan {times[0]:.1f} and {times[1]:.1f} times faster "
        f"({ms(mean['runtime_s'][tuned])} and {ms(mean['runtime_s'][robust])} ms against "
        f"{ms(mean['runtime_s']['A*'])} ms; {blocked('runtime_s')}).",
        f"Risk points: the paper-tuned gains pass the safety distance at {risk[tuned]:.1f} waypoints a flight, A* and "
        f"the defaults at {risk['A*']:.1f} and {risk['APFA*']:.1f} ({blocked('risk_points').split(', ')[1]}, with "
        f"APF's {risk['APF']:.1f} the outlier: Tukey's HSD separates only APF from "
        f"{NUMBER_WORDS.get(len(_separated(m['risk_points']['tukey'])), 'some').lower()} arms).",
        f"Heading change: {heading[tuned]:.0f} and {heading[robust]:.0f} degrees for the tuned arms against A*'s "
        f"{heading['A*']:.0f} ({blocked('total_yaw_change_deg').split(', ')[1]}, APF's {heading['APF']:,.0f} the "
        "outlier).",
        f"Clearance: {'the paper-tuned gains keep' if most == tuned else f'{most} keeps'} the most of the "
        f"{NUMBER_WORDS.get(len(data['arms']), len(data['arms'])).lower()} arms ({clear[most]:.2f} against A*'s "
        f"{clear['A*']:.2f} m; {blocked('min_clearance_m')})."]
    return with_list(f"{first} Blocked on the scenario, over the {len(data['arms'])} arms (Tukey's HSD separates "
                     f"{_and(seps)}):", notes)


def suite_rrt_words() -> str:
    """The OMPL walkthrough's reading of the RRT* arms in the suite comparison."""
    data = report("planners-suite", "comparison.json")
    m, n = data["metrics"], len(data["scenarios"])
    mean = {k: {a: s["mean"] for a, s in v["summary"].items()} for k, v in m.items()}
    solved = {a: round(s["success_rate"] * n) for a, s in m["length_m"]["summary"].items()}
    shortest = min(mean["length_m"], key=mean["length_m"].get)
    least = min(mean["min_clearance_m"], key=mean["min_clearance_m"].get)
    b = m["length_m"]["blocked"]
    lost = solved["RRT*"] - solved["RRT* tuned"]
    rt = mean["runtime_s"]
    bought = ("bought no runtime as measured today" if rt["RRT* tuned"] >= rt["RRT*"] else "bought runtime")
    first = (f"{'RRT* at its defaults' if shortest == 'RRT*' else shortest} flies the shortest paths of every arm "
             f"(blocked on the flight, the arms {'differ' if b['p'] < 0.05 else 'do not differ by more than chance'}: "
             f"p = {p2(b['p'])}), {100 * (1 - mean['length_m'][shortest] / mean['length_m']['A*']):.0f} % shorter than "
             f"A*'s; tuning on one flight cost {NUMBER_WORDS.get(lost, lost).lower()} flight{'s' if lost != 1 else ''}"
             + (" and the least clearance of any arm" if least == "RRT* tuned" else "")
             + f", and here {bought} ({ms(rt['RRT* tuned'])} against {ms(rt['RRT*'])} ms).")
    return prose(first + " As for APFA*, tuning over a suite of flights (and a larger iteration budget as a factor) "
                 "is the remedy the campaign files make a one-line change.")


def ompl_anova() -> str:
    return anova("ompl-planner-choice", "runtime", mean_square=False, last="Lack of Fit")


PLANNER_NAMES = {"rrtconnect": "RRTConnect", "rrtstar": "RRT*", "bitstar": "BIT*", "informedrrtstar": "Informed RRT*",
                 "prmstar": "PRM*"}


def ompl_per_level() -> str:
    o = report("ompl-planner-choice", "optimum.json")
    best = o["solutions"][0]["factors_actual"]["planner"]
    rows = []
    for s in o["per_level"]:
        x, p = s["factors_actual"], s["predicted"]
        top = x["planner"] == best
        rows.append([_bold_if(PLANNER_NAMES.get(x["planner"], x["planner"]), top), f"{x['range']:.3g}",
                     f"{x['goal_bias']:.2g}", f"{p['path_length']['mean']:.2f} m",
                     f"{sig(p['runtime']['mean'] * 1e3, 3)} ms", f"{p['success']['mean']:.2f}",
                     _bold_if(f"{s['desirability']['overall']:.3f}", top)])
    return table(["planner", "best range (m)", "best goal_bias", "path length", "runtime", "success", "D"],
                 "lrrrrrr", rows)


def _at(point: dict) -> str:
    return ", ".join(f"{k} = {v if isinstance(v, str) else format(v, '.4g')}" for k, v in point.items())


def apfa_ccd_console() -> str:
    """`rsm-tune run experiments/apfa_ccd.yaml --fresh` and then again, as the console says it, from the
    report's files: each line made by the function `run` makes it with (rsm_tune.workflow, validation)."""
    from rsm_tune.stepcontext import _fit_line  # deferred: rsm_tune loads statsmodels, the tables do not
    from rsm_tune.validationresult import validation_line

    folder = "apfa-ccd"
    design = runs_csv(folder)
    statuses: dict[str, int] = {}
    for row in design:
        statuses[row["status"]] = statuses.get(row["status"], 0) + 1
    store = ", ".join(f"{k} {v}" for k, v in sorted(statuses.items()))
    o, c, v = (report(folder, f) for f in ("optimum.json", "confirmation.json", "validation.json"))
    heldout = len(v["points"]) * len(v["scenarios"])
    total = len(design) + c["runs"] + heldout
    fits = _fit_line(report(folder, "analysis.json")).split("; ")
    fits = "; ".join(fits[:2] + [fits[2].split(", ")[0] + ", ..."] if len(fits) > 2 else fits)
    edge = [e["factor"] for e in o["verdict"].get("at_limits", [])]
    best = o["solutions"][0]
    at_edge = f" (at a limit of the box: {', '.join(edge)}; see the report for the next step)" if edge else ""
    optimum = f"D = {best['desirability']['overall']:.4f} at {_at(best['factors_actual'])}{at_edge}"
    verdicts = ", ".join(f"{k} {r['verdict']}" for k, r in c["responses"].items())
    drawn = report(folder, "manifest.json")["steps"]["report"]["files"]
    n_report, n_figures = len(drawn), len([n for n in drawn if n.endswith(".png")])
    return "\n".join([
        "```",
        "$ rsm-tune run experiments/apfa_ccd.yaml --fresh",
        f"reports/{folder}: {total} run(s) executed now, 0 reused; store: {store}",
        f"  analysis.json: {fits}",
        f"  optimum.json: written: {optimum}",
        f"  confirmation.json: {c['runs']} run(s): {verdicts}",
        f"  validation.json: {heldout} run(s) on {len(v['scenarios'])} held-out flight(s) ({validation_line(v)})",
        "  tuned.yaml: written (with its confirmation)",
        f"  report.html, report.md: written ({n_report} files, {n_report} changed; {n_figures} figures redrawn, "
        "0 reused)",
        "$ rsm-tune run experiments/apfa_ccd.yaml",
        f"reports/{folder}: 0 run(s) executed now, {total} reused; store: {store}",
        f"  analysis.json: up to date ({fits.split(', ')[0]}, ...)",
        f"  optimum.json: up to date: {optimum}",
        "  ...",
        "```"])


def apfa_ccd_runtime_terms() -> str:
    """The walkthrough's sentence on the runtime model's terms beside the paper's (section 5: C, AC and AD)."""
    r = report("apfa-ccd", "analysis.json")["responses"]["runtime"]
    sym = symbols("apfa-ccd")
    kept = [f"{anova_label(row['source'], sym).split(':')[0]} (p {'<' if row['p'] < 1e-4 else '='} "
            f"{'0.0001' if row['p'] < 1e-4 else p2(row['p'])})" for row in r["anova"]
            if row["source"] in {t["term"] for t in r["terms"]}]
    ln = "ln T" if r["transform"] == "log" else "T"
    listed = ", ".join(kept[:-1]) + f" and {kept[-1]}" if len(kept) > 1 else "".join(kept)
    return f"For runtime the paper finds C, AC and AD; our {ln} model keeps {listed}."


RESPONSE_WORDS = {"path_length": "path length", "min_clearance_m": "clearance", "length_m": "length"}
NUMBER_WORDS = {0: "None", 1: "One", 2: "Two", 3: "Three", 4: "Four", 5: "Five", 6: "Six", 7: "Seven",
                8: "Eight", 9: "Nine", 10: "Ten"}


def apfa_ccd_verdicts() -> str:
    """The walkthrough's sentences on whether to trust each model, the optimum's edges and the held-out gain."""
    a, o = report("apfa-ccd", "analysis.json"), report("apfa-ccd", "optimum.json")
    said = []
    for i, (name, r) in enumerate(a["responses"].items()):
        reasons = r["verdict"]["reasons"]
        why = f", as {reasons[0].split(':')[0]}" if reasons else ""
        said.append(f"{RESPONSE_WORDS.get(name, name)}{' is' if i == 0 else ''} *{r['verdict']['trust']}*{why}")
    first = "Here " + "; ".join(said[:-1]) + f"; and {said[-1]}." if len(said) > 1 else f"Here {said[0]}."
    edges = o["verdict"].get("at_limits") or []
    n, k = len(edges), len(factors("apfa-ccd"))
    if edges:
        where = ", ".join(f"{e['factor']} {e['value']:g}" for e in edges)
        gains = f"{NUMBER_WORDS.get(n, n)} of the {NUMBER_WORDS.get(k, k).lower()} gains"
        box = (f"{gains} sit{'s' if n == 1 else ''} on the edge of the design box ({where}), so the optimum "
               "may lie outside it: the box names them and the next commands "
               "(`rsm-tune recentre DIR --at optimum`, `rsm-tune steepest DIR ...`)")
    else:
        box = "The optimum lies inside the design box"
    v = report("apfa-ccd", "validation.json")
    t = next(t for t in v["desirability"]["tests"] if t["against"] == "defaults")
    verdict = "is" if t["p_t"] < 0.05 else "is not"
    gain = (f"the held-out gain over the defaults ({signed(t['mean_diff'], 2, '-')} D on {t['n']} flights, paired "
            f"t-test p {p2(t['p_t'])}) {verdict} significant at 0.05")
    return f"{first} {box}, and it says that {gain}."


def planners_verdicts() -> str:
    """The comparison's verdicts on length, runtime, clearance and risk points, in a sentence."""
    data = report("planners", "comparison.json")
    v, m = data["verdicts"], data["metrics"]

    def best(metric: str, show) -> str:
        b, r = v[metric]["best"], v[metric]["runner_up"]
        return f"{b} ({show(v[metric]['value'])}; next {r}, {show(m[metric]['summary'][r]['mean'])})"

    return (f"By the report's verdicts the shortest path is {best('length_m', lambda x: f'{x:.2f} m')}, the fastest "
            f"plan {best('runtime_s', lambda x: f'{ms(x)} ms')}, the most clearance "
            f"{best('min_clearance_m', lambda x: f'{x:.3f} m')} and the fewest risk points "
            f"{best('risk_points', lambda x: f'{x:.0f}')}.")


def planners_anova_words() -> str:
    """The comparison's sentence on its one-way ANOVAs: which metrics do not vary within an arm (no F), and
    how many of the other arms runtime's Tukey HSD separates from A* (the largest of the p-values)."""
    m = report("planners", "comparison.json")["metrics"]
    flat = [RESPONSE_WORDS.get(k, k.replace("_", " ")) for k in ("length_m", "expanded_nodes")
            if m[k]["anova"]["f"] is None]
    r = m["runtime_s"]
    pairs = [x for x in r["tukey"] if REFERENCE_ARM in (x["a"], x["b"])]
    apart = [x for x in pairs if x["reject"]]
    p = max([r["anova"]["p"]] + [x["p_adj"] for x in apart])
    whom = "every other arm" if len(apart) == len(pairs) else f"{len(apart)} of the {len(pairs)} other arms"
    head = (_cap(" and ".join(flat)) + f" do{'es' if len(flat) == 1 else ''} not vary within an arm (the planners "
            "are deterministic), and the comparison says so instead of printing an infinite F; runtime does, and "
            if flat else "Runtime varies within an arm, and ")
    return prose(f"{head}its one-way ANOVA and Tukey HSD separate {REFERENCE_ARM} from {whom} (p {pvalue(p)}).")


#: the paper's peak altitudes (section 6) and A*'s runtime in this project before its exact geometry check
PAPER_PEAKS = {"APF": "12.984", "A*": "9", "APFA*": "11.453"}
ASTAR_BEFORE_MS = 27


def with_list(head: str, items: list[str]) -> str:
    """A paragraph and the list that follows it, a blank line between (the site's Markdown, unlike GitHub's,
    reads a list that follows a paragraph's last line as more of the paragraph)."""
    return prose(head) + "\n\n" + "\n".join(bullet(x) for x in items)


def bullet(text: str) -> str:
    """A list item wrapped as the pages' are (105 columns, continuation lines indented two)."""
    return textwrap.fill(text, 105, initial_indent="- ", subsequent_indent="  ", break_long_words=False,
                         break_on_hyphens=False)


def planners_beside_astar() -> str:
    """The walkthrough's paragraph on tuned APFA* against A* in the comparison, and its notes on A*'s runtime,
    clearance, expanded nodes and the peak altitudes beside the paper's."""
    m = {k: {arm: s["mean"] for arm, s in v["summary"].items()} for k, v in
         report("planners", "comparison.json")["metrics"].items()}
    tuned, astar = "APFA* tuned", REFERENCE_ARM
    run = report("planners", "comparison.json")["metrics"]["runtime_s"]["summary"][tuned]
    risk = m["risk_points"]
    times = m["runtime_s"][astar] / m["runtime_s"][tuned]
    fewer = risk[tuned] < risk[astar]
    text = (f"Tuned APFA* flies a {'shorter' if m['length_m'][tuned] < m['length_m'][astar] else 'longer'} path "
            f"than A* ({m['length_m'][tuned]:.2f} against {m['length_m'][astar]:.2f} m; the paper claims a shorter "
            f"one), keeps {'more' if m['min_clearance_m'][tuned] > m['min_clearance_m'][astar] else 'less'} "
            f"clearance ({m['min_clearance_m'][tuned]:.3f} against {m['min_clearance_m'][astar]:.3f} m) and plans "
            + (f"{times:.0f} times faster" if times >= 1 else f"{1 / times:.0f} times slower")
            + f" (runtime is a measurement: over its {run['n']} runs the tuned plan took {ms(run['mean'])} ms, SD "
            f"{ms(run['std'])} ms). It passes the safety distance at {'fewer' if fewer else 'more'} waypoints"
            f"{'' if fewer else ', though'}: {risk[tuned]:.0f} risk points against A*'s {risk[astar]:.0f} (APF "
            f"{risk['APF']:.0f}, APFA* at its defaults {risk['APFA*']:.0f}), as the report's verdicts say.")
    a_ms = m["runtime_s"][astar] * 1e3
    radius = yaml.safe_load((ROOT / "experiments" / "workshop.yaml").read_text())["uav"]["radius"]
    peaks = ", ".join(f"{arm} {m['max_altitude_m'][arm]:g} m" for arm in PAPER_PEAKS)
    paper = list(PAPER_PEAKS.values())
    notes = [
        f"A* is {'slower' if a_ms > ASTAR_BEFORE_MS else 'faster'} than before ({a_ms:.0f} against "
        f"{ASTAR_BEFORE_MS} ms) because it now checks every move near an obstacle against the true geometry.",
        "With exact free space every planner may pass closer to obstacles than before: the UAV radius is "
        f"{radius:g} m (the workshop's), and A*'s path keeps {m['min_clearance_m'][astar]:.3f} m.",
        "Our APF finds a short path on this map because its escape and wall-sliding rules get it out of the "
        "rack row.",
        f'"Nodes" differ in meaning: the paper counts path nodes; we count expanded nodes (A* expands '
        f"{m['expanded_nodes'][astar]:,.0f} grid cells; its path has {m['waypoints'][astar]:.0f} waypoints).",
        f"Peak altitudes: {peaks} (paper: {', '.join(paper[:-1])} and {paper[-1]} m)."]
    return with_list(text, notes)


def _vs(tests: list[dict], against: str = "defaults") -> dict:
    return next(t for t in tests if t["against"] == against)


def ccd_heldout_means() -> str:
    """The suite walkthrough's paragraph on the paper's campaign on its held-out flights: the means of tuned
    and defaults with their paired tests, every arm's held-out D, and the gap to the training flight."""
    v, best = report("apfa-ccd", "validation.json"), report("apfa-ccd", "optimum.json")["solutions"][0]
    r, d = v["responses"], v["desirability"]
    mean = {name: {p: s["mean"] for p, s in x["summary"].items()} for name, x in r.items()}
    length, runtime, clear = (_vs(r[n]["tests"]) for n in ("path_length", "runtime", "min_clearance_m"))
    gain = _vs(d["tests"])
    faster = mean["runtime"]["tuned"] < mean["runtime"]["defaults"]
    plan = ("plan them faster" if faster and runtime["p_t"] < 0.05 else
            "do not plan them significantly faster" if faster else "do not plan them faster")
    change = 100 * (mean["path_length"]["tuned"] / mean["path_length"]["defaults"] - 1)
    outside = [n for n, m in mean.items() if not best["predicted"][n]["pi"][0] <= m["tuned"]
               <= best["predicted"][n]["pi"][1]]
    lie = ("every prediction interval" if len(outside) == len(mean) else
           f"the prediction intervals of {', '.join(outside) or 'none of the responses'}")
    arms = list(d["summary"])
    ds = [f"{d['summary'][a]['mean']:.2f}" for a in arms]

    t_sig, w_sig = gain["p_t"] < 0.05, gain["p_wilcoxon"] < 0.05
    tests = (f"{'' if t_sig else 'not '}significant in the t-test and in the Wilcoxon test" if t_sig == w_sig else
             f"significant in the {'t-test' if t_sig else 'Wilcoxon test'} but not in the "
             f"{'Wilcoxon test' if t_sig else 't-test'}")

    return prose(
        f"**The paper's campaign, on {len(v['scenarios'])} held-out flights** (means; p from the paired t-test, then "
        f"Wilcoxon; not re-run with relative responses): length {mean['path_length']['tuned']:.2f} vs "
        f"{mean['path_length']['defaults']:.2f} m for tuned vs defaults ({change:+.1f} %, p {p2(length['p_t'])}, "
        f"{p2(length['p_wilcoxon'])}), runtime {ms(mean['runtime']['tuned'])} vs {ms(mean['runtime']['defaults'])} ms "
        f"(p {p2(runtime['p_t'])}), clearance {mean['min_clearance_m']['tuned']:.2f} vs "
        f"{mean['min_clearance_m']['defaults']:.2f} m (p {p2(clear['p_t'])}, {p2(clear['p_wilcoxon'])}); D "
        f"{', '.join(ds[:-1])} and {ds[-1]} for {', '.join(arms[:-1])} and {arms[-1]}. The gains tuned on one "
        f"flight keep "
        f"{'more' if clear['mean_diff'] > 0 else 'less'} clearance on new flights but {plan}; their held-out D gain "
        f"over the defaults, {interval(gain['mean_diff'], gain['ci95'], 3).replace(MINUS, '-')} (p {p2(gain['p_t'])}), "
        f"is {tests} (p "
        f"{p2(gain['p_wilcoxon'])}). The generalisation gap is large by construction: the model predicts the "
        f"training flight ({best['predicted']['path_length']['mean']:.1f} m), and the held-out flights are "
        f"{'shorter' if mean['path_length']['tuned'] < best['predicted']['path_length']['mean'] else 'longer'} "
        f"({mean['path_length']['tuned']:.1f} m on average), so the held-out means lie outside {lie}; that "
        "campaign's desirability keeps its absolute training limits, so on held-out flights its D mostly counts "
        "the flights whose clearance stays at 0.5 m or more.")


#: significant digits of each gain where the suite walkthrough quotes its optimum
ROBUST_DIGITS = {"k_att": 2, "k_rep": 3, "step": 2, "rho0": 2}
SUITE_WORDS = {"path_length_ratio": "path-length ratio", "runtime_ratio": "runtime ratio",
               "min_clearance_m": "clearance"}


def _suite_word(name: str) -> str:
    """``the runtime ratio``, ``the path-length ratio's SD``."""
    return f"the {SUITE_WORDS[name[:-3]]}'s SD" if name.endswith("_sd") else f"the {SUITE_WORDS[name]}"


def _and(items: list[str]) -> str:
    return ", ".join(items[:-1]) + f" and {items[-1]}" if len(items) > 1 else "".join(items)


def _three(v: float) -> str:
    """Three decimals, or three significant digits below 0.1 (0.0167 beside its interval's 0.0171)."""
    return f"{v:.3f}" if abs(v) >= 0.1 else sig(v, 3)


def _check_words(name: str, r: dict) -> str:
    """A confirmed response beside its interval: ``the runtime ratio (0.0516, within [0.0451, 0.0644])``,
    ``the path-length ratio comes out 1.022 (worse than its interval, [1.006, 1.018])``; a spread below its
    interval is steadier than predicted."""
    pi = f"[{_three(r['pi'][0])}, {_three(r['pi'][1])}]"
    if r["pass"]:
        return f"{_suite_word(name)} ({_three(r['observed_mean'])}, within {pi})"
    below = r["observed_mean"] < r["pi"][0]
    how = ("worse than its interval, " if "worse" in r["verdict"] else
           f"{'below' if below else 'above'} its interval ")
    note = ": steadier than predicted" if name.endswith("_sd") and below else ""
    return f"{_suite_word(name)} comes out {_three(r['observed_mean'])} ({how}{pi}{note})"


def robust_optimum() -> str:
    """The suite walkthrough's paragraph on the suite's optimum, its confirmation and its flights' spread."""
    folder = "apfa-ccd-robust"
    o, c, fs = report(folder, "optimum.json"), report(folder, "confirmation.json"), factors(folder)
    limits = {r["name"]: r for r in report(folder, "campaign.yaml")["responses"]}
    best = o["solutions"][0]
    gains = ", ".join(f"`{k}` {sig(v, ROBUST_DIGITS.get(k, 3))}" + (f" {fs[k]['units']}" if fs[k].get("units") else "")
                      for k, v in best["factors_actual"].items())
    edge = [e["factor"] for e in o["verdict"].get("at_limits") or []]
    where = (f"at a corner of the box in {_and([f'`{e}`' for e in edge])}" if len(edge) > 1 else
             f"at the edge of the box in `{edge[0]}`" if edge else "inside the box")
    pred = {k: v["mean"] for k, v in best["predicted"].items()}
    longer = 100 * (pred["path_length_ratio"] - 1)
    sd_limit = limits["path_length_ratio_sd"]["upper"]
    within = "within" if pred["path_length_ratio_sd"] <= sd_limit else "over"
    checks = c["responses"]
    passed = [_check_words(n, r) for n, r in checks.items() if r["pass"]]
    failed = [_check_words(n, r) for n, r in checks.items() if not r["pass"]]
    spread = c["scenario_spread"]
    length, clear = spread["path_length_ratio"], spread["min_clearance_m"]
    floor = limits["min_clearance_m"]["lower"]
    holds = "not for every flight" if clear["min"] < floor else "and on every flight"
    text = (f"The suite's optimum is {gains} (D = {best['desirability']['overall']:.3f}; {where}): predicted "
            f"{abs(longer):.1f} % {'longer' if longer >= 0 else 'shorter'} than A* and "
            f"{1 / pred['runtime_ratio']:.0f} times faster, with the path-length ratio's SD across flights at "
            f"{sig(pred['path_length_ratio_sd'], 2)} ({within} its {sd_limit:g} limit) and "
            f"{pred['min_clearance_m']:.2f} m of clearance. The confirmation passes for "
            f"{_and(passed) or 'none of the responses'}" + (f"; {_and(failed)}" if failed else "") +
            f". At that point the {len(length['per_scenario'])} flights fly {length['min']:.3f} to {length['max']:.3f} "
            f"times A*'s length and keep {clear['min']:.2f} to {clear['max']:.2f} m of clearance, so the {floor:g} m "
            f"constraint holds for the suite mean, {holds}: the report lists each scenario.")
    return prose(text)


def robust_heldout_words() -> str:
    """The suite walkthrough's paragraph on the suite's gains on their held-out flights: the gain in D over the
    defaults with its power, the ratios' means, the spread beside its model, and the flights each arm keeps
    within the clearance limit."""
    folder = "apfa-ccd-robust"
    v = report(folder, "validation.json")
    floor = next(r for r in report(folder, "campaign.yaml")["responses"] if r["name"] == "min_clearance_m")["lower"]
    r, d = v["responses"], v["desirability"]
    mean = {name: {p: s["mean"] for p, s in x["summary"].items()} for name, x in r.items()}
    gain, beats = _vs(d["tests"]), _vs(d["tests"], "A*")
    fast = _vs(r["runtime_ratio"]["tests"])
    n = gain["n"]
    tells = "a gain that" if gain["p_t"] < 0.05 else "no gain that"
    spread = v["spreads"]["path_length_ratio_sd"]
    kept = {p: sum(x >= floor for x in xs) for p, xs in r["min_clearance_m"]["per_scenario"].items()}
    rt, ln = mean["runtime_ratio"], mean["path_length_ratio"]
    faster = 100 * (1 - rt["tuned"] / rt["defaults"])
    d_words = "significant" if fast["p_t"] < 0.05 else "not significant"
    keep = (f"{kept['tuned']} of the {n} flights keep it with the tuned gains, {kept['defaults']} with the defaults"
            + (f" and the centre, {kept['A*']}" if kept["centre"] == kept["defaults"] else
               f", {kept['centre']} with the centre, {kept['A*']}") + " with A*")
    gap = spread["gap"]
    return prose(
        f"So the gains tuned for the suite gain {gain['mean_diff']:+.3f} in held-out desirability over APFA*'s "
        f"defaults, with a 95 % confidence interval from {signed(gain['ci95'][0], 3)} to {signed(gain['ci95'][1], 3)}: "
        f"{tells} {n} flights can tell from none (power {gain['power']:.2f}; 80 % power to find an effect this small "
        f"would take {gain['n_needed']:,} flights). They plan new flights {abs(faster):.0f} % "
        f"{'faster' if faster >= 0 else 'slower'} than the defaults relative to A* (interval "
        f"{signed(fast['ci95'][0], 3)} to {signed(fast['ci95'][1], 3)}, {d_words}) for paths "
        f"{abs(100 * (ln['tuned'] - ln['defaults'])):.1f} % {'longer' if ln['tuned'] >= ln['defaults'] else 'shorter'}"
        ", "
        f"and both plan them in {100 * rt['tuned']:.0f} and {100 * rt['defaults']:.0f} % of A*'s time for paths "
        f"{100 * (ln['tuned'] - 1):.1f} and {100 * (ln['defaults'] - 1):.1f} % longer. Against A* the tuned gains "
        f"{'win clearly' if beats['p_t'] < 0.05 and beats['mean_diff'] > 0 else 'do not win'} (D "
        f"{interval(beats['mean_diff'], beats['ci95'], 2)}, p {p2(beats['p_t'])}). Across the {n} flights the tuned "
        f"path-length ratio varies by SD {spread['sd']['tuned']:.3f} (the spread model predicts {gap['predicted']:.3f} "
        f"[{gap['pi'][0]:.3f}, {gap['pi'][1]:.3f}]) against {spread['sd']['defaults']:.3f} for the defaults. With the "
        "ratios, the length and time limits mean the same on every flight; what still makes held-out D coarse is "
        f"the clearance goal, a hard {floor:g} m limit per flight: {keep}, and a flight that breaks it has D 0. A* "
        f"itself flies at ratio 1 but its runtime ratio is {rt['A*']:.2f}, not 1: a ratio of two timings is a "
        "measurement, and the reference's run and A*'s baseline run are timed separately.")


def figures(*items: tuple[str, str, str]) -> str:
    """Image lines, each (caption, report folder, figure file) checked against the report's manifest."""
    lines = []
    for caption, folder, name in items:
        listed = {f for step in report(folder, "manifest.json")["steps"].values() for f in step.get("files", {})}
        if f"figures/{name}" not in listed or not (ROOT / "reports" / folder / "figures" / name).is_file():
            raise ReadmeError(f"reports/{folder}/figures/{name}: not among the report's figures (manifest.json)")
        lines.append(f"![{caption}](reports/{folder}/figures/{name})")
    return "\n".join(lines)



def features_heldout(folder: str) -> str:
    """A features campaign's held-out arms: each response's mean, the held-out D and on how many flights each
    limit held; then the tuned gains' paired tests against every other arm (with the TOST where there is one)."""
    v = report(folder, "validation.json")
    points = list(v["points"])
    names = list(v["responses"])
    limits = v.get("limits") or {}
    rows = []
    for p in points:
        cells = [sig(v["responses"][n]["summary"][p]["mean"], 4) for n in names]
        held = [f"{limits[n]['points'][p]['held']} of {limits[n]['points'][p]['of']}" for n in names
                if n in limits and p in limits[n]["points"] and n.startswith("min_clearance")]
        rows.append([p, *cells, f"{v['desirability']['summary'][p]['mean']:.3f}", *held])
    clearance = [n for n in names if n in limits and n.startswith("min_clearance")]
    headers = ["arm", *names, "held-out D", *(f"{n} within its limits" for n in clearance)]
    text = table(headers, "l" + "r" * (len(headers) - 1), rows)
    lines = []
    for t in v["desirability"]["tests"]:
        line = (f"- tuned − {t['against']}: D {interval(t['mean_diff'], t['ci95'], 3)}, paired t-test p "
                f"{p2(t['p_t'])}, Wilcoxon p {p2(t['p_wilcoxon'])}")
        tost = t.get("tost")
        if tost:
            line += (f"; equivalent within ±{tost['margin']:g} D: {'yes' if tost['equivalent'] else 'no'} "
                     f"(TOST p {p2(tost['p'])})")
        lines.append(line)
    return text + "\n\n" + "\n".join(lines)


FEATURES = ("apfa-ccd-features", "warehouse-ccd-features")  # the reference hall, the warehouse


def features_words() -> str:
    """The suite walkthrough's reading of the two features campaigns: where the clearance holds (the optimum's
    training flights, the held-out counts beside the averaged campaign's), whether the single tuned gains beat
    the defaults (with the TOST), and the schedule beside the single gains; from their optimum.json and
    validation.json, and the averaged campaign's (apfa-ccd-robust) validation.json."""
    hall, ware = FEATURES
    train = {b: report(b, "optimum.json")["flights"]["min_clearance_m"] for b in FEATURES}
    held = {b: {p: x["held"] for p, x in report(b, "validation.json")["limits"]["min_clearance_m"]["points"].items()}
            for b in FEATURES}
    tests = {b: report(b, "validation.json")["desirability"]["tests"] for b in FEATURES}
    floor = train[hall]["lower"]
    averaged = report("apfa-ccd-robust", "validation.json")
    flown = averaged["responses"]["min_clearance_m"]["per_scenario"]["tuned"]
    broke = sum(x < floor for x in flown)
    others = max(held[hall][p] for p in ("defaults", "centre", "A*"))
    more = "far more" if held[hall]["tuned"] >= others + 10 else "more" if held[hall]["tuned"] > others else "no more"
    n = _vs(tests[hall])["n"]
    kept = (f"keeps the predicted clearance at or above {floor:g} m on every training flight" if train[hall]["kept"]
            else f"keeps the predicted clearance at or above {floor:g} m on {train[hall]['held']} of "
                 f"{train[hall]['of']} training flights")
    spread = max(held[ware].values()) - min(held[ware].values())
    w = train[ware]
    where = ("In the warehouse the optimum keeps it on every training flight" if w["kept"] else
             "In the warehouse no gains in the box keep it on every training flight (optimum.json's `flights` names "
             f"the {'one' if len(w['broken']) == 1 else NUMBER_WORDS.get(len(w['broken']), len(w['broken'])).lower()}"
             " that breaks it and by how much)")
    first = (f"**Clearance now holds on {'most' if 2 * held[hall]['tuned'] > n else 'few'} flights in the hall.** "
             f"With `over: all` the optimum {kept}, and the tuned gains keep it on {more} held-out flights than the "
             f"defaults, the centre or A* (the averaged campaign's gains broke it on {broke} of {len(flown)}). "
             f"{where}, and the held-out counts of all arms are {'close' if spread <= 3 else 'far apart'}.")
    h, a, wd = _vs(tests[hall]), _vs(averaged["desirability"]["tests"]), _vs(tests[ware])
    beat = h["mean_diff"] > 0 and h["p_t"] < 0.05
    tost = wd.get("tost") or {}
    second = (f"**The single tuned gains {'beat' if beat else 'do not beat'} the defaults in the hall**"
              + (", now significantly" if beat else "")
              + f" (the averaged campaign's {a['mean_diff']:+.3f} {'was not' if a['p_t'] >= 0.05 else 'was too'}); "
              "in the warehouse the difference "
              + ("stays small and not significant" if wd["p_t"] >= 0.05 else "is significant")
              + (f", and the TOST does not show the two equivalent within ±{tost['margin']:g} D either: {wd['n']} "
                 "flights are too few to tell." if tost and not tost["equivalent"] and wd["p_t"] >= 0.05 else "."))
    sched = [_vs(tests[b], "scheduled") for b in FEATURES]
    if all(s["mean_diff"] > 0 for s in sched):
        sure = "not significantly" if all(s["p_t"] >= 0.05 for s in sched) else "significantly on one"
        third = ("**The schedule does not beat one set of gains.** On both buildings the scheduled arm's held-out D "
                 f"is below the single tuned gains' ({sure}: the tests above): the schedule's grid points sit on the "
                 "edges of the box and on the clearance limit, and its interpolated gains between them miss the "
                 "limit more often, as the toy above showed. The schedule is written (tuned.yaml, `rsm-tune "
                 "schedule`, the ROS 2 export) for a building where it pays; here the answer is to fly the single "
                 "gains.")
    else:
        third = ("**The schedule beats one set of gains on one building at least**: the tests above say where and by "
                 "how much.")
    return "\n".join(bullet(x) for x in (first, second, third))


def features_interactions(folder: str) -> str:
    """The significant gain x feature interactions of a features campaign's combined-array models."""
    n = report(folder, "analysis.json")["noise"]
    rows = [[i["response"], f"{i['control']} x {i['feature']}", f"{i['coef']:+.4g}", pvalue(i["p"])]
            for i in n["interactions"] if i.get("significant")]
    return table(["response", "gain x feature", "coefficient (coded)", "p"], "llrr", rows)

BLOCKS = {
    "readme-figure": lambda: figures(("The planner comparison's paths through the paper's workshop", "planners",
                                      "paths_3d.png")),
    "index-figure": lambda: figures(("The path length's response surface over k_rep and step, from the paper's "
                                     "campaign", "apfa-ccd", "path_length_surface_k_rep_step.png")),
    "apfa-ccd-console": apfa_ccd_console,
    "apfa-ccd-verdicts": lambda: prose(apfa_ccd_verdicts()),
    "apfa-ccd-anova": apfa_ccd_anova,
    "apfa-ccd-runtime-terms": lambda: prose(apfa_ccd_runtime_terms()),
    "apfa-ccd-figures": lambda: figures(
        ("path length over k_rep and step", "apfa-ccd", "path_length_surface_k_rep_step.png"),
        ("normal probability plot", "apfa-ccd", "path_length_normal_probability.png")),
    "apfa-ccd-fit": apfa_ccd_fit,
    "apfa-ccd-fit-words": apfa_ccd_fit_words,
    "apfa-ccd-claims": apfa_ccd_claims,
    "apfa-ccd-claims-words": apfa_ccd_claims_words,
    "planners-table7": planners_table7,
    "planners-verdicts": lambda: prose(planners_verdicts()),
    "planners-beside-astar": planners_beside_astar,
    "planners-anova-words": planners_anova_words,
    "ccd-heldout-means": ccd_heldout_means,
    "robust-optimum": robust_optimum,
    "robust-heldout-words": robust_heldout_words,
    "planners-figures": lambda: figures(("all planners in 3D", "planners", "paths_3d.png"),
                                        ("altitude profile", "planners", "altitude.png")),
    "robust-models": robust_models,
    "robust-heldout": robust_heldout,
    "tuners": tuners_table,
    "tuners-pairs": tuners_pairs,
    "tuners-words": tuners_words,
    "sequential-steepest": sequential_steepest,
    "sequential-beside-ccd": sequential_beside_ccd,
    "sequential-words": sequential_words,
    "sequential-curvature": sequential_curvature,
    "rrtstar-models": rrtstar_models,
    "rrtstar-optimum": rrtstar_optimum,
    "rrtstar-heldout": rrtstar_heldout,
    "planners-suite-rrt": planners_suite_rrt,
    "ompl-anova": ompl_anova,
    "ompl-per-level": ompl_per_level,
    "ompl-choice-words": ompl_choice_words,
    "warehouse-figures": lambda: figures(("The planners' paths on a held-out flight in the small warehouse",
                                          "warehouse-planners", "paths_3d.png")),
    "warehouse-planners": warehouse_planners,
    "warehouse-ccd-words": warehouse_ccd_words,
    "warehouse-planners-words": warehouse_planners_words,
    "traffic-planners-words": traffic_planners_words,
    "traffic-campaign-words": traffic_campaign_words,
    "suite-planners-words": suite_planners_words,
    "suite-rrt-words": suite_rrt_words,
    "features-apfa-heldout": lambda: features_heldout("apfa-ccd-features"),
    "features-apfa-interactions": lambda: features_interactions("apfa-ccd-features"),
    "features-warehouse-heldout": lambda: features_heldout("warehouse-ccd-features"),
    "features-warehouse-interactions": lambda: features_interactions("warehouse-ccd-features"),
    "features-words": features_words,
}


#: blocks that a benchmark writes from its own output (this tool leaves them as they are): name -> the command
WRITTEN_BY = {"benchmark-planners": "python benchmarks/planners.py --write-readme"}


# --- the pages -----------------------------------------------------------------------------------------

#: a line that Markdown would read as a list item, heading, quote or table row, not as a paragraph's words
NOT_PROSE = re.compile(r"^(\d+[.)]|[-+*>#|])(\s|$)", re.M)


def prose(text: str) -> str:
    """Generated sentences wrapped as the README's paragraphs are (105 columns or a little less, so that no
    line starts as a list item would; a code span may break)."""
    for width in range(105, 80, -1):
        out = textwrap.fill(text, width, break_long_words=False, break_on_hyphens=False)
        if not NOT_PROSE.search(out):
            return out
    raise ReadmeError(f"a generated sentence cannot be wrapped without a line that starts a list: {text[:60]}")


def _indent(text: str, indent: str) -> str:
    return "".join(indent + line if line.strip() else line for line in text.splitlines(keepends=True))


def pages(root: Path = ROOT) -> list[Path]:
    """The files whose blocks this tool keeps: README.md and every page of docs/ (in ``root``, the checkout
    unless a test gives a copy of them)."""
    return [root / README.name, *sorted((root / DOCS.name).glob("*.md"))]


def _name(path: Path, root: Path = ROOT) -> str:
    return path.relative_to(root).as_posix()


def blocks_in(text: str, where: str = "README.md") -> dict[str, str]:
    """Each generated block's current text in one file (its lines as they stand, indentation included)."""
    found: dict[str, str] = {}
    for m in BLOCK.finditer(text):
        if m["name"] in found:
            raise ReadmeError(f"{where}: block {m['name']} appears twice")
        found[m["name"]] = m["body"]
    opened = [n for kind, n in MARKER.findall(text) if kind == "generated"]
    unclosed = sorted(set(opened) - set(found))
    if unclosed:
        raise ReadmeError(f"{where}: block {unclosed[0]} has no '<!-- end: {unclosed[0]} -->' at its indentation")
    unknown = sorted(set(found) - set(BLOCKS) - set(WRITTEN_BY))
    if unknown:
        raise ReadmeError(f"{where}: block {unknown[0]} has no generator in tools/readme.py")
    return found


def blocks_of(texts: dict[str, str]) -> dict[str, str]:
    """Where each block stands among ``texts`` (a file's name: its text): a block once in all of them, every
    block of :data:`BLOCKS` somewhere."""
    where: dict[str, str] = {}
    for name, text in texts.items():
        for block in blocks_in(text, name):
            if block in where:
                raise ReadmeError(f"{name}: block {block} appears in {where[block]} too")
            where[block] = name
    missing = sorted(set(BLOCKS) - set(where))
    if missing:
        raise ReadmeError(f"{', '.join(texts)}: block {missing[0]} is missing (tools/readme.py makes it)")
    return where


#: a Markdown link's or image's target that is relative to the checkout (not a URL, an anchor or absolute)
RELATIVE = re.compile(r"\]\((?![a-z]+:|#|/)")


def relink(body: str, up: str) -> str:
    """A generated body's links (written from the checkout's root) as seen from a file ``up`` below it."""
    return RELATIVE.sub("](" + up, body) if up else body


def regenerate(text: str, up: str = "", where: str = "README.md") -> tuple[str, list[str]]:
    """A file with every block made from the reports, and the names of the blocks that changed; ``up`` is
    the way from the file's folder to the checkout's root (``../`` for docs/), for the links it makes."""
    blocks_in(text, where)
    changed: list[str] = []

    def made(m: re.Match) -> str:
        if m["name"] in WRITTEN_BY:
            return m[0]
        body = _indent(relink(BLOCKS[m["name"]]().rstrip("\n"), up) + "\n", m["indent"])
        if body != m["body"]:
            changed.append(m["name"])
        return f"{m['indent']}<!-- generated: {m['name']} -->\n{body}{m['indent']}<!-- end: {m['name']} -->"

    return BLOCK.sub(made, text), changed


def _up(path: Path, root: Path = ROOT) -> str:
    """``../`` once a folder between ``root`` and ``path``'s folder."""
    return "../" * len(path.parent.relative_to(root).parts)


def regenerate_all(root: Path = ROOT) -> dict[Path, tuple[str, str, list[str]]]:
    """Each page's (text, text made from the reports, blocks that changed); a :class:`ReadmeError` for a
    block missing from all of them, twice among them or broken."""
    texts = {path: path.read_text() for path in pages(root)}
    blocks_of({_name(path, root): text for path, text in texts.items()})
    return {path: (text, *regenerate(text, _up(path, root), _name(path, root))) for path, text in texts.items()}


def stale(root: Path = ROOT) -> list[str]:
    """One line for each block that differs from the reports (none when all match); a :class:`ReadmeError`
    as :func:`regenerate_all` raises (the MkDocs build calls this before it builds)."""
    return _differing(regenerate_all(root), root)


def _differing(made: dict[Path, tuple[str, str, list[str]]], root: Path) -> list[str]:
    return [f"{_name(path, root)}: block {name} differs from the reports (python tools/readme.py --write)"
            for path, (_, _, changed) in made.items() for name in changed]


def holding(name: str, root: Path = ROOT) -> Path:
    """The page (README.md or one of docs/) that holds block ``name``."""
    for path in pages(root):
        if f"<!-- generated: {name} -->" in path.read_text():
            return path
    raise ReadmeError(f"block {name} is in none of README.md and docs/*.md")


def write_block(text: str, name: str, body: str, where: str = "README.md") -> str:
    """``text`` (a page) with block ``name``'s lines replaced by ``body`` (at the block's indentation); a
    :class:`ReadmeError` when the block is not there once."""
    found = [m for m in BLOCK.finditer(text) if m["name"] == name]
    if len(found) != 1:
        raise ReadmeError(f"{where}: block {name} appears {len(found)} times (once expected: "
                          f"'<!-- generated: {name} -->' ... '<!-- end: {name} -->')")
    m = found[0]
    made = f"{m['indent']}<!-- generated: {name} -->\n{_indent(body.rstrip(chr(10)) + chr(10), m['indent'])}" \
           f"{m['indent']}<!-- end: {name} -->"
    return text[:m.start()] + made + text[m.end():]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="tools/readme.py", description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true", help="exit 1 naming each block that differs from the reports")
    mode.add_argument("--write", action="store_true", help="rewrite the blocks from the reports")
    ap.add_argument("--root", type=Path, default=ROOT, metavar="DIR",
                    help="the folder of the README.md and docs/ to keep (default: the checkout's; the reports "
                         "are always the checkout's)")
    args = ap.parse_args(argv)
    try:
        made = regenerate_all(args.root)
    except (ReadmeError, OSError, KeyError, ValueError, TypeError, StopIteration) as exc:
        kind = "" if isinstance(exc, (ReadmeError, OSError)) else f"{type(exc).__name__} "
        print(f"error: {kind}{exc}", file=sys.stderr)
        return 2
    if args.write:
        names = [name for _, _, changed in made.values() for name in changed]
        for path, (text, new, _) in made.items():
            if new != text:
                path.write_text(new)
        print(f"{len(made)} file(s): {len(names)} block(s) rewritten" + (f": {', '.join(names)}" if names else ""))
        return 0
    lines = _differing(made, args.root)
    for line in lines:
        print(line, file=sys.stderr)
    return 1 if lines else 0


if __name__ == "__main__":
    sys.exit(main())
