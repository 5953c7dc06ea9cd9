"""The examples of the README and docs/ run as written, and tools/readme.py keeps the blocks they quote from
the reports (in README.md and docs/*.md) made from the reports' JSON."""
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
DOCS = README.parent / "docs"


def test_the_notebook_example_runs_and_finds_the_optimum(capsys):
    text = (DOCS / "own-function.md").read_text()
    block = re.search(r"## In a notebook.*?```python\n(.*?)```", text, re.S).group(1)
    scope: dict = {}
    exec(compile(block, "docs/own-function.md", "exec"), scope)  # noqa: S102 - the page's own example
    fit, optimum, p = scope["fit"], scope["optimum"], scope["p"]
    assert fit.lack_of_fit is not None and fit.stats.adj_r2 > 0.9
    # the process's maximum, by hand: d/dtime = -(t - 86)/5 + 0.05 (T - 175) = 0,
    # d/dtemp = -(T - 176)/10 + 0.05 (t - 85) = 0
    A = np.array([[-1 / 5, 0.05], [0.05, -1 / 10]])
    b = np.array([-86 / 5 + 0.05 * 175, -176 / 10 + 0.05 * 85])
    t, T = np.linalg.solve(A, b)
    best = optimum.best.factors_actual
    assert best["time"] == pytest.approx(t, abs=0.6) and best["temp"] == pytest.approx(T, abs=0.9)
    assert isinstance(p.mean, float) and p.pi[0] < p.mean < p.pi[1]
    assert "Lack of Fit" in capsys.readouterr().out


