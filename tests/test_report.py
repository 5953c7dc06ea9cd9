"""Campaign reports: every section and figure, escaping, and the `report` command."""
import json
import math
import multiprocessing as mp
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli

pytestmark = pytest.mark.figures  # the report's figures are what these tests look at


@pytest.fixture(autouse=True)
def _close_figures():
    """The figure tests read artists from figures they never save: close them, or the worker that runs
    them keeps every one open (matplotlib warns past 20)."""
    yield
    import matplotlib.pyplot as plt

    plt.close("all")

HOSTILE = '<script>alert("x")</script>'


@pytest.fixture(scope="module")
def campaign_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    path = toy_campaign(tmp, name="c.yaml", description=f"a campaign called {HOSTILE}",
                        responses=[{"name": "out", "goal": "maximize", "units": "<b>m</b>"},
                                   {"name": "other", "goal": "minimize"}],
                        confirm={"runs": 2}, analysis={"reduce": "backward"})
    proc = run_cli("run", path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    return tmp / "out"


def test_every_section_and_figure(campaign_dir):
    html = (campaign_dir / "report.html").read_text()
    md = (campaign_dir / "report.md").read_text()
    for heading in ("1. Campaign", "2. Design in run order", "3. Models", "4. Optimisation", "Confirmation"):
        assert heading in html and heading in md
    assert html.count('class="anova"') == 2 and "Lack of Fit" in html and "Pure Error" in html
    imgs = re.findall(r'<img src="([^"]+)"', html) + re.findall(r'<a href="([^"]+)">static image</a>', html)
    md_imgs = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert sorted(imgs) == sorted(md_imgs)
    kinds = ["normal_probability", "residuals_vs_predicted", "residuals_vs_run", "predicted_vs_actual", "Box-Cox",
             "Cooks_distance", "perturbation", "surface_x_y", "contour_x_y"]
    for resp in ("out", "other"):
        for k in kinds:
            assert f"figures/{resp}_{k}.png" in imgs, (resp, k)
    assert "figures/desirability_out.png" in imgs and "figures/desirability_overall.png" in imgs
    for rel in imgs:
        data = (campaign_dir / rel).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, rel
    assert "figures/overlay_x_y.png" in imgs and "figures/pareto_front.png" in imgs
    bundle = re.sub(r"<script>.*?</script>", "", html, flags=re.S)  # plotly.js names its own sites
    assert "http://" not in bundle and "https://" not in bundle  # offline


def test_the_models_section_shows_the_fit_summary_grouped_anova_and_eigenvectors(campaign_dir):
    """Issue 27: each response's fit summary, grouped ANOVA, eigenvectors and Box-Cox line, as analysis.json
    stores them."""
    import json
    stored = json.loads((campaign_dir / "analysis.json").read_text())["responses"]["out"]
    html = (campaign_dir / "report.html").read_text()
    md = (campaign_dir / "report.md").read_text()
    for text in (html, md):
        assert text.count("Fit summary") == 2 and text.count("Grouped ANOVA") == 2
        assert "quadratic vs 2fi" in text and "Pure quadratic" in text and "Eigenvalues and eigenvectors" in text
        assert "Box-Cox: best lambda" in text
    v = stored["stationary_point"]["eigenvectors"][0]
    assert f"along ({v[0]:.4g}, {v[1]:.4g})" in md
    assert 'class="anova grouped"' in html


def test_the_design_s_evaluation_is_stored_and_reported(campaign_dir):
    """Issue 26: `run` writes evaluation.json beside the report, and the report shows its df, SE, VIF, power,
    efficiencies, leverage, FDS figure and warnings; the numbers again from numpy on the runs (the toy's
    rotatable CCD: 4 corners, 4 axial points at sqrt(2), 5 centre runs, the quadratic model)."""
    import csv

    import numpy as np
    from scipy import stats
    ev = json.loads((campaign_dir / "evaluation.json").read_text())
    rows = sorted(csv.DictReader(open(campaign_dir / "runs.csv")), key=lambda r: int(r["run_order"]))
    Z = np.array([[float(r["x_coded"]), float(r["y_coded"])] for r in rows])
    a, b = Z.T
    X = np.column_stack([np.ones(len(Z)), a, b, a * b, a ** 2, b ** 2])
    C = np.linalg.inv(X.T @ X)
    assert ev["terms"] == ["Intercept", "x", "y", "x:y", "x^2", "y^2"] and ev["runs"] == 13
    assert ev["df"] == {"model": 5, "residual": 7, "pure_error": 4, "lack_of_fit": 3}
    assert ev["leverage"] == pytest.approx(list(np.einsum("ij,jk,ik->i", X, C, X)), abs=1e-12)
    assert ev["d_efficiency"] == pytest.approx(100 * np.linalg.det(X.T @ X) ** (1 / 6) / 13, rel=1e-10)
    lam = (2.0 / 2) ** 2 / C[1, 1]  # ratio 2 over a main effect's span of 2
    assert ev["power"]["x"]["2"] == pytest.approx(stats.ncf.sf(stats.f.ppf(0.95, 1, 7), 1, 7, lam), rel=1e-9)
    html = (campaign_dir / "report.html").read_text()
    md = (campaign_dir / "report.md").read_text()
    for text in (html, md):
        assert "Evaluation of the design (before its runs)" in text
        assert "Degrees of freedom: model 5, residual 7, lack of fit 3, pure error 4." in text
        assert f"D {ev['d_efficiency']:.4g} %" in text and f"{100 * ev['power']['x']['2']:.3g} %" in text
        assert f"{np.sqrt(C[4, 4]):.4g}" in text and "figures/fraction_of_design_space.png" in text
        assert "by run, in run order: " + ", ".join(f"{h:.3g}" for h in ev["leverage"]) in text
    assert (campaign_dir / "figures" / "fraction_of_design_space.png").read_bytes()[:4] == b"\x89PNG"


def test_hostile_names_are_escaped(campaign_dir):
    html = (campaign_dir / "report.html").read_text()
    assert HOSTILE not in html and "&lt;script&gt;" in html
    assert "<b>m</b>" not in html and "&lt;b&gt;m&lt;/b&gt;" in html
    md = (campaign_dir / "report.md").read_text()
    assert "<script>" not in md


def _toy_truth(X, Y):
    """tests/toy_targets.py's quad, which the toy campaign's quadratic models fit exactly."""
    import numpy as np

    return {"out": 10 - (X - 0.5) ** 2 - 2 * (Y + 0.25) ** 2 + 0.5 * X * Y, "other": X + Y + 0 * np.asarray(Y)}


def _stored(folder):
    return (json.loads((folder / "analysis.json").read_text()), json.loads((folder / "optimum.json").read_text()))


def test_the_overlay_shades_where_every_goal_s_limits_are_met(campaign_dir):
    """Issue 27: the overlay plot's region is where the models' predictions on a grid, computed here, meet every
    goal's limits (out maximize: at least its lower limit; other minimize: at most its upper)."""
    import numpy as np

    from rsm_tune.factors import Factor
    from rsm_tune.report import goalplots

    analysis, optimum = _stored(campaign_dir)
    assert all(r["fit"]["r2"] > 1 - 1e-9 for r in analysis["responses"].values())  # the toy's own functions
    factors = [Factor("x", -1, 1), Factor("y", -1, 1)]
    ref = np.array([optimum["solutions"][0]["factors_coded"][n] for n in "xy"])
    radius = optimum["region"]["radius"]
    A, B, ok, _ = goalplots.feasible_region(analysis["responses"], optimum["goals"], factors, 0, 1, ref, radius, 61)
    u = np.linspace(-radius, radius, 61)
    X, Y = np.meshgrid(u, u)
    truth, g = _toy_truth(X, Y), optimum["goals"]
    margin = np.minimum(truth["out"] - g["out"]["lower"], g["other"]["upper"] - truth["other"])
    sure = np.abs(margin) > 1e-9  # away from a limit, where rounding cannot decide
    assert np.array_equal(ok[sure], (margin >= 0)[sure]) and 0 < ok.mean() < 1
    assert np.allclose(A, X) and np.allclose(B, Y)
    fig = goalplots.overlay(analysis["responses"], g, factors, 0, 1, ref, radius)
    assert {"every limit met", "out maximize limit", "other minimize limit", "optimum",
            "optimisation region"} <= set(_legend_texts(fig))
    html, md = (campaign_dir / "report.html").read_text(), (campaign_dir / "report.md").read_text()
    for text in (html, md):
        assert "figures/overlay_x_y.png" in text and "figures/pareto_front.png" in text
        assert "Graphical optimisation and the Pareto front" in text


def test_the_pareto_figure_draws_optimum_json_s_front(campaign_dir):
    import numpy as np

    from rsm_tune.report import goalplots

    _, optimum = _stored(campaign_dir)
    ax = goalplots.pareto_plot(optimum, {"out": "<b>m</b>"}).axes[0]
    xs, ys = ax.lines[0].get_data()
    assert np.allclose(xs, [p["responses"]["out"] for p in optimum["pareto"]])
    assert np.allclose(ys, [p["responses"]["other"] for p in optimum["pareto"]])
    best = optimum["solutions"][0]["predicted"]
    assert ax.lines[1].get_data()[0][0] == best["out"]["mean"] and ax.lines[1].get_data()[1][0] == best["other"]["mean"]


def _plotly_figures(html: str) -> list[dict]:
    return [json.loads(s) for s in re.findall(r'<script type="application/json" class="plotly-figure">(.*?)</script>',
                                              html)]


def test_the_html_surfaces_are_interactive_with_plotly_beside_the_figures(campaign_dir):
    """Issue 27: with plotly installed, each surface of the HTML report is a plotly figure of the models'
    predictions (the toy's functions, computed here); plotly.js is one file of the report's folder (the same
    blob in git for every report, and the page works offline) and nothing is fetched from elsewhere."""
    import numpy as np

    pytest.importorskip("plotly")
    from plotly.offline import get_plotlyjs

    html = (campaign_dir / "report.html").read_text()
    assert (campaign_dir / "figures" / "plotly.min.js").read_text() == get_plotlyjs()
    assert re.findall(r'<script src="([^"]*)"', html) == ["figures/plotly.min.js"]
    assert "http://" not in html and "https://" not in html
    figures = _plotly_figures(html)
    assert len(figures) == 2  # out and other over x and y
    for fig in figures:
        surface = fig["data"][0]
        X, Y = np.meshgrid(surface["x"], surface["y"])
        truth = _toy_truth(X, Y)[surface["name"]]
        assert np.allclose(np.array(surface["z"], float), truth, rtol=1e-5, atol=1e-9)
        assert fig["data"][1]["name"] == "optimum"
    assert "\\u003cb\\u003em\\u003c/b\\u003e" in html  # the units' markup, escaped inside the script


def test_without_plotly_the_surfaces_stay_static_pngs(campaign_dir, monkeypatch):
    from rsm_tune.campaignfolder import load_stored_campaign
    from rsm_tune.report import interactive
    from rsm_tune.store import Store

    render = sys.modules["rsm_tune.report.render"]  # the module (the package exports its function render)

    monkeypatch.setattr(interactive, "plotly_js", lambda: None)
    # the figures' names suffice here
    monkeypatch.setattr(render._Figures, "draw", lambda self, *a, meanwhile=dict, **k: ({}, meanwhile()))
    analysis, optimum = _stored(campaign_dir)
    with Store(campaign_dir) as store:
        files = render.render(load_stored_campaign(campaign_dir).frozen, store.frame(), campaign_dir, analysis, optimum)
    html = files["report.html"]
    assert not _plotly_figures(html) and "<script" not in html
    assert '<img src="figures/out_surface_x_y.png"' in html


def _logged_draw(task):
    """The report's figure drawing, each figure's name appended to the file $FIGURES_DRAWN first (in whichever
    process draws it: the forked workers inherit the variable and this function)."""
    with open(os.environ["FIGURES_DRAWN"], "a") as fh:
        fh.write(task[0] + "\n")
    return _RENDER_DRAW(task)


_RENDER_DRAW = None


def _drawn(log: Path) -> list[str]:
    names = log.read_text().split() if log.exists() else []
    log.unlink(missing_ok=True)
    return sorted(names)


def test_a_goal_change_redraws_only_that_response_s_figures(tmp_path, monkeypatch):
    """issue 39 item 1: each figure has its own inputs hash in the manifest; `optimize --goal` of one response
    redraws its desirability figure and the two that draw every goal (the overall desirability, the overlay),
    nothing else; a manifest without per-figure hashes (rsm-tune 0.4's) redraws every figure once; `report
    --force` every figure, to the same bytes."""
    global _RENDER_DRAW
    import importlib

    figuretasks = importlib.import_module("rsm_tune.report.figuretasks")  # where the report's figures are drawn
    _RENDER_DRAW = figuretasks._draw
    monkeypatch.setattr(figuretasks, "_draw", _logged_draw)
    log = tmp_path / "drawn.txt"
    monkeypatch.setenv("FIGURES_DRAWN", str(log))
    # other's goal is a range that the model meets over the whole box: the optimum stays where it is, to the bit
    path = toy_campaign(tmp_path, name="c.yaml", responses=[{"name": "out", "goal": "maximize"},
                                                             {"name": "other", "goal": "in_range", "lower": -10,
                                                              "upper": 10}])
    assert run_cli("run", path, "--quiet").returncode == 0
    out = tmp_path / "out"
    every = _drawn(log)
    pngs = sorted(f"figures/{p.name}" for p in (out / "figures").glob("*.png"))
    assert every == pngs and len(every) == 23  # 9 a response, the 2 ramps, overall, overlay, the FDS
    before = {n: (out / n).read_bytes() for n in pngs}
    optimum = json.loads((out / "optimum.json").read_text())["solutions"][0]["factors_coded"]
    recorded = json.loads((out / "manifest.json").read_text())["steps"]["report"]["figures"]
    assert sorted(recorded) == pngs

    proc = run_cli("optimize", out, "--goal", "other=range:-20:20")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "optimum.json").read_text())["solutions"][0]["factors_coded"] == optimum
    changed = ["figures/desirability_other.png", "figures/desirability_overall.png", "figures/overlay_x_y.png"]
    assert _drawn(log) == changed
    assert "3 figures redrawn, 20 reused" in proc.stdout
    now = json.loads((out / "manifest.json").read_text())["steps"]["report"]["figures"]
    assert sorted(n for n in pngs if now[n] != recorded[n]) == changed
    assert "-20" in (out / "report.md").read_text()  # the report's text is the new goal's

    manifest = json.loads((out / "manifest.json").read_text())
    del manifest["steps"]["report"]["figures"]  # as rsm-tune 0.4 wrote it, with code that has changed since
    manifest["steps"]["report"]["inputs"] = "0123456789abcdef"
    (out / "manifest.json").write_text(json.dumps(manifest))
    proc = run_cli("report", out)
    assert proc.returncode == 0 and "23 figures redrawn, 0 reused" in proc.stdout, proc.stdout + proc.stderr
    assert _drawn(log) == pngs
    assert "report.html, report.md: up to date" in run_cli("report", out).stdout and not _drawn(log)
    drawn_now = {n: (out / n).read_bytes() for n in pngs}
    proc = run_cli("report", out, "--force")
    assert "23 figures redrawn, 0 reused" in proc.stdout and _drawn(log) == pngs
    assert {n: (out / n).read_bytes() for n in pngs} == drawn_now
    assert {n: v for n, v in drawn_now.items() if n not in changed} == \
        {n: v for n, v in before.items() if n not in changed}


