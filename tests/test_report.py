"""Campaign reports: every section and figure, escaping, and the `report` command."""
import json
import re
from pathlib import Path

import pytest

from tests.campaign_helpers import toy_campaign
from tests.conftest import assert_input_error, run_cli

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
    imgs = re.findall(r'<img src="([^"]+)"', html)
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
    assert "http://" not in html and "https://" not in html  # offline


def test_hostile_names_are_escaped(campaign_dir):
    html = (campaign_dir / "report.html").read_text()
    assert HOSTILE not in html and "&lt;script&gt;" in html
    assert "<b>m</b>" not in html and "&lt;b&gt;m&lt;/b&gt;" in html
    md = (campaign_dir / "report.md").read_text()
    assert "<script>" not in md


def test_report_command(campaign_dir, tmp_path):
    (campaign_dir / "report.md").unlink()
    proc = run_cli("report", campaign_dir, "--format", "md")
    assert proc.returncode == 0, proc.stderr
    assert (campaign_dir / "report.md").exists() and "report.md: written" in proc.stdout
    assert (campaign_dir / "report.html").exists()  # the format not asked for is left alone
    assert_input_error(run_cli("report", tmp_path), "no runs.sqlite")
    assert_input_error(run_cli("report", tmp_path / "nowhere"), "not a campaign output folder")


def test_the_answer_box_matches_the_stored_results():
    folder = Path(__file__).resolve().parents[1] / "reports" / "apfa-ccd"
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
