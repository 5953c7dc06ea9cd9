"""Outputs follow the code that makes them: a changed template or statistics module makes exactly the outputs
it shapes out of date (issue 24)."""
import json
import shutil

import pytest

from rsm_tune import sources
from tests.conftest import run_cli


def _steps(proc) -> dict[str, bool]:
    """Each step's output name -> whether the run said it is up to date."""
    assert proc.returncode == 0, proc.stderr
    notes = json.loads(proc.stdout)["steps"]
    return {note.split(":")[0]: "up to date" in note for note in notes}


@pytest.fixture
def edited_package(tmp_path, monkeypatch):
    """A copy of rsm_tune's source that ``sources`` reads, and a function that appends a comment to one file."""
    copy = tmp_path / "pkg"
    shutil.copytree(sources.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(sources, "PACKAGE", copy)
    monkeypatch.setattr(sources, "TEMPLATES", copy / "report" / "templates")

    def edit(rel: str, comment: str) -> None:
        with open(copy / rel, "a") as fh:
            fh.write(comment)
        sources.code_digest.cache_clear()
        sources.module_closure.cache_clear()

    yield edit
    sources.code_digest.cache_clear()
    sources.module_closure.cache_clear()


def test_a_changed_template_or_module_remakes_exactly_what_it_shapes(toy_run, edited_package, monkeypatch):
    path, out = toy_run
    monkeypatch.setenv("RSM_TUNE_FIGURES", "off")
    before = _steps(run_cli("run", path, "--quiet", "--format", "json"))
    assert before == {"analysis.json": True, "optimum.json": True, "tuned.yaml": True, "report.html, report.md": True}
    edited_package("report/templates/campaign.md.j2", "{# a comment #}\n")
    assert _steps(run_cli("run", path, "--quiet", "--format", "json")) == {
        "analysis.json": True, "optimum.json": True, "tuned.yaml": True, "report.html, report.md": False}
    edited_package("modelfit.py", "# a comment\n")  # the statistics: the analysis and the report that reads it
    assert _steps(run_cli("run", path, "--quiet", "--format", "json")) == {
        "analysis.json": False, "optimum.json": True, "tuned.yaml": True, "report.html, report.md": False}
    edited_package("optimize.py", "# a comment\n")
    after = _steps(run_cli("run", path, "--quiet", "--format", "json"))
    assert after["optimum.json"] is False and after["analysis.json"] is True
    assert _steps(run_cli("run", path, "--quiet", "--format", "json")) == before  # and then up to date again


def test_the_closure_follows_imports_through_other_modules():
    """model.py imports modelfit.py, which imports terms.py: the analysis depends on all three; the
    tuned-parameter file does not depend on the statistics."""
    analysis = sources.module_closure("rsm_tune.analysis")
    assert {"rsm_tune.analysis", "rsm_tune.model", "rsm_tune.modelfit", "rsm_tune.terms"} <= set(analysis)
    assert "rsm_tune.modelfit" not in sources.module_closure("rsm_tune.tuned")
    assert "rsm_tune.report.render" not in analysis
