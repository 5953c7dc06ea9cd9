"""The files an SDF world reads: the state of one load, the search path, URIs, model folders, each file
parsed once.

* **URIs** ``model://NAME/...``, ``file://...`` and relative paths resolve through the search path: the
  world's folder and each parent (each followed by its ``models/``), then ``model_path``, then the
  ``GAZEBO_MODEL_PATH`` and ``GZ_SIM_RESOURCE_PATH`` variables.  A model folder's SDF is the one its
  ``model.config`` names (the highest ``<sdf version>``), else ``model.sdf``.  A path found only in another
  letter case is used, with a warning, when exactly one file matches.
"""
from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from .common import MAX_WORLD_TRIANGLES, Part, _fail, _require_file, _show, _tag


@dataclass
class _Loader:
    """State of one world load: the search path, the files read, the warnings, the parts and planes."""

    search: list[Path]
    files: set[str] = field(default_factory=set)
    warnings: list[str] = field(default_factory=list)
    parts: list[Part] = field(default_factory=list)
    floors: list[float] = field(default_factory=list)
    stack: list[str] = field(default_factory=list)
    chain: list[str] = field(default_factory=list)  # the include URIs that led to the model being read
    xml: dict = field(default_factory=dict)  # each SDF file parsed once
    includes: dict = field(default_factory=dict)  # (uri, including file) -> (root, file)
    meshes: dict = field(default_factory=dict)  # each mesh file's triangles read once
    skipped: dict = field(default_factory=dict)  # kind -> how many were skipped (no collision geometry)
    unscaled: list = field(default_factory=list)  # (model, uri, file, extent) of meshes with no <scale>
    stock: set = field(default_factory=set)  # Gazebo's stock models used for lack of their folders
    models: int = 0
    triangles: int = 0

    def read(self, path: Path) -> None:
        self.files.add(str(path.resolve()))

    def skip(self, kind: str) -> None:
        self.skipped[kind] = self.skipped.get(kind, 0) + 1

    def add(self, parts, where: str, what: str) -> None:
        """Parts of one collision, counted against :data:`MAX_WORLD_TRIANGLES`."""
        self.triangles += sum(len(p.triangles) for p in parts)
        if self.triangles > MAX_WORLD_TRIANGLES:
            raise _fail(where, f"{what}: the world expands to more than {MAX_WORLD_TRIANGLES:,} triangles"
                               f"{self.via()}")
        self.parts.extend(parts)

    def via(self) -> str:
        return f" (include chain: {' -> '.join(self.chain)})" if self.chain else ""

    def warn(self, text: str) -> None:
        if text not in self.warnings:
            self.warnings.append(text)


def _search_path(world: Path, model_path) -> list[Path]:
    """The world's folder and its parents (each with its ``models/``), model_path, the environment's paths."""
    out: list[Path] = []
    for folder in [world.parent.resolve(), *world.parent.resolve().parents]:
        out += [folder, folder / "models"]
    for p in model_path:
        if "\0" in str(p):
            raise _fail(_show(world), f"model_path: {str(p)!r} holds a NUL byte")
        out.append(Path(p))
    for var in ("GAZEBO_MODEL_PATH", "GZ_SIM_RESOURCE_PATH"):
        out += [Path(p) for p in os.environ.get(var, "").split(os.pathsep) if p]
    seen, unique = set(), []
    for p in out:
        if str(p) not in seen:
            seen.add(str(p))
            unique.append(p)
    return unique


def _case_matches(base: Path, parts: list[str]) -> list[Path]:
    """Every existing path under ``base`` whose components equal ``parts`` but for letter case."""
    found = [base]
    for part in parts:
        if part in ("", "."):
            continue
        nxt = []
        for folder in found:
            if part == "..":
                nxt.append(folder.parent)
                continue
            try:
                names = os.listdir(folder)
            except OSError:
                continue
            nxt += [folder / n for n in names if n.lower() == part.lower()]
        found = nxt
        if not found:
            break
    return found


