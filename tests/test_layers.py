"""The package's folders are its layers: every import of a cpgmlp module, at any level of a
file, goes to the importer's own layer or one below it (docs/operations.md, "Code layout")."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "cpgmlp"
LAYERS = ("robot", "simulation", "controllers", "training", "analysis", "evaluation", "report",
          "faces")
"""Lowest first. A module's layer is its folder, or its own name for a top-level module;
``train`` (one run trained, then checked and evaluated), ``workflow``, ``workdir`` and ``cli``
are the faces. The analysis never simulates (tests/test_artefacts.py), so that the evaluation,
which re-simulates, may use its fits and labels; the report reads files only."""
FACES = {"train", "workflow", "workdir", "cli"}


def layer(module: str) -> str:
    """The layer of the dotted cpgmlp module name ``module`` (``cpgmlp.training.train``)."""
    top = module.split(".")[1] if module.count(".") else ""
    return "faces" if top in FACES else top


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """Every cpgmlp module ``path`` imports, at module and function level, with its line."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            found += [(node.lineno, f"{node.module}.{alias.name}" if node.module == "cpgmlp"
                       else node.module) for alias in node.names]
    return [(line, name) for line, name in found if name.startswith("cpgmlp.")]


def modules() -> list[tuple[Path, str]]:
    return [(path, ".".join(("cpgmlp", *path.relative_to(PACKAGE).with_suffix("").parts)))
            for path in sorted(PACKAGE.rglob("*.py")) if path.name != "__init__.py"]


def test_every_module_belongs_to_a_layer():
    assert {layer(name) for _, name in modules()} <= set(LAYERS)


@pytest.mark.parametrize("path, module", modules(), ids=lambda value: str(value))
def test_imports_go_down_the_layers(path, module):
    own = LAYERS.index(layer(module))
    upward = [f"line {line}: {name} ({layer(name)})" for line, name in imported_modules(path)
              if layer(name) in LAYERS and LAYERS.index(layer(name)) > own]
    assert not upward, f"{module} ({layer(module)}) imports up: {upward}"


def test_an_upward_import_is_found_inside_a_function(tmp_path):
    source = tmp_path / "probe.py"
    source.write_text("def f():\n    from cpgmlp.evaluation import champion\n")
    assert layer(imported_modules(source)[0][1]) == "evaluation"
