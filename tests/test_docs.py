"""issue 38, documentation as a site: the README as a visitor's page that links every page of docs/, the
MkDocs nav, and the hooks of tools/docsite.py (blocks checked before the build, the reports brought in, the
command-line and API references made at build time). The build itself (`mkdocs build --strict`) runs in
.ci/run."""
import argparse
import importlib
import importlib.util
import re
import shutil
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
TEST_COMMAND = 'pip install -e ".[test]" && python -m pytest -q'
LINK = re.compile(r"\]\(([^)\s]+)\)")


def _nav_files(nav) -> list[str]:
    out = []
    for item in nav:
        value = next(iter(item.values())) if isinstance(item, dict) else item
        out += _nav_files(value) if isinstance(value, list) else [value]
    return out


def _links(text: str) -> list[str]:
    """The relative link targets of a Markdown text outside its code blocks, without their anchors."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return [t.split("#")[0] for t in LINK.findall(text) if not re.match(r"[a-z]+:|#", t)]


def test_the_readme_is_short_keeps_its_test_command_and_links_every_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) < 250
    linked = {Path(t).name for t in _links(text) if t.startswith("docs/")}
    pages = {p.name for p in DOCS.glob("*.md")} - {"index.md"}  # the site's home is the README's twin
    assert len(pages) >= 20 and not sorted(pages - linked)
    # the test command, as CI and benchmarks/suite.py run it
    assert TEST_COMMAND in text.splitlines()
    assert "python -m pytest -q" in (ROOT / ".ci" / "run").read_text()
    assert '"pytest", "-q"' in (ROOT / "benchmarks" / "suite.py").read_text()


def test_every_page_is_in_the_nav_and_every_nav_entry_is_a_page():
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    nav = _nav_files(config["nav"])
    assert len(nav) == len(set(nav))
    assert sorted(nav) == sorted(p.name for p in DOCS.glob("*.md"))
    assert config["strict"] is True and config["validation"]["omitted_files"] == "warn"


def test_every_relative_link_of_the_readme_and_the_pages_reaches_a_file():
    """On GitHub as in the site: the README's links from the root, a page's from docs/ (../ climbs out)."""
    for page in [ROOT / "README.md", *DOCS.glob("*.md")]:
        for target in _links(page.read_text()):
            assert (page.parent / target).exists(), f"{page.name}: {target}"


# --- the hooks -----------------------------------------------------------------------------------------

def _site():
    pytest.importorskip("mkdocs")
    pytest.importorskip("griffe")
    spec = importlib.util.spec_from_file_location("site_hooks", ROOT / "tools" / "docsite.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_build_stops_on_a_block_out_of_date(tmp_path):
    """As committed the blocks match (tests/test_readme.py); a table typed over, or a block left out, stops it."""
    site = _site()
    from mkdocs.exceptions import PluginError

    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    shutil.copytree(DOCS, tmp_path / "docs")
    page = tmp_path / "docs" / "walkthrough.md"
    page.write_text(page.read_text().replace("| APFA* coarse |", "| APFA* coarse (typed) |", 1))
    with pytest.raises(PluginError, match="docs/walkthrough.md: block planners-table7 differs"):
        site.on_pre_build({"docs_dir": str(tmp_path / "docs")})
    page.write_text(re.sub(r"<!-- generated: planners-table7 -->.*?<!-- end: planners-table7 -->\n", "",
                           page.read_text(), flags=re.S))
    with pytest.raises(PluginError, match="block planners-table7 is missing"):
        site.on_pre_build({"docs_dir": str(tmp_path / "docs")})


def test_the_reports_join_the_site_at_their_checkout_paths_and_pages_link_them_there():
    site = _site()
    from mkdocs.structure.files import Files

    files = site.on_files(Files([]), {"site_dir": "/nowhere", "use_directory_urls": True})
    uris = {f.src_uri for f in files}
    assert {"reports/apfa-ccd/report.md", "reports/planners/figures/paths_3d.png",
            "worlds/aws-robomaker-small-warehouse/SOURCE.md"} <= uris
    assert not any(u.startswith("reports/") and "/figures/" not in u and not u.endswith("/report.md") for u in uris)

    class Page:
        def __init__(self, path):
            self.file = type("F", (), {"abs_src_path": str(path)})

    text = "see [it](../reports/a/report.md) and ![f](../reports/a/figures/x.png), [p](cli.md#here)"
    made = site.on_page_markdown(text, Page(DOCS / "tests.md"), {"docs_dir": str(DOCS)}, None)
    assert made == "see [it](reports/a/report.md) and ![f](reports/a/figures/x.png), [p](cli.md#here)"
    report = "![f](../other/figures/x.png)"  # a report's own page keeps its links
    assert site.on_page_markdown(report, Page(ROOT / "reports" / "a" / "report.md"), {"docs_dir": str(DOCS)},
                                 None) == report


def test_the_cli_reference_of_a_small_parser_by_hand():
    site = _site()
    top = argparse.ArgumentParser(prog="tool", description="Does things.")
    sub = top.add_subparsers(dest="command")
    go = sub.add_parser("go", help="go somewhere | fast", epilog="example: tool go x  Exit 3: nowhere.")
    go.add_argument("where", help="a *place*")
    go.add_argument("--speed", type=float, default=2.0, help="in m/s (default: %(default)s)")
    go.add_argument("--format", choices=["text", "json"], default="text", help="output format")
    go.add_argument("--dry", action="store_true", help="say, do not go")
    go.add_argument("--via", metavar="A|B", help="a way")
    assert site.cli_reference(top) == "\n".join([
        "```", "tool [-h] {go} ...", "```", "", "Does things.", "", "### tool go", "", "go somewhere \\| fast", "",
        "```", "tool go [-h] [--speed SPEED] [--format {text,json}] [--dry] [--via A|B] where", "```", "",
        "| argument | value | what it does |", "|---|---|---|",
        "| `where` |  | a \\*place\\* |",
        "| `--speed` | `SPEED` | in m/s (default: 2.0) |",
        "| `--format` | `text` \\| `json` | output format |",
        "| `--dry` |  | say, do not go |",
        "| `--via` | `A|B` | a way |", "",
        "Example: `tool go x`. Exit 3: nowhere.", ""])


def test_the_cli_reference_has_every_command_and_option_of_the_parser():
    site = _site()
    text = site.cli_reference()
    parser = site.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert len(sub.choices) >= 17
    for name, command in sub.choices.items():
        section = text.split(f"### rsm-tune {name}\n", 1)[1].split("\n### ", 1)[0]
        for action in command._actions:
            for option in action.option_strings:
                assert option == "-h" or option == "--help" or f"`{option}`" in section, (name, option)
    # --help's defaults, as the command's formatter adds them
    run = text.split("### rsm-tune run\n", 1)[1].split("\n### ", 1)[0]
    assert "output format (default: text)" in run and "Example: `rsm-tune run experiments/apfa_ccd.yaml`" in run


def test_the_api_reference_names_every_export_where_it_is_defined():
    site = _site()
    entries = re.findall(r"^::: (\S+)$", site.api_reference(), re.M)
    import planner
    import rsm_tune
    for package, names in (("rsm_tune", rsm_tune.__all__), ("planner", planner.__all__)):
        for name in names:
            path = next(e for e in entries if e.startswith(package + ".") and e.rsplit(".", 1)[1] == name)
            module = importlib.import_module(path.rsplit(".", 1)[0])
            assert name in vars(module), path
    assert len(entries) == 2 + len(rsm_tune.__all__) + len(planner.__all__)


def test_a_table_s_escaped_pipe_in_code_reads_as_github_shows_it():
    site = _site()
    import markdown

    text = "| command | what |\n|---|---|\n| `plan [--format text\\|json]` | a \\| b |\nnot `a\\|b` in a table"
    html = markdown.markdown(site.table_pipes(text), extensions=["tables"])
    assert "<code>plan [--format text|json]</code>" in html and "<td>a | b</td>" in html
    assert site.table_pipes(text).endswith("not `a\\|b` in a table")


def test_sphinx_roles_read_as_code():
    site = _site()
    assert site.plain_roles("see :func:`rsm_tune.fit` and :class:`~a.b.Name`, :py:meth:`x.y`; `z`") == \
        "see `rsm_tune.fit` and `a.b.Name`, `x.y`; `z`"


def _design_section(title: str) -> str:
    text = (DOCS / "design.md").read_text()
    return text.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


def test_the_design_notes_flow_names_functions_that_live_where_it_says():
    """issue 37: docs/design.md's one-way flow names, on each line, the functions of its arrows and the
    modules they live in; each function must be defined in one of that line's modules, so the page cannot
    outlive a rename."""
    block = _design_section("The data flows one way").split("```")[1]
    checked = 0
    for line in block.strip().splitlines():
        functions = re.findall(r"--(\w+)-->", line)
        modules = re.findall(r"([\w/]+)\.py", line.rsplit("(", 1)[1]) if "(" in line else []
        assert functions and modules, line
        sources = []
        for m in modules:
            path = ROOT / "src" / "rsm_tune" / f"{m}.py"
            sources.append(path.read_text() if path.exists() else "")
        sources += [p.read_text() for m in modules if (ROOT / "src/rsm_tune" / m).is_dir()
                    for p in (ROOT / "src/rsm_tune" / m).glob("*.py")]
        for f in functions:
            defined = any(re.search(rf"^(def|class) {f}\b|^    def {f}\b", s, re.M) for s in sources)
            assert defined, f"{f} is not defined in {modules}"
            checked += 1
    assert checked >= 8


def test_the_design_notes_types_are_frozen_dataclasses_with_to_dict():
    """issue 37: every result class docs/design.md's "Types" names is a frozen dataclass with to_dict()."""
    import dataclasses
    import pkgutil

    import planner
    import rsm_tune

    names = re.findall(r"`([A-Z]\w+)`", _design_section("Types"))
    assert len(names) >= 10
    found = {}
    for pkg in (rsm_tune, planner):
        for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
            if info.name.endswith("__main__") or any(k in info.name for k in ("interactive", "ompl", "smac")):
                continue
            mod = importlib.import_module(info.name)
            found.update({n: getattr(mod, n) for n in names if hasattr(mod, n) and n not in found})
    assert sorted(set(names) - set(found)) == []
    for n, cls in found.items():
        assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen, n
        assert callable(getattr(cls, "to_dict", None)), n