def _locate(bases: list[Path], rel: str, where, uri: str, *, want=None) -> tuple[Path | None, bool]:
    """``rel`` under the first base that has it exactly, else under the one base with one match in another
    letter case (two matches there are an error); and whether the letter case differed."""
    parts = [p for p in rel.replace("\\", "/").split("/") if p]
    ok = want or (lambda p: p.exists())
    for base in bases:
        cand = base.joinpath(*parts)
        if ok(cand):
            return cand, False
    for base in bases:
        matches = sorted({m.resolve() for m in _case_matches(base, parts) if ok(m)})
        if len(matches) > 1:
            raise _fail(None, f"{where} ({uri}): matches several files in other letter cases: "
                              f"{', '.join(_show(m) for m in matches)}")
        if matches:
            return matches[0], True
    return None, False


def _is_model_folder(p: Path) -> bool:
    return p.is_dir() and ((p / "model.config").is_file() or (p / "model.sdf").is_file())


def _resolve_uri(uri: str, here: Path, where, loader: _Loader) -> Path:
    """A URI as written in an SDF file at ``here``: a file (a mesh, an SDF) or, for includes, a model folder."""
    text = uri.strip()
    case = False
    if text.startswith("model://"):
        name, _, inner = text[len("model://"):].partition("/")
        folder, case = _locate(loader.search, name, where, uri, want=_is_model_folder)
        if folder is None:
            raise _fail(None, f"{where} ({uri}): model not found (searched: {', '.join(map(str, loader.search))})")
        found, inner_case = _locate([folder], inner, where, uri) if inner.strip("/") else (folder, False)
        if found is None:
            raise _fail(None, f"{where} ({uri}): file not found in {_show(folder)}")
        case = case or inner_case
    else:
        if "://" in text and not text.startswith("file://"):
            raise _fail(None, f"{where} ({uri}): unsupported URI scheme (only model://, file:// and paths; Fuel "
                              "and web URIs are not fetched)")
        rel = text[len("file://"):] if text.startswith("file://") else text
        if not rel:
            raise _fail(None, f"{where} ({uri}): empty path")
        if os.path.isabs(rel):
            found, case = _locate([Path(Path(rel).anchor)], os.path.relpath(rel, Path(rel).anchor), where, uri)
        else:
            found, case = _locate([here.parent, *loader.search], rel, where, uri)
        if found is None:
            raise _fail(None, f"{where} ({uri}): file not found")
    if case:
        loader.warn(f"{where} ({uri}): no such file; used {_show(found)}, which differs in letter case")
    return found


def _parse_xml(path: Path, loader: _Loader) -> ET.Element:
    """An SDF or model.config file's root element, parsed once per load however often it is included."""
    key = str(path.resolve())
    if key in loader.xml:
        return loader.xml[key]
    _require_file(path)
    loader.read(path)
    try:
        loader.xml[key] = ET.parse(path).getroot()
        return loader.xml[key]
    except ET.ParseError as exc:
        raise _fail(_show(path), f"not valid XML ({exc})") from None
    except OSError as exc:
        raise _fail(_show(path), f"cannot be read ({exc.strerror})") from None


def _version(text) -> tuple:
    try:
        return tuple(int(x) for x in (text or "0").strip().split("."))
    except ValueError:
        return (0,)


def _model_sdf(folder: Path, where, loader: _Loader) -> Path:
    """The SDF file of a model folder: model.config's ``<sdf>`` of the highest version, else model.sdf."""
    config = folder / "model.config"
    if config.is_file():
        root = _parse_xml(config, loader)
        entries = [(_version(e.get("version")), (e.text or "").strip()) for e in root.iter("sdf")]
        entries = [e for e in entries if e[1]]
        if entries:
            name = max(entries, key=lambda e: e[0])[1]
            sdf = folder / name
            if not sdf.is_file():
                raise _fail(_show(config), f"<sdf> {name!r}: file not found in {_show(folder)}")
            return sdf
    if (folder / "model.sdf").is_file():
        return folder / "model.sdf"
    raise _fail(where, f"{_show(folder)}: a model folder with neither model.config's <sdf> nor model.sdf")


def _children(elem, tag):
    return [c for c in elem if _tag(c) == tag]


def _child(elem, tag):
    return next((c for c in elem if _tag(c) == tag), None)


def _name(elem, where, kind) -> str:
    name = elem.get("name")
    if not name or not name.strip():
        raise _fail(where, f"<{kind}> without a name attribute")
    return name


def _text(elem, tag, default=None):
    child = _child(elem, tag)
    if child is None or not (child.text or "").strip():
        return default
    return child.text