def test_the_planner_example_runs_and_prints_what_the_readme_says(capsys, monkeypatch):
    """issue 24: the `planner.plan` example of Getting started, run from the checkout's root, plans the paper's
    flight with the committed tuned gains: the path joins the start to the goal, its length is the sum of its
    segments, and the first line it prints is the one the page quotes."""
    import yaml

    text = (DOCS / "getting-started.md").read_text()
    block = re.search(r"## The planner from Python.*?```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(README.parent)
    scope: dict = {}
    exec(compile(block, "docs/getting-started.md", "exec"), scope)  # noqa: S102 - the page's own example
    params, result = scope["params"], scope["result"]
    tuned = yaml.safe_load((README.parent / "reports" / "apfa-ccd" / "tuned.yaml").read_text())["params"]
    assert params == tuned and result.ok
    path = np.asarray(result.path)
    assert path[0].tolist() == [1, 2, 2] and path[-1].tolist() == [19, 28, 9]
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    assert result.metrics["length_m"] == pytest.approx(length, rel=1e-9)
    first = capsys.readouterr().out.splitlines()[0]
    assert first == f"ok {length:.3f} m {len(path)} waypoints"
    quoted = re.search(r"It prints `(.*?)`, then the summary", text).group(1)
    assert first == quoted


def _tool():
    """tools/readme.py, imported by path (tools/ is not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("readme_tool", README.parent / "tools" / "readme.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_table_quoted_from_a_report_matches_the_reports(capsys):
    """issue 34: every table and figure list the README quotes from a report is made from the report's JSON
    by tools/readme.py; after the reports are re-made, `python tools/readme.py --write` brings it back."""
    code = _tool().main(["--check"])
    assert code == 0, capsys.readouterr().err


def _table_rows(text: str, name: str) -> list[list[str]]:
    body = re.search(rf"<!-- generated: {name} -->\n(.*?)<!-- end: {name} -->", text, re.S).group(1)
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in body.splitlines()[2:]]


def test_the_planner_comparison_has_every_arm_with_its_runs_means():
    """issue 34: the README's comparison table left out "APFA* coarse", which the report ranks best on length.
    Every arm of the comparison is a row, its length the mean of its runs in runs.csv (read here with the
    csv module, not through comparison.json) and its time relative to A*'s mean runtime (for the arms whose
    runs.csv holds only today's 10 runs: the tuned arm's also holds the runs of its earlier optima)."""
    import csv

    runs = list(csv.DictReader(open(README.parent / "reports" / "planners" / "runs.csv", newline="")))
    arms = list(dict.fromkeys(r["arm"] for r in runs))
    assert "APFA* coarse" in arms and len(arms) == 5
    rows = {r[0]: r for r in _table_rows((DOCS / "walkthrough.md").read_text(), "planners-table7")}
    assert len(rows) == len(arms)
    astar = np.mean([float(r["runtime_s"]) for r in runs if r["arm"] == "A*"])
    for arm in arms:
        row = rows["APFA* (defaults)" if arm == "APFA*" else arm]
        length = np.mean([float(r["length_m"]) for r in runs if r["arm"] == arm])
        runtime = np.mean([float(r["runtime_s"]) for r in runs if r["arm"] == arm])
        assert row[4].strip("*") == f"{length:.2f} m"
        if arm != "A*" and sum(r["arm"] == arm for r in runs) == 10:
            assert f"({runtime / astar:.3f} x A*)" in row[5]
    # the paper's Table 7 stays beside ours where the paper has a value
    assert rows["A*"][1:4] == ["36.2 m", "7.75 s (1)", "27"] and rows["APFA* coarse"][1:4] == ["", "", ""]
    shortest = min(arms, key=lambda a: np.mean([float(r["length_m"]) for r in runs if r["arm"] == a]))
    assert rows["APFA* (defaults)" if shortest == "APFA*" else shortest][4].startswith("**")


def test_the_paragraph_on_tuned_apfa_against_a_star_quotes_the_runs():
    """issue 38: the walkthrough's sentences on tuned APFA* beside A* are made from the comparison (they said
    "54 times faster" when the report's runtimes gave 77): A*'s numbers and every arm's risk points as
    runs.csv has them (read here with the csv module; those arms' runs are all today's)."""
    import csv

    runs = list(csv.DictReader(open(README.parent / "reports" / "planners" / "runs.csv", newline="")))
    body = re.search(r"<!-- generated: planners-beside-astar -->\n(.*?)<!-- end", (DOCS / "walkthrough.md").read_text(),
                     re.S).group(1)
    words = " ".join(body.split())

    def mean(arm, column):
        return np.mean([float(r[column]) for r in runs if r["arm"] == arm])

    assert f"A* expands {mean('A*', 'expanded_nodes'):,.0f} grid cells; its path has " \
        f"{mean('A*', 'waypoints'):.0f} waypoints" in words
    assert f"A*'s path keeps {mean('A*', 'min_clearance_m'):.3f} m" in words
    assert f"(APF {mean('APF', 'risk_points'):.0f}, APFA* at its defaults {mean('APFA*', 'risk_points'):.0f})" in words
    assert f"{mean('A*', 'runtime_s') * 1e3:.0f} against 27 ms" in words


def test_the_paper_campaign_s_held_out_paragraph_is_its_stored_runs():
    """issue 38: the suite walkthrough's means and paired tests of the paper's campaign on its held-out flights,
    recomputed here from the runs in reports/apfa-ccd/runs.sqlite (sqlite3 and scipy, not validation.json):
    the latest run of the tuned arm (the store keeps an earlier optimum's runs too) and of the defaults on
    each flight."""
    import json
    import sqlite3

    from scipy import stats

    folder = README.parent / "reports" / "apfa-ccd"
    con = sqlite3.connect(f"file:{folder / 'runs.sqlite'}?mode=ro", uri=True)
    by = {"tuned": {}, "defaults": {}}
    for arm, scenario, responses in con.execute(
            "SELECT arm, scenario, responses FROM runs WHERE kind = 'validate' AND status = 'ok' AND arm IN "
            "('tuned', 'defaults') ORDER BY finished"):
        by[arm][scenario] = json.loads(responses)
    flights = sorted(by["defaults"])
    assert len(flights) == 50 and sorted(by["tuned"]) == flights
    words = " ".join(re.search(r"<!-- generated: ccd-heldout-means -->\n(.*?)<!-- end",
                               (DOCS / "suite.md").read_text(), re.S).group(1).split())

    def pair(name):
        return [np.array([by[arm][f][name] for f in flights]) for arm in ("tuned", "defaults")]

    length, clear = pair("path_length"), pair("min_clearance_m")
    lp, cp = stats.ttest_rel(*length).pvalue, stats.ttest_rel(*clear).pvalue
    cw = stats.wilcoxon(*clear).pvalue
    assert f"length {length[0].mean():.2f} vs {length[1].mean():.2f} m for tuned vs defaults" in words
    assert f"({100 * (length[0].mean() / length[1].mean() - 1):+.1f} %, p {_tool().p2(lp)}," in words
    assert f"clearance {clear[0].mean():.2f} vs {clear[1].mean():.2f} m (p {_tool().p2(cp)}, {_tool().p2(cw)})" \
        in words


def test_the_suite_optimum_s_flights_are_its_confirmation_runs_over_a_star_s():
    """issue 38: the suite walkthrough's spread of the confirmed optimum over its 12 flights, recomputed from
    reports/apfa-ccd-robust/runs.sqlite: each flight's latest confirmation run over A*'s reference run."""
    import json
    import sqlite3

    con = sqlite3.connect(f"file:{README.parent / 'reports' / 'apfa-ccd-robust' / 'runs.sqlite'}?mode=ro", uri=True)
    confirm, reference = {}, {}
    for kind, scenario, responses in con.execute("SELECT kind, scenario, responses FROM runs WHERE status = 'ok' "
                                                  "AND kind IN ('confirm', 'reference') ORDER BY finished"):
        (confirm if kind == "confirm" else reference)[scenario] = json.loads(responses)
    assert len(confirm) == 12
    ratio = [confirm[s]["path_length"] / reference[s]["path_length"] for s in confirm]
    clearance = [confirm[s]["min_clearance_m"] for s in confirm]
    words = " ".join(re.search(r"<!-- generated: robust-optimum -->\n(.*?)<!-- end", (DOCS / "suite.md").read_text(),
                               re.S).group(1).split())
    assert f"the 12 flights fly {min(ratio):.3f} to {max(ratio):.3f} times A*'s length and keep " \
        f"{min(clearance):.2f} to {max(clearance):.2f} m of clearance" in words
    assert ("not for every flight" in words) == (min(clearance) < 0.5)


def _heldout_runs(folder: str) -> dict:
    """reports/FOLDER/runs.sqlite's held-out and reference runs: arm (or "reference") -> flight -> responses, each
    arm's latest run on each flight."""
    import json
    import sqlite3

    con = sqlite3.connect(f"file:{README.parent / 'reports' / folder / 'runs.sqlite'}?mode=ro", uri=True)
    runs: dict = {}
    for kind, arm, scenario, responses in con.execute(
            "SELECT kind, arm, scenario, responses FROM runs WHERE status = 'ok' AND kind IN ('validate', "
            "'reference') ORDER BY finished"):
        runs.setdefault("reference" if kind == "reference" else arm, {})[scenario] = json.loads(responses)
    con.close()
    return runs


def test_the_suite_s_held_out_flights_within_the_clearance_limit_are_counted_from_the_runs():
    """issue 38: how many of the 50 held-out flights each arm flies at 0.5 m of clearance or more, as the
    suite walkthrough says it, counted from reports/apfa-ccd-robust/runs.sqlite (each arm's latest run on
    each flight), and the tuned path-length ratio's SD across them (numpy, ddof 1) over A*'s reference."""
    runs = _heldout_runs("apfa-ccd-robust")
    flights = sorted(runs["defaults"])
    assert len(flights) == 50
    kept = {arm: sum(runs[arm][f]["min_clearance_m"] >= 0.5 for f in flights) for arm in ("tuned", "defaults", "A*")}
    sd = np.std([runs["tuned"][f]["path_length"] / runs["reference"][f]["path_length"] for f in flights], ddof=1)
    words = " ".join(re.search(r"<!-- generated: robust-heldout-words -->\n(.*?)<!-- end",
                               (DOCS / "suite.md").read_text(), re.S).group(1).split())
    assert f"{kept['tuned']} of the 50 flights keep it with the tuned gains, {kept['defaults']} with the defaults" \
        in words and f"{kept['A*']} with A*" in words
    assert f"the tuned path-length ratio varies by SD {sd:.3f}" in words


def test_the_features_campaigns_clearance_counts_are_their_held_out_runs():
    """issue 38: the suite walkthrough's reading of the two features campaigns, made from their validation.json,
    against their stores: in the hall the tuned gains keep the clearance limit (0.5 to 5 m) on at least ten
    more held-out flights than any other single arm ("far more"), the averaged campaign's tuned gains broke it
    on the number of flights said, and in the warehouse every arm's count is within three of the others'."""
    def kept(folder: str) -> dict:
        runs = _heldout_runs(folder)
        return {arm: sum(0.5 <= r["min_clearance_m"] <= 5 for r in runs[arm].values())
                for arm in ("tuned", "defaults", "centre", "A*", "scheduled") if arm in runs}

    hall, warehouse = kept("apfa-ccd-features"), kept("warehouse-ccd-features")
    averaged = _heldout_runs("apfa-ccd-robust")["tuned"]
    broke = sum(r["min_clearance_m"] < 0.5 for r in averaged.values())
    words = _block_words("suite.md", "features-words")
    assert hall["tuned"] >= max(hall[a] for a in ("defaults", "centre", "A*")) + 10 and "keep it on far more" in words
    assert f"the averaged campaign's gains broke it on {broke} of {len(averaged)})" in words
    assert max(warehouse.values()) - min(warehouse.values()) <= 3 and "counts of all arms are close" in words


def test_the_screen_s_curvature_is_montgomery_s_single_df_ss_of_its_runs():
    """issue 38: the sequential walkthrough's curvature sentence, by hand from the screen's runs.csv:
    SS_curvature = n_F n_C (mean_F - mean_C)^2 / (n_F + n_C) (Montgomery, Design and Analysis of Experiments,
    section 6.8), the centre runs' mean and the corners' range."""
    import csv

    rows = list(csv.DictReader(open(README.parent / "reports" / "apfa-sequential" / "runs.csv", newline="")))
    coded = [c for c in rows[0] if c.endswith("_coded")]
    corners = [float(r["path_length"]) for r in rows if all(abs(float(r[c])) == 1 for c in coded)]
    centre = [float(r["path_length"]) for r in rows if all(float(r[c]) == 0 for c in coded)]
    assert len(corners) == 8 and len(centre) == 4
    ss = len(corners) * len(centre) * (np.mean(corners) - np.mean(centre)) ** 2 / (len(corners) + len(centre))
    words = " ".join(re.search(r"<!-- generated: sequential-curvature -->\n(.*?)<!-- end",
                               (DOCS / "sequential.md").read_text(), re.S).group(1).split())
    assert f"the centre runs' path ({np.mean(centre):.2f} m)" in words
    assert f"({min(corners):.2f} to {max(corners):.2f} m), SS_curvature {ss:.2f}" in words


def test_the_tuners_paragraph_names_every_pair_a_paired_t_test_separates():
    """issue 38: the tuner walkthrough said "only the GP surrogate loses by more than chance" while TPE lost
    to SMAC3 (p 0.023). Each method's per-flight held-out D (tuners.json's per-seed values, averaged over
    seeds) paired with scipy: every pair below 0.05 is said, and no other."""
    import itertools
    import json

    from scipy import stats

    methods = json.loads((README.parent / "reports" / "tuners" / "tuners.json").read_text())["methods"]
    per_flight = {m: np.mean(v["heldout"]["desirability"], axis=0) for m, v in methods.items()}
    words = " ".join(re.search(r"<!-- generated: tuners-words -->\n(.*?)<!-- end", (DOCS / "tuners.md").read_text(),
                               re.S).group(1).split())
    tool = _tool()
    lost: dict = {}
    for a, b in itertools.combinations(per_flight, 2):
        p = stats.ttest_rel(per_flight[a], per_flight[b]).pvalue
        if p < 0.05:
            winner, loser = (a, b) if per_flight[a].mean() > per_flight[b].mean() else (b, a)
            lost.setdefault(loser, []).append(tool.TUNER_WORDS[winner])
    assert lost
    for loser, winners in lost.items():
        said = re.search(rf"{re.escape(tool._cap(tool.TUNER_WORDS[loser]))} loses? by more than chance, to (.*?) \(p",
                         words)
        assert said and sorted(re.split(r", | and ", said.group(1))) == sorted(winners), loser
    assert len(re.findall(r"loses? by more than chance", words)) == len(lost)


def test_the_rrt_star_held_out_flights_solved_are_counted_from_the_runs():
    """issue 38: how many of the 50 held-out flights each RRT* arm solves, as the OMPL walkthrough says it,
    counted from reports/rrtstar-ccd/runs.sqlite (each arm's latest run on each flight)."""
    import json
    import sqlite3

    con = sqlite3.connect(f"file:{README.parent / 'reports' / 'rrtstar-ccd' / 'runs.sqlite'}?mode=ro", uri=True)
    runs: dict = {}
    for arm, scenario, responses in con.execute("SELECT arm, scenario, responses FROM runs WHERE kind = 'validate' "
                                                "AND status = 'ok' ORDER BY finished"):
        runs.setdefault(arm, {})[scenario] = json.loads(responses)
    solved = {arm: sum(r["success"] == 1 for r in flights.values()) for arm, flights in runs.items()}
    assert all(len(flights) == 50 for flights in runs.values())
    words = " ".join(re.search(r"<!-- generated: rrtstar-heldout -->\n(.*?)<!-- end", (DOCS / "ompl.md").read_text(),
                               re.S).group(1).split())
    assert f"{solved['tuned']} of 50 flights against {solved['defaults']} (p" in words
    assert f"which solves {solved['RRTConnect']} of the 50" in words


def test_the_planner_choice_s_median_plans_are_its_design_runs():
    """issue 38: the planner-choice walkthrough's median plan of each planner and how many times faster the
    chosen one plans, from reports/ompl-planner-choice/runs.csv by the statistics module."""
    import csv
    import statistics

    rows = list(csv.DictReader(open(README.parent / "reports" / "ompl-planner-choice" / "runs.csv", newline="")))
    median = {k: statistics.median(float(r["runtime"]) * 1e3 for r in rows if r["planner"] == k and r["runtime"])
              for k in ("rrtconnect", "bitstar", "rrtstar")}
    words = " ".join(re.search(r"<!-- generated: ompl-choice-words -->\n(.*?)<!-- end", (DOCS / "ompl.md").read_text(),
                               re.S).group(1).split())
    assert f"RRTConnect's {median['rrtconnect']:.2f} ms, BIT*'s {median['bitstar']:.2f} ms and RRT*'s " \
        f"{median['rrtstar']:.2f} ms" in words
    fast = sorted(median[k] / median["rrtconnect"] for k in ("bitstar", "rrtstar"))
    assert f"RRTConnect plans about {fast[0]:.0f} to {fast[1]:.0f} times faster" in words


def test_the_warehouse_campaign_s_held_out_lengths_are_its_runs():
    """issue 38: the warehouse walkthrough's held-out path lengths (tuned and defaults) and the runs it counts,
    from reports/warehouse-ccd/runs.sqlite and runs.csv (each arm's latest run on each flight)."""
    import csv
    import json
    import sqlite3

    folder = README.parent / "reports" / "warehouse-ccd"
    con = sqlite3.connect(f"file:{folder / 'runs.sqlite'}?mode=ro", uri=True)
    runs: dict = {}
    for arm, scenario, responses in con.execute("SELECT arm, scenario, responses FROM runs WHERE kind = 'validate' "
                                                "AND status = 'ok' ORDER BY finished"):
        runs.setdefault(arm, {})[scenario] = json.loads(responses)["path_length"]
    words = " ".join(re.search(r"<!-- generated: warehouse-ccd-words -->\n(.*?)<!-- end",
                               (DOCS / "own-building.md").read_text(), re.S).group(1).split())
    design = list(csv.DictReader(open(folder / "runs.csv", newline="")))
    assert f"report.md), {len(design)} runs) fits" in words
    assert f"path length {np.mean(list(runs['tuned'].values())):.2f} against " \
        f"{np.mean(list(runs['defaults'].values())):.2f} m" in words


def test_the_suite_comparison_s_sentences_quote_its_runs():
    """issue 38: the suite and OMPL walkthroughs' sentences on the planner comparison over 20 random flights
    (their runtime F and the tuned arms' speed-up had moved since they were typed), for the arms whose
    runs.csv holds only today's 20 runs, by the csv module: A*'s, APF's and RRT*'s means."""
    import csv

    rows = list(csv.DictReader(open(README.parent / "reports" / "planners-suite" / "runs.csv", newline="")))

    def mean(arm, column):
        values = [float(r[column]) for r in rows if r["arm"] == arm]
        assert len(values) == 20
        return np.mean(values)

    suite = " ".join(re.search(r"<!-- generated: suite-planners-words -->\n(.*?)<!-- end",
                               (DOCS / "suite.md").read_text(), re.S).group(1).split())
    assert f"APF {mean('APF', 'length_m'):.1f} m, RRT* {mean('RRT*', 'length_m'):.1f} m). A* averages " \
        f"{mean('A*', 'length_m'):.2f} m" in suite
    assert f"against A*'s {mean('A*', 'total_yaw_change_deg'):.0f}" in suite
    assert f"against {mean('A*', 'runtime_s') * 1e3:.1f} ms" in suite
    ompl = " ".join(re.search(r"<!-- generated: suite-rrt-words -->\n(.*?)<!-- end", (DOCS / "ompl.md").read_text(),
                              re.S).group(1).split())
    assert f"{100 * (1 - mean('RRT*', 'length_m') / mean('A*', 'length_m')):.0f} % shorter than A*'s" in ompl


def _block_words(page: str, name: str) -> str:
    """A generated block's text in docs/PAGE, on one line."""
    return " ".join(re.search(rf"<!-- generated: {name} -->\n(.*?)<!-- end", (DOCS / page).read_text(),
                              re.S).group(1).split())


def test_the_paper_s_stated_effects_are_weighed_by_the_models_refitted_from_the_runs():
    """issue 38: the sentences under the walkthrough's claims table (how many of the paper's eight stated
    effects agree in sign, the attraction's runtime effect) are made from analysis.json; here the two models
    are refitted by least squares on runs.csv's coded columns (ln T for runtime), each claim of the campaign
    file predicted from them, and its sign and percentage set against the sentences."""
    import pandas as pd
    import yaml

    runs = pd.read_csv(README.parent / "reports" / "apfa-ccd" / "runs.csv")
    spec = yaml.safe_load((README.parent / "experiments" / "apfa_ccd.yaml").read_text())
    names = ["k_att", "k_rep", "step", "rho0"]
    lo, hi = runs[names].min(), runs[names].max()
    analysis = _tool().report("apfa-ccd", "analysis.json")["responses"]

    def columns(coded: dict, terms: list[str]) -> list[float]:  # "1", "k_rep", "k_rep:step", "step^2"
        return [np.prod([coded[f.split("^")[0]] ** (2 if f.endswith("^2") else 1) for f in term.split(":")])
                if term != "Intercept" else 1.0 for term in terms]

    def model(response: str):
        terms = [t["term"] for t in analysis[response]["terms"]]
        y = np.log(runs[response]) if response == "runtime" else runs[response]
        X = np.array([columns({f: runs[f + "_coded"][i] for f in names}, terms) for i in range(len(runs))])
        b = np.linalg.lstsq(X, y, rcond=None)[0]
        back = np.exp if response == "runtime" else (lambda v: v)
        return lambda point: back(float(np.dot(columns({f: (point.get(f, (lo[f] + hi[f]) / 2) - (lo[f] + hi[f]) / 2)
                                                        / ((hi[f] - lo[f]) / 2) for f in names}, terms), b)))

    models = {r: model(r) for r in ("path_length", "runtime")}
    changes = []
    for c in spec["claims"]:
        y_from, y_to = (models[c["response"]]({**c["at"], c["factor"]: c[end]}) for end in ("from", "to"))
        changes.append(100 * (y_to - y_from) / abs(y_from))
    agree = [i for i, (c, v) in enumerate(zip(spec["claims"], changes)) if round(v, 9) and np.sign(v) == np.sign(
        c["change_pct"])]
    words = _block_words("walkthrough.md", "apfa-ccd-claims-words")
    assert len(agree) == 1 and words.startswith("One of eight agrees in sign")
    c = spec["claims"][agree[0]]
    assert f"the effect of `{c['factor']}` on {c['response']} ({changes[agree[0]]:+.1f} %" in words
    att = [v for c, v in zip(spec["claims"], changes) if c["factor"] == "k_att" and c["response"] == "runtime"]
    assert f"(runtime {att[0]:+.0f} %)" in words and round(att[0]) == round(att[1])


def test_the_comparison_s_runtime_anova_and_tukey_are_scipy_s_on_its_runs():
    """issue 38: the walkthrough's sentence on the comparison's one-way ANOVAs, made from comparison.json, against
    scipy's on runs.csv's current runs: length and expanded nodes the same in every run of an arm, runtime's F
    test and Tukey's HSD of A* against every other arm each below 0.0001."""
    import csv

    from scipy import stats

    rows = [r for r in csv.DictReader(open(README.parent / "reports" / "planners" / "runs.csv", newline=""))
            if r["status"] == "ok"]  # the current runs (a tuned arm's earlier ones are "superseded")
    arms = sorted({r["arm"] for r in rows})
    by = {k: [[float(r[k]) for r in rows if r["arm"] == a] for a in arms] for k in ("length_m", "expanded_nodes",
                                                                                    "runtime_s")}
    words = _block_words("walkthrough.md", "planners-anova-words")
    assert all(np.ptp(v) == 0 for k in ("length_m", "expanded_nodes") for v in by[k])
    assert words.startswith("Length and expanded nodes do not vary within an arm")
    p_anova = stats.f_oneway(*by["runtime_s"]).pvalue
    hsd = stats.tukey_hsd(*by["runtime_s"]).pvalue[arms.index("A*")]
    p = max([p_anova] + [hsd[j] for j in range(len(arms)) if arms[j] != "A*"])
    assert p < 1e-4 and "separate A* from every other arm (p < 0.0001)." in words


def _copy(tmp_path) -> list[Path]:
    """README.md and docs/*.md copied to tmp_path (docs/ beside the README, as in the checkout)."""
    (tmp_path / "docs").mkdir()
    paths = [Path(shutil.copy(README, tmp_path / "README.md"))]
    return paths + [Path(shutil.copy(p, tmp_path / "docs" / p.name)) for p in sorted(DOCS.glob("*.md"))]


def _pages(paths: list[Path]) -> list[str]:
    return ["--root", str(paths[0].parent)]


def test_check_names_the_block_that_differs_and_write_mends_it(tmp_path, capsys):
    tool = _tool()
    paths = _copy(tmp_path)
    page = tmp_path / "docs" / "walkthrough.md"
    text = page.read_text()
    page.write_text(text.replace("| APFA* coarse |", "| APFA* coarse (typed) |", 1))
    assert tool.main(["--check", *_pages(paths)]) == 1
    err = capsys.readouterr().err
    assert "docs/walkthrough.md: block planners-table7 differs" in err
    assert err.count("differs") == 1
    assert tool.main(["--write", *_pages(paths)]) == 0
    assert page.read_text() == text
    assert tool.main(["--check", *_pages(paths)]) == 0


def test_a_figure_block_links_from_the_file_that_holds_it(tmp_path):
    """issue 38: a figure list made from the checkout's root reads ``reports/...`` in README.md and
    ``../reports/...`` in docs/ (right on GitHub from either; the site's hook maps the second back)."""
    tool = _tool()
    text = "<!-- generated: readme-figure -->\n<!-- end: readme-figure -->\n"
    made, changed = tool.regenerate(text)
    assert changed == ["readme-figure"] and "](reports/planners/figures/paths_3d.png)" in made
    made, _ = tool.regenerate(text, "../")
    assert "](../reports/planners/figures/paths_3d.png)" in made
    assert tool.relink("[a](x.md) [b](https://e.org) [c](#here) ![d](reports/f.png)", "../") == \
        "[a](../x.md) [b](https://e.org) [c](#here) ![d](../reports/f.png)"
    assert tool._up(README) == "" and tool._up(DOCS / "index.md") == "../"
    paths = _copy(tmp_path)
    assert tool._up(paths[1], tmp_path) == "../" and tool.main(["--check", *_pages(paths)]) == 0


def test_a_block_moves_with_its_text_but_stands_once(tmp_path, capsys):
    """issue 38: a block may stand in any page; the same block in two pages is exit 2 naming both."""
    tool = _tool()
    paths = _copy(tmp_path)
    block = re.search(r"<!-- generated: tuners -->\n.*?<!-- end: tuners -->\n", (DOCS / "tuners.md").read_text(),
                      re.S).group(0)
    tests_page = tmp_path / "docs" / "tests.md"
    tests_page.write_text(tests_page.read_text() + "\n" + block)
    assert tool.main(["--check", *_pages(paths)]) == 2
    err = capsys.readouterr().err
    assert "block tuners appears in" in err and "tuners.md" in err and "tests.md" in err
    tuners = tmp_path / "docs" / "tuners.md"
    tuners.write_text(tuners.read_text().replace(block, "", 1))
    assert tool.main(["--check", *_pages(paths)]) == 0


@pytest.mark.parametrize("page, edit, said", [
    ("tuners.md", lambda t: t.replace("<!-- end: tuners -->", "", 1), "block tuners has no '<!-- end: tuners -->'"),
    ("ompl.md", lambda t: t.replace("<!-- generated: ompl-anova -->", "<!-- generated: nosuch -->", 1)
     .replace("<!-- end: ompl-anova -->", "<!-- end: nosuch -->", 1), "block nosuch has no generator"),
    ("ompl.md", lambda t: re.sub(r"<!-- generated: rrtstar-models -->.*?<!-- end: rrtstar-models -->\n", "", t,
                                 flags=re.S), "block rrtstar-models is missing"),
])
def test_a_broken_or_missing_block_is_exit_2_naming_it(tmp_path, capsys, page, edit, said):
    paths = _copy(tmp_path)
    path = tmp_path / "docs" / page
    assert "<!-- generated: " + said.split()[1] + " -->" in path.read_text() or "nosuch" in said
    path.write_text(edit(path.read_text()))
    assert _tool().main(["--check", *_pages(paths)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and said in err and err.count("\n") == 1


def test_number_formats_by_hand():
    tool = _tool()
    assert [tool.sig(v, 3) for v in (0.00089, 11.54, 0.6, 3.575)] == ["0.000890", "11.5", "0.600", "3.58"]
    assert [tool.p2(p) for p in (0.010010, 0.1066, 0.2, 0.0021, 3e-5)] == ["0.010", "0.11", "0.20", "0.0021",
                                                                          "< 0.0001"]
    assert tool.pvalue(0.0259, bold=True) == "**0.0259**" and tool.pvalue(0.0859, bold=True) == "0.0859"
    sym = {"k_att": "A", "k_rep": "B", "step": "C"}
    assert [tool.anova_label(t, sym) for t in ("k_rep", "step:k_rep", "step^2", "Residual")] == [
        "B: k_rep", "BC", "C\u00b2", "Residual"]
    # a method whose runs failed has no value (issue 34: not 0.0), a seedless one no SD
    assert tool._pm({"mean": None, "sd": None, "n": 0}, 3) == "n/a" and tool._pm(None, 3) == "n/a"
    assert tool._pm({"mean": 0.5638, "sd": None, "n": 1}, 3) == "0.564"
    assert tool._pm({"mean": 0.24882, "sd": 0.12806, "n": 5}, 3) == "0.249 ± 0.128"
    assert tool.interval(-0.0998, [-0.2533, 0.0538], 3) == "\u22120.100 [\u22120.253, +0.054]"


def test_a_block_a_benchmark_writes_is_left_to_it_and_replaced_whole(tmp_path, monkeypatch):
    """issue 39: the planner benchmark that docs/benchmarks.md quotes is the output of
    `benchmarks/planners.py --write-readme`, which replaces the benchmark-planners block's lines (and nothing
    else) in the page that holds it; tools/readme.py's --check and --write leave that block as it stands."""
    tool = _tool()
    assert tool.holding("benchmark-planners") == DOCS / "benchmarks.md"
    text = (DOCS / "benchmarks.md").read_text()
    assert text.count("<!-- generated: benchmark-planners -->") == 1
    new = tool.write_block(text, "benchmark-planners", "```\nline one\n  line two\n```")
    before, _, rest = text.partition("<!-- generated: benchmark-planners -->\n")
    _, _, after = rest.partition("<!-- end: benchmark-planners -->")
    assert new == before + "<!-- generated: benchmark-planners -->\n```\nline one\n  line two\n```\n" \
        "<!-- end: benchmark-planners -->" + after
    copy = tmp_path / "README.md"
    kept = ("intro\n<!-- generated: benchmark-planners -->\n```\nrun output\n```\n"
            "<!-- end: benchmark-planners -->\nend\n")
    copy.write_text(kept)
    monkeypatch.setattr(tool, "BLOCKS", {})  # only this block: --write and --check leave it as it is
    assert tool.main(["--write", "--root", str(tmp_path)]) == 0
    assert copy.read_text() == kept
    assert tool.main(["--check", "--root", str(tmp_path)]) == 0
    with pytest.raises(tool.ReadmeError, match="benchmark-planners appears 0 times"):
        tool.write_block(text.replace("generated: benchmark-planners", "generated: other"), "benchmark-planners", "")


def test_the_traffic_comparison_s_words_are_its_runs():
    """issue 40: the planners page's reading of the warehouse traffic comparison, each arm's mean least
    distance to the moving obstacles and mean arrival, from reports/warehouse-dynamic-planners/runs.csv (numpy),
    the UAV radius from the workshop file."""
    import csv

    import yaml

    rows = list(csv.DictReader(open(README.parent / "reports" / "warehouse-dynamic-planners" / "runs.csv",
                                    newline="")))
    assert rows and all(r["status"] == "ok" for r in rows)
    words = _block_words("planners.md", "traffic-planners-words")
    flights = {r["scenario"] for r in rows}
    assert f"Over the {len(flights)} flights" in words
    for arm in {r["arm"] for r in rows}:
        mine = [r for r in rows if r["arm"] == arm]
        near = np.mean([float(r["min_dynamic_clearance_m"]) for r in mine])
        arrival = np.mean([float(r["arrival_s"]) for r in mine])
        assert f"{near:.2f} m for {arm}" in words and f"{arrival:.1f} s for {arm}" in words
    radius = yaml.safe_load((README.parent / "experiments" / "warehouse_traffic.yaml").read_text())["uav"]["radius"]
    assert f"the UAV's radius is {radius} m" in words


def test_the_traffic_campaign_s_held_out_flights_are_its_runs():
    """issue 40: the tuned traffic campaign's sentences (docs/planners.md) quote its held-out arrivals and
    collisions a flight, each point's mean over the held-out runs in reports/warehouse-dynamic/runs.sqlite (the
    latest ok run of each point on each flight), and its design runs from runs.csv."""
    import csv
    import json
    import sqlite3

    folder = README.parent / "reports" / "warehouse-dynamic"
    con = sqlite3.connect(f"file:{folder / 'runs.sqlite'}?mode=ro", uri=True)
    runs: dict = {}
    for arm, scenario, responses in con.execute("SELECT arm, scenario, responses FROM runs WHERE kind = 'validate' "
                                                "AND status = 'ok' ORDER BY finished"):
        runs.setdefault(arm, {})[scenario] = json.loads(responses)
    con.close()
    words = " ".join(re.search(r"<!-- generated: traffic-campaign-words -->\n(.*?)<!-- end",
                               (DOCS / "planners.md").read_text(), re.S).group(1).split())
    assert f"report.md), {len(list(csv.DictReader(open(folder / 'runs.csv', newline=''))))} runs) fits" in words
    assert len(runs) == 5 and all(len(flights) == 4 for flights in runs.values())

    def mean(arm, name):
        return np.mean([r[name] for r in runs[arm].values()])

    assert f"the tuned point arrived in {mean('tuned', 'arrival_s'):.1f} s on average with " \
        f"{mean('tuned', 'collisions'):.2g} collisions a flight" in words
    for arm in ("defaults", "centre", "defaults receding", "A* receding"):
        assert f" {mean(arm, 'arrival_s'):.1f} s, {mean(arm, 'collisions'):.2g} collisions a flight, D " in words


def test_the_tuners_pairs_are_adjusted_by_holm_as_statsmodels_adjusts_them():
    """Each pair's t-test p (scipy, on the per-flight D averaged over seeds) and its Holm-adjusted p
    (statsmodels' multipletests) as the pairs table and the paragraph after it give them."""
    import itertools
    import json

    from scipy import stats
    from statsmodels.stats.multitest import multipletests

    methods = json.loads((README.parent / "reports" / "tuners" / "tuners.json").read_text())["methods"]
    per_flight = {m: np.mean(v["heldout"]["desirability"], axis=0) for m, v in methods.items()}
    pairs = list(itertools.combinations(per_flight, 2))
    ps = [stats.ttest_rel(per_flight[a], per_flight[b]).pvalue for a, b in pairs]
    adjusted = multipletests(ps, method="holm")[1]
    tool = _tool()
    block = re.search(r"<!-- generated: tuners-pairs -->\n(.*?)<!-- end", (DOCS / "tuners.md").read_text(),
                      re.S).group(1)
    rows = {tuple(r[0].split(" − ")): r for r in
            ([c.strip() for c in line.strip("|").split("|")] for line in block.splitlines()[2:])}
    for (a, b), p, h in zip(pairs, ps, adjusted):
        assert rows[(a, b)][3] == tool.p2(p) and rows[(a, b)][4] == tool.p2(h), (a, b)
    words = " ".join(re.search(r"<!-- generated: tuners-words -->\n(.*?)<!-- end", (DOCS / "tuners.md").read_text(),
                               re.S).group(1).split())
    if (adjusted < 0.05).any():
        assert "stay below 0.05" in words
    else:
        assert f"the {len(pairs)} pairs leave none below 0.05 after Holm's adjustment" in words
        assert f"becomes {tool.p2(adjusted[int(np.argmin(ps))])})" in words
    assert tool.holm([0.01, 0.04, 0.03, 0.5]) == pytest.approx(list(multipletests([0.01, 0.04, 0.03, 0.5],
                                                                                  method="holm")[1]))