def test_compiled_templates_are_cached_and_a_full_disk_only_leaves_them_uncached(campaign_dir, tmp_path,
                                                                                   monkeypatch):
    """issue 39 item 1: compiling the report's templates costs a command more than rendering them: the second
    report loads them from Jinja2's file cache (a private folder under the temporary directory), to the same
    text; a cache that cannot be written (a full disk) leaves the report as it is."""
    import tempfile

    import jinja2.bccache

    from rsm_tune.campaignfolder import load_stored_campaign
    from rsm_tune.report import templating
    from rsm_tune.store import Store

    render = sys.modules["rsm_tune.report.render"]
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    analysis, optimum = _stored(campaign_dir)
    with Store(campaign_dir) as store:
        c, frame = load_stored_campaign(campaign_dir).frozen, store.frame()

    def text():
        return render.render(c, frame, campaign_dir, analysis, optimum, figures=False)

    compile_template, compiled = templating.Environment.compile, []
    monkeypatch.setattr(templating.Environment, "compile",
                        lambda self, *a, **k: compiled.append(a[1:2]) or compile_template(self, *a, **k))
    first = text()
    cache = tmp_path / f"_jinja2-cache-{os.getuid()}"
    made = sorted(p.name for p in cache.iterdir())
    assert any(n.startswith("rsm-tune-html-") for n in made) and any(n.startswith("rsm-tune-md-") for n in made)
    assert len(compiled) == len(made) >= 4
    compiled.clear()
    assert text() == first and not compiled  # every template came from the cache
    for p in cache.iterdir():
        p.unlink()

    def full(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(jinja2.bccache.tempfile, "NamedTemporaryFile", full)
    assert text() == first and not list(cache.iterdir()) and compiled


def test_the_report_reads_typed_results(campaign_dir):
    """issue 37, typed results: the report reads analysis.json and optimum.json as StoredAnalysis and Optimum
    (what the report step hands it), to the same text as from the files' mappings; its answer box reads them."""
    from rsm_tune.campaignfolder import load_stored_campaign
    from rsm_tune.optimum import Optimum
    from rsm_tune.report.answer import _answer, analysis_alpha
    from rsm_tune.store import Store
    from rsm_tune.storedanalysis import StoredAnalysis

    render = sys.modules["rsm_tune.report.render"]
    analysis, optimum = _stored(campaign_dir)
    with Store(campaign_dir) as store:
        c, frame = load_stored_campaign(campaign_dir).frozen, store.frame()
    typed, opt = StoredAnalysis.from_dict(analysis), Optimum.from_dict(optimum)
    assert render.render(c, frame, campaign_dir, typed, opt, figures=False) == \
        render.render(c, frame, campaign_dir, analysis, optimum, figures=False)
    box = _answer(c, typed, opt, None, None)
    best = optimum["solutions"][0]
    assert box["D"] == best["desirability"]["overall"] and analysis_alpha(c, typed) == analysis["options"]["alpha"]
    assert [(m["name"], m["adj_r2"], m["verdict"].trust) for m in box["models"]] == [
        (r, d["fit"]["adj_r2"], d["verdict"]["trust"]) for r, d in analysis["responses"].items()]
    assert [(x["name"], x["goal"], x["mean"]) for x in box["responses"]] == [
        (r, optimum["goals"][r]["goal"], p["mean"]) for r, p in best["predicted"].items()]


def test_report_command(campaign_dir, tmp_path):
    (campaign_dir / "report.md").unlink()
    proc = run_cli("report", campaign_dir, "--format", "md")
    assert proc.returncode == 0, proc.stderr
    assert (campaign_dir / "report.md").exists() and "report.md: written" in proc.stdout
    assert (campaign_dir / "report.html").exists()  # the format not asked for is left alone
    assert_input_error(run_cli("report", tmp_path), "no runs.sqlite")
    assert_input_error(run_cli("report", tmp_path / "nowhere"), "not a campaign output folder")


def test_the_answer_box_matches_the_stored_results(fresh_paper_report):
    """The answer box the current code draws from the paper campaign's stored results (a fresh render)."""
    folder = fresh_paper_report
    html = (folder / "report.html").read_text()
    box = html[html.index('<div class="answer"'):html.index("</div>", html.index('<div class="answer"'))]
    best = json.loads((folder / "optimum.json").read_text())["solutions"][0]
    conf = json.loads((folder / "confirmation.json").read_text())["responses"]
    fits = json.loads((folder / "analysis.json").read_text())["responses"]
    assert f"(D = {best['desirability']['overall']:.4g})" in box
    for name, value in best["factors_actual"].items():
        assert f"<b>{name} = {value:.5g}</b>" in box
    units = {"path_length": " m", "min_clearance_m": " m"}
    for r, p in best["predicted"].items():
        row = re.search(rf"<tr><td>{r}</td>(.*?)</tr>", box).group(1)
        if r == "runtime":  # seconds, shown in ms
            assert f"<td>{p['mean'] * 1e3:.5g} ms</td>" in row and f"[{p['pi'][0] * 1e3:.4g} ms, " in row
        else:
            assert f"<td>{p['mean']:.5g}{units[r]}</td>" in row
            assert f"[{p['pi'][0]:.4g}{units[r]}, {p['pi'][1]:.4g}{units[r]}]" in row
        assert conf[r]["verdict"] in row
        assert f"adj R² {fits[r]['fit']['adj_r2']:.3g}, pred R² {fits[r]['fit']['pred_r2']:.3g}" in box
    assert "tuned.yaml" in box


def _children(pid: int) -> list[int]:
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def _alive(pids: list[int]) -> list[int]:
    """The pids still running (a zombie has ended)."""
    alive = []
    for p in pids:
        try:
            with open(f"/proc/{p}/stat") as fh:
                if fh.read().rsplit(")", 1)[1].split()[0] != "Z":
                    alive.append(p)
        except (FileNotFoundError, ProcessLookupError):
            pass
    return alive


def test_sigkill_while_drawing_leaves_no_worker_and_no_lock(campaign_dir):
    """issue 23 item 4: SIGKILL the report while its forked workers draw the figures: the workers die
    with it and hold no lock, so that the next report succeeds at once (before, they lived on, holding
    the folder's lock, and the folder stayed locked for good)."""
    if (os.cpu_count() or 1) < 2 or "fork" not in mp.get_all_start_methods() or not Path("/proc").is_dir():
        pytest.skip("the figures are drawn in a forked pool only on two cores or more")
    exe = Path(sys.executable).with_name("rsm-tune")
    proc = subprocess.Popen([str(exe), "report", str(campaign_dir), "--force"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 120
        while len(workers) < 2 and proc.poll() is None and time.monotonic() < deadline:
            workers = _children(proc.pid)
            time.sleep(0.02)
        assert len(workers) >= 2, "the report drew its figures without a pool of workers"
        proc.kill()
        proc.wait()
        start = time.monotonic()
        with pytest.MonkeyPatch.context() as env:  # without figures: what is timed is the wait for the lock
            env.setenv("RSM_TUNE_FIGURES", "off")
            again = run_cli("report", campaign_dir)
        assert again.returncode == 0, again.stderr
        assert time.monotonic() - start < 10
        deadline = time.monotonic() + 5
        while _alive(workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _alive(workers), "figure workers outlived the report"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for pid in _alive(workers):  # a failing run leaves none behind either
            os.kill(pid, signal.SIGKILL)


# Issue 24, figures that say what they show: each figure's labels, legend and levels read back from its artists.

def _fitted(transform: str = "none", units: str = "ms"):
    """A small fitted model of a positive response over two factors, as the report's response dict."""
    import numpy as np
    import pandas as pd

    from rsm_tune.factors import Factor
    from rsm_tune.model import fit

    factors = [Factor("x", 0.0, 10.0, "A", "m"), Factor("y", 0.0, 1.0, "B")]
    a = 1.414
    u = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1], [-a, 0], [a, 0], [0, -a], [0, a], [0, 0], [0, 0], [0, 0]])
    noise = np.random.default_rng(0).standard_normal(len(u))
    t = np.exp(1 + 0.5 * u[:, 0] - 0.3 * u[:, 1] - 0.4 * u[:, 0] ** 2 - 0.3 * u[:, 1] ** 2 + 0.05 * noise)
    df = pd.DataFrame({"x": factors[0].decode(u[:, 0]), "y": factors[1].decode(u[:, 1]), "t": t})
    return fit(df, factors, "t", transform=transform).to_dict(), factors, units


def _legend_texts(fig) -> list[str]:
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + list(fig.legends)
    return [t.get_text() for leg in legends for t in leg.get_texts()]


@pytest.mark.parametrize("transform", ["log", "none", "ln", "logit:0:100"])  # a logit raised TypeError
def test_box_cox_names_the_transform_in_use(transform):
    from rsm_tune.report import diagnostics

    resp, _, _ = _fitted(transform)
    texts = _legend_texts(diagnostics.box_cox_plot(resp, "t"))
    assert any(t.startswith(f"current: {transform}") for t in texts), texts
    assert not any(t.startswith("current (") for t in texts), texts


def test_perturbation_says_it_plots_the_deviation_in_coded_units():
    import numpy as np

    from rsm_tune.report import surfaces

    resp, factors, units = _fitted("log")
    ax = surfaces.perturbation(resp, "t", factors, np.zeros(2), units).axes[0]
    assert ax.get_xlabel().startswith("coded level of the factor moved (-1 low, +1 high)")
    assert ax.get_ylabel() == "t (ms)"  # the model is drawn back-transformed, in the response's units


def test_perturbation_marks_the_reference_where_its_curves_meet():
    """issue 34: the x axis said "deviation from the reference point" while the curves met at +1: it is each
    factor's coded level, the others held at the reference (the optimum, named), which is marked on every
    curve at the model's prediction there (computed here from the actual-units coefficients)."""
    import numpy as np

    from rsm_tune.report import surfaces

    resp, factors, units = _fitted("log")
    ref = np.array([0.4, -0.5])
    fig = surfaces.perturbation(resp, "t", factors, ref, units, "the optimum")
    ax = fig.axes[0]
    x, y = 5 + 0.4 * 5, 0.5 - 0.5 * 0.5  # the reference in actual units: x in 0..10, y in 0..1
    c = resp["coefficients_actual"]
    terms = {"Intercept": 1, "x": x, "y": y, "x:y": x * y, "x^2": x * x, "y^2": y * y}
    y_ref = np.exp(sum(c[k] * terms[k] for k in c))
    assert "the others held at the optimum" in ax.get_xlabel() and "from the optimum" in ax.get_title()
    marks = [ln for ln in ax.get_lines() if ln.get_gid() == "reference"]
    assert sorted(float(m.get_xdata()[0]) for m in marks) == sorted(ref.tolist())
    assert all(m.get_ydata()[0] == pytest.approx(y_ref, rel=1e-9) for m in marks)
    curves = [ln for ln in ax.get_lines() if ln.get_label() in ("A x", "B y")]
    for m, curve in zip(sorted(marks, key=lambda m: m.get_color()), sorted(curves, key=lambda m: m.get_color())):
        assert m.get_color() == curve.get_color()  # each mark on its own curve, at the reference's level
        assert np.interp(m.get_xdata()[0], curve.get_xdata(), curve.get_ydata()) == pytest.approx(y_ref, rel=1e-3)
    assert any(np.allclose(ln.get_ydata(), y_ref) and ln.get_linestyle() == ":" for ln in ax.get_lines())
    assert "reference: the optimum" in _legend_texts(fig)
    fig.canvas.draw()
    inside = fig.bbox
    assert all(inside.x0 <= b.x0 and b.x1 <= inside.x1 for b in (ax.xaxis.label.get_window_extent(),))


def _z_axis_drawn(bounds, tmp_path):
    """A paths figure of an empty workshop with these bounds, drawn: its z label and visible z tick labels."""
    import numpy as np
    import yaml

    from planner import load_workshop
    from planner.figures import paths_figure

    lo, hi = bounds
    path = tmp_path / "hall.yaml"
    path.write_text(yaml.safe_dump({"name": "hall", "bounds": {"min": lo, "max": hi}, "resolution": 0.5,
                                    "obstacles": [{"name": "crate", "min": [1, 1, 0], "max": [2, 2, 1]}]}))
    ws = load_workshop(path)
    line = np.array([[0.5, 0.5, 0.5 * hi[2]], [hi[0] - 0.5, hi[1] - 0.5, 0.6 * hi[2]]])
    fig = paths_figure(ws, {"APFA*": line})
    fig.canvas.draw()
    ax = fig.axes[0]
    z0, z1 = ax.get_zlim()
    ticks = [t.label1 for t in ax.zaxis.majorTicks if z0 - 1e-9 <= t.get_loc() <= z1 + 1e-9 and t.label1.get_text()]
    return fig, ax.zaxis.label, [t.get_window_extent() for t in ticks]


@pytest.mark.parametrize("bounds, label", [
    (([0, 0, 0], [40, 30, 2.5]), "z (m, drawn x4.8)"),  # a flat hall: 2.5 m under a 40 m side, drawn 0.3 of it
    (([0, 0, 0], [20, 30, 15]), "z (m)"),  # the reference workshop, drawn to scale
])
def test_plan_plots_have_a_z_label_clear_of_z_ticks_that_do_not_overlap(tmp_path, bounds, label):
    """issue 34: the plan plots lacked the z label and their z ticks overlapped (a flat hall drawn to scale
    has a z axis a few pixels tall): the height is drawn at least 0.3 of the longest side, the label says
    by how much, and the tick labels' and the label's boxes are disjoint and inside the figure."""
    fig, zlabel, boxes = _z_axis_drawn(bounds, tmp_path)
    assert zlabel.get_text() == label and zlabel.get_visible()
    assert len(boxes) >= 3
    boxes = sorted(boxes, key=lambda b: b.y0)
    assert all(a.y1 <= b.y0 for a, b in zip(boxes, boxes[1:])), [(b.y0, b.y1) for b in boxes]
    lab = zlabel.get_window_extent()
    assert fig.bbox.x0 <= lab.x0 and lab.x1 <= fig.bbox.x1 and fig.bbox.y0 <= lab.y0 and lab.y1 <= fig.bbox.y1
    assert not any(lab.overlaps(b) for b in boxes)


@pytest.mark.parametrize("transform, label", [("log", "ln(t) (log scale)"), ("sqrt", "sqrt(t) (sqrt scale)"),
                                              ("power:2", "(t)^2 (power 2 scale)"), ("none", "t (ms)")])
def test_predicted_vs_actual_names_its_scale(transform, label):
    from rsm_tune.report import diagnostics

    resp, _, units = _fitted(transform)
    ax = diagnostics.predicted_vs_actual(resp, "t", units).axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == (f"actual {label}", f"predicted {label}")


def _contour_set(ax):
    from matplotlib.contour import ContourSet

    return next(c for c in ax.collections if isinstance(c, ContourSet) and c.filled)


def test_log_response_contours_and_surface_colour_on_a_log_scale_in_its_units():
    import numpy as np
    from matplotlib.colors import LogNorm

    from rsm_tune.report import modelgrid, surfaces

    resp, factors, units = _fitted("log")
    fig = surfaces.contour(resp, "t", factors, 0, 1, np.zeros(2), units)
    cs = _contour_set(fig.axes[0])
    assert isinstance(cs.norm, LogNorm)
    ratios = cs.levels[1:] / cs.levels[:-1]
    assert np.allclose(ratios, ratios[0]) and ratios[0] > 1  # geometric levels
    Z = modelgrid.evaluate(resp, ["x", "y"], np.zeros((1, 2)))[0]  # the centre, in ms (about e)
    assert cs.levels[0] < Z <= cs.levels[-1] and 1 < Z < 4
    fig.canvas.draw()
    bar = fig.axes[1]
    assert bar.get_ylabel() == "t (ms) (log colour scale)"
    ticks = [float(t.get_text()) for t in bar.get_yticklabels() if t.get_text()]  # plain numbers, in ms
    assert len(ticks) >= 3 and np.allclose(ticks, cs.levels[::3], rtol=5e-3)
    surf = surfaces.surface(resp, "t", factors, 0, 1, np.zeros(2), units).axes[0].collections[0]
    assert isinstance(surf.norm, LogNorm)
    plain = _contour_set(surfaces.contour(_fitted("none")[0], "t", factors, 0, 1, np.zeros(2), units).axes[0])
    assert not isinstance(plain.norm, LogNorm) and np.allclose(np.diff(plain.levels), np.diff(plain.levels)[0])


def _assert_legend_clear_of_optimum(fig):
    fig.canvas.draw()
    ax = fig.axes[0]
    star = next(line for line in ax.get_lines() if line.get_label() == "optimum")
    legends = [a.get_legend() for a in fig.axes if a.get_legend()] + list(fig.legends)
    assert legends and "optimum" in _legend_texts(fig)
    xy = ax.transData.transform(star.get_xydata()[0])
    for leg in legends:
        box = leg.get_window_extent()
        assert not box.contains(*xy) and not box.overlaps(star.get_window_extent()), (box, xy)


@pytest.mark.parametrize("corner", [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (0.0, 0.0)])
def test_contour_legends_never_cover_the_optimum(corner):
    import numpy as np

    from rsm_tune.report import goalplots, surfaces

    resp, factors, units = _fitted("log")
    ref = np.array(corner)
    points = np.array([[f.decode(a), factors[1].decode(b)] for f in factors[:1] for a in (-1, 1) for b in (-1, 1)])
    _assert_legend_clear_of_optimum(surfaces.contour(resp, "t", factors, 0, 1, ref, units, points, optimum=True))
    goal = {"goal": "maximize", "lower": 0.5, "upper": 3.0, "target": None, "weight": 1.0, "lower_weight": 1.0,
            "upper_weight": 1.0, "importance": 3}
    best = (factors[0].decode(ref[0]), factors[1].decode(ref[1]))
    _assert_legend_clear_of_optimum(goalplots.desirability_contour({"t": resp}, {"t": goal}, factors, 0, 1, ref, best))


def test_a_report_of_a_plain_function_never_says_rsm_tune_plan(toy_run, tmp_path):
    """issue 24: the answer box of a plain function's campaign names the target that takes tuned.yaml's params,
    not `rsm-tune plan WORKSHOP`; a campaign whose fixed values name a workshop (a planner's) keeps it."""
    _, out = toy_run
    for report in ("report.md", "report.html"):
        text = (out / report).read_text()
        assert "rsm-tune plan" not in text and "WORKSHOP" not in text
        assert "are the parameters to give" in text and "toy_targets:quad" in text
    (tmp_path / "shop.yaml").write_text("name: a workshop the toy target ignores\n")
    path = toy_campaign(tmp_path, "shop_campaign.yaml", fixed={"workshop": "shop.yaml"}, output="shop")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RSM_TUNE_FIGURES", "off")
        assert run_cli("run", path, "--quiet").returncode == 0
    md = (tmp_path / "shop" / "report.md").read_text()
    assert "`rsm-tune plan WORKSHOP --params tuned.yaml` plans with them" in md


def test_ctrl_c_while_the_figures_are_drawn_stops_within_2_s(tmp_path, monkeypatch):
    """issue 24: a SIGINT that arrives while the report's figures are drawn (six responses: about 60 figures, some
    5 s of drawing here, on a pool when there are two cores) ends the command within 2 s, with exit 130, one line,
    and every run kept: the next run executes none and draws the report."""
    path = toy_campaign(tmp_path, target="toy_targets:wide",
                        responses=[{"name": f"r{i}", "goal": "maximize"} for i in range(6)])
    exe = Path(sys.executable).with_name("rsm-tune")
    proc = subprocess.Popen([str(exe), "run", str(path), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env={k: v for k, v in os.environ.items() if k != "RSM_TUNE_FIGURES"})
    tuned = tmp_path / "out" / "tuned.yaml"  # the step before the report
    deadline = time.monotonic() + 120
    while not tuned.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert tuned.exists(), proc.communicate()
    children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children")
    until = time.monotonic() + 3.0  # the figure pool's workers appear (on one core, no pool: 3 s into the drawing)
    while time.monotonic() < until and not (children.exists() and children.read_text().split()):
        time.sleep(0.02)
    time.sleep(0.3)  # the workers have their first figures
    assert proc.poll() is None and not (tmp_path / "out" / "report.md").exists(), "drawn before the signal"
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
    took = time.monotonic() - sent
    assert took < 2.0, (took, err)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1 and "interrupted (Ctrl-C)" in err, err
    assert not (tmp_path / "out" / "report.md").exists()
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")  # the resume's report, without redrawing the 60 figures
    again = run_cli("run", path, "--quiet", "--format", "json")
    assert again.returncode == 0 and json.loads(again.stdout)["executed"] == 0, again.stderr
    assert (tmp_path / "out" / "report.md").exists()



def test_the_run_tables_stop_at_shown_runs_and_say_how_many_more(campaign_dir, monkeypatch):
    from rsm_tune.campaignfolder import load_stored_campaign
    from rsm_tune.store import Store

    render = sys.modules["rsm_tune.report.render"]
    monkeypatch.setattr(render, "SHOWN_RUNS", 3)
    monkeypatch.setattr(render._Figures, "draw", lambda self, *a, meanwhile=dict, **k: ({}, meanwhile()))
    analysis, optimum = _stored(campaign_dir)
    with Store(campaign_dir) as store:
        frame = store.frame()
        files = render.render(load_stored_campaign(campaign_dir).frozen, frame, campaign_dir, analysis, optimum)
    first = sorted(frame["run_order"])[:3]
    for text in (files["report.md"], files["report.html"]):
        assert f"The first 3 of {len(frame)} runs; runs.csv lists them all." in text
    table = files["report.md"].split("## 2. Design in run order")[1].split("The first 3 of")[0]
    rows = re.findall(r"^\| (\d+) \| ", table, flags=re.M)
    assert [int(r) for r in rows] == first


def _sliced():
    """Factors x in [0, 2], y in [10, 30], z in [0, 4] and a categorical c, the constraint
    x + 0.1 y + 0.5 z <= 3.73, and the reference point z = 3 (coded 0.5), c = b: on the slice over x and y
    (coded u, v: x = 1 + u, y = 20 + 10 v) it holds where 4.5 + u + v <= 3.73, that is u + v <= -0.77."""
    import numpy as np

    from rsm_tune.factors import Factor
    from rsm_tune.region import parse_constraint

    factors = [Factor("x", 0, 2), Factor("c", 0.0, 1.0, levels=("a", "b")), Factor("y", 10, 30), Factor("z", 0, 4)]
    cons = (parse_constraint("x + 0.1 * y + 0.5 * z <= 3.73", ["x", "y", "z"]),)
    return factors, cons, np.array([0.0, 1.0, 0.0, 0.5])


def test_the_constraint_mask_is_the_constraint_evaluated_by_hand_on_the_figure_s_grid():
    import numpy as np

    from rsm_tune.report import modelgrid, slices

    factors, cons, ref = _sliced()
    X, A, B = modelgrid._grid(factors, 0, 2, ref, 1.2, 41)  # the grid a contour predicts on (axial points: lim 1.2)
    ok = slices.constraint_mask(cons, factors, X, A.shape)
    u = np.linspace(-1.2, 1.2, 41)
    U, V = np.meshgrid(u, u)
    assert np.allclose(A, 1 + U) and np.allclose(B, 20 + 10 * V)
    hand = (1 + U) + 0.1 * (20 + 10 * V) + 0.5 * 3 <= 3.73  # no grid point lies on the plane (u + v: k 0.06 - 2.4)
    assert ok.shape == A.shape and np.array_equal(ok, hand) and 0 < ok.mean() < 1
    lines = slices.constraint_boundaries(cons, factors, 0, 2, ref, 1.2)
    assert len(lines) == 1
    L = lines[0]
    assert np.allclose(L[:, 0] + L[:, 2], -0.77) and np.allclose(L[:, [1, 3]], [1.0, 0.5])
    assert L[0, [0, 2]] == pytest.approx([-1.2, 0.43]) and L[-1, [0, 2]] == pytest.approx([0.43, -1.2])
    # a slice the constraint's plane misses: over x and z with y at 30 (coded 1) the whole slice is outside
    far = np.array([0.0, 1.0, 1.0, 0.5])
    X2, A2, _ = modelgrid._grid(factors, 0, 3, far, 0.1, 5)
    assert not slices.constraint_mask(cons, factors, X2, A2.shape).any()
    assert slices.constraint_boundaries(cons, factors, 0, 3, far, 0.1) == []
    assert slices.constraint_mask((), factors, X) is None and slices.constraint_boundaries((), factors, 0, 2, ref) == []


def test_a_constrained_contour_hatches_the_outside_and_draws_the_boundary(campaign_dir):
    """The toy's contour of out with x + y <= 0.5: hatched outside, the boundary on the plane, both in the
    legend; without constraints the figure is the one drawn before (the same PNG bytes)."""
    import io

    import numpy as np

    from rsm_tune.factors import Factor
    from rsm_tune.region import parse_constraint
    from rsm_tune.report import modelgrid, surfaces

    resp = _stored(campaign_dir)[0]["responses"]["out"]
    factors, ref = [Factor("x", -1, 1), Factor("y", -1, 1)], np.zeros(2)
    cons = (parse_constraint("x + y <= 0.5", ["x", "y"]),)
    fig = surfaces.contour(resp, "out", factors, 0, 1, ref, "", None, False, cons)
    assert {modelgrid.OUTSIDE, "constraint boundary"} <= set(_legend_texts(fig))
    ax = fig.axes[0]
    assert any(modelgrid.HATCH in (getattr(c, "hatches", None) or []) for c in ax.collections)
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--" and len(ln.get_xdata()) > 2]
    assert len(dashed) == 1 and np.allclose(dashed[0].get_xdata() + dashed[0].get_ydata(), 0.5)

    def png(*extra):
        buf = io.BytesIO()
        surfaces.contour(resp, "out", factors, 0, 1, ref, "", None, True, *extra).savefig(buf, format="png")
        return buf.getvalue()

    assert png() == png(())
    # report.html's interactive surface: no colour outside (plotly's gaps), a grey surface there, the boundary
    from rsm_tune.report import interactive

    data = json.loads(interactive.surface_figure(resp, "out", factors, 0, 1, ref, "", False, cons))["data"]
    x, y = np.array(data[0]["x"]), np.array(data[0]["y"])
    outside = x[None, :] + y[:, None] > 0.5 + 1e-9  # on the plane is inside
    assert np.array_equal(np.array([[v is None for v in row] for row in data[0]["z"]]), outside)
    assert data[1]["name"] == modelgrid.OUTSIDE and data[2]["name"] == "constraint boundary"
    assert np.allclose(np.add(data[2]["x"], data[2]["y"]), 0.5, atol=1e-5)
    assert len(json.loads(interactive.surface_figure(resp, "out", factors, 0, 1, ref))["data"]) == 1


def test_the_report_reads_confirmation_steepest_and_evaluation_typed(campaign_dir):
    """issue 37: confirmation.json, steepest.json and evaluation.json are read back as Confirmation, SteepestPath
    and DesignEvaluation, to the same report as from their mappings; the answer box reads the confirmation's
    checks, and the path's table shows the steps written here by hand."""
    from rsm_tune.campaignfolder import load_stored_campaign
    from rsm_tune.confirm import Confirmation
    from rsm_tune.evaluation import DesignEvaluation
    from rsm_tune.optimum import Optimum
    from rsm_tune.report.answer import _answer
    from rsm_tune.steepest import SteepestPath
    from rsm_tune.store import Store

    render = sys.modules["rsm_tune.report.render"]
    analysis, optimum = _stored(campaign_dir)
    confirmation = json.loads((campaign_dir / "confirmation.json").read_text())
    evaluation = json.loads((campaign_dir / "evaluation.json").read_text())
    steepest = {"response": "out", "goal": "max", "method": "first-order", "by": "largest", "step_size": 0.5,
                "direction_coded": {"x": 0.6, "y": 0.8}, "curvature": None, "model": {}, "warnings": ["hand-made"],
                "path": [{"step": 0, "coded": {"x": 0.0, "y": 0.0}, "actual": {"x": 0.0, "y": 0.0}, "predicted": 1.5,
                          "extrapolated": False, "observed": 1.25, "runs": 2, "ok": 2},
                         {"step": 1, "coded": {"x": 0.3, "y": 0.4}, "actual": {"x": 0.3, "y": 0.4}, "predicted": 2.5,
                          "extrapolated": False}],
                "best_step": 0, "stopped": "the next step was worse"}
    typed = SteepestPath.from_dict(steepest)
    assert typed.best.observed == 1.25 and typed.path[1].runs == 0 and typed.to_dict() == steepest
    ev = DesignEvaluation.from_dict(evaluation)
    assert {"campaign": evaluation["campaign"], **ev.to_dict()} == evaluation
    with Store(campaign_dir) as store:
        c, frame = load_stored_campaign(campaign_dir).frozen, store.frame()
    conf = Confirmation.from_dict(confirmation)

    def files(*given):
        return render.render(c, frame, campaign_dir, analysis, optimum, given[0], steepest=given[1],
                             evaluation=given[2], figures=False)

    html = files(conf, typed, ev)["report.html"]
    assert files(conf, typed, ev) == files(confirmation, steepest, evaluation)
    assert "Path of steepest ascent of out" in html and "Best step: <b>0</b> (the next step was worse)" in html
    assert "x +0.600, y +0.800" in html and '<p class="note">hand-made</p>' in html
    assert f"Confirmation ({confirmation['runs']} runs at the best solution)" in html
    box = _answer(c, None, Optimum.from_dict(optimum), conf, None)
    assert box["confirmation_runs"] == 2  # the campaign's confirm: {runs: 2}
    assert [(x["name"], x["passed"]) for x in box["responses"]] == [
        (r, confirmation["responses"][r]["pass"]) for r in optimum["solutions"][0]["predicted"]]


def test_a_list_of_numbers_is_written_as_num_writes_each():
    from rsm_tune.report.templating import _num, _nums
    floats = [0.123456, 1e-9, -2.5, math.nan, math.inf, 1234567.0, 0.0]
    assert _nums(floats, 3) == "0.123, 1e-09, -2.5, , , 1.23e+06, 0"  # format(v, ".3g"), blank when not finite
    mixed = [1, np.float64(0.5), None, 2.25]
    assert _nums(mixed, 3) == ", ".join(_num(v, 3) for v in mixed) == "1, 0.5, , 2.25"


def test_the_figures_of_many_runs_are_drawn_first():
    from rsm_tune.report.figuretasks import _cost
    few, many = {"diagnostics": [{}] * 13}, {"diagnostics": [{}] * 10_000}
    assert _cost(("a", "contour", (few,))) > _cost(("b", "cooks_distance", (few,))) == pytest.approx(1.0, abs=0.01)
    assert _cost(("b", "cooks_distance", (many,))) == pytest.approx(1 + 1.2)  # above a contour's 1.8
    assert _cost(("a", "contour", (many,))) == 1.8
    assert _cost(("c", "fds", ({"fds": {}},))) == 1.0


def test_the_design_table_is_written_as_num_writes_each_cell():
    import importlib

    from markupsafe import escape

    from rsm_tune.report.templating import _mdcell, _num
    render = importlib.import_module("rsm_tune.report.render")
    rows = [{"a": 1, "b": math.nan, "c": "x|<y>\n", "d": None, "e": np.float64(2.5), "f": True, "g": 1e-7},
            {"a": 2, "b": 0.5, "c": "", "d": 3, "e": np.int64(4), "f": False, "g": math.inf}]
    for cols in (list(rows[0]), ["a", "b", "g"], ["c"], []):
        made = render._design_cells(rows, cols)
        cells = [[_num(r[c]) for c in cols] for r in rows]  # a cell at a time, as the templates once wrote them
        assert str(made["design_html"]) == "".join(
            "<tr>" + "".join(f"<td>{escape(v)}</td>" for v in row) + "</tr>" for row in cells)
        assert made["design_md"] == "".join("| " + "".join(f"{_mdcell(v)} | " for v in row) + "\n" for row in cells)
    assert render._design_cells(rows, ["a", "b"])["design_md"] == "| 1 |  | \n| 2 | 0.5 | \n"


@pytest.mark.parametrize("over", [
    {},  # the toy's CCD
    {"target": "toy_targets:levels", "scenarios": [{"name": "s1", "k": 1}, {"name": "s2", "k": 2}],
     "factors": [{"name": "x", "low": -1, "high": 1}, {"name": "lv", "levels": ["a", "b", "c"]},
                 {"name": "y", "low": -1, "high": 1}],
     "design": {"type": "ccd", "alpha": "face", "center": 2, "seed": 2}},  # a level's runs drawn, two scenarios
])
def test_a_report_in_another_process_reuses_every_figure_the_run_drew(tmp_path, over):
    """A figure's digest is its arguments' pickle: a later command, in a process of another PYTHONHASHSEED,
    must find every figure of the run's report the same (a redrawn one would mean that equal arguments,
    made again, pickled otherwise: another order, layout, type or sharing of their parts)."""
    path = toy_campaign(tmp_path, **over)
    assert run_cli("run", path, "--quiet").returncode == 0
    n = len(list((tmp_path / "out" / "figures").glob("*.png")))
    env = {**os.environ, "PYTHONHASHSEED": "4321", "PYTHONPATH": os.pathsep.join(sys.path)}
    again = subprocess.run([sys.executable, "-m", "rsm_tune.cli", "report", str(tmp_path / "out"), "--format", "md"],
                           capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert again.returncode == 0, again.stderr
    assert n > 10 and f"0 figures redrawn, {n} reused" in again.stdout, again.stdout
