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



def test_the_closure_enters_a_package_through_its_init():
    """issue 37, smaller rooms: a module split into a package (the run store) is followed into every part."""
    study = set(sources.module_closure("rsm_tune.study"))
    parts = {f"rsm_tune.store.{p.stem}" for p in (sources.PACKAGE / "store").glob("*.py") if p.stem != "__init__"}
    assert len(parts) > 1 and {"rsm_tune.store"} | parts <= study

def _closure_by_ast(*modules: str) -> set[str]:
    """The reference: every rsm_tune module imported anywhere in the source, read with :mod:`ast`."""
    import ast

    seen, todo = set(), list(modules)
    while todo:
        m = todo.pop()
        path = sources._module_path(m)
        if m in seen or path is None:
            continue
        seen.add(m)
        package = m if path.name == "__init__.py" else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package if node.level else ""
                name = ".".join(x for x in (base, node.module or "") if x)
                names = [f"{name}.{a.name}" for a in node.names] + [name]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            todo.extend(n for n in names if n.startswith("rsm_tune.") and sources._module_path(n) is not None)
    return seen


@pytest.mark.parametrize("kind", sorted(sources.SHAPED_BY))
def test_the_fast_import_reader_finds_what_ast_finds(kind):
    modules = sources.SHAPED_BY[kind][0]
    assert set(sources.module_closure(*modules)) == _closure_by_ast(*modules)
