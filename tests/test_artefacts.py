"""The report's tables and figures are declared once (cpgmlp.report.artefacts): the analysis rules'
outputs, the report rule's inputs, the page's sections and its file list follow the
declarations."""

import ast
import os
import subprocess
import sys
from html import escape
from pathlib import Path

import pandas as pd
import pytest
import yaml

from cpgmlp.report import artefacts
from cpgmlp.report import page as report
from cpgmlp.report.sections import declared_tables
from cpgmlp.training.configs import load_config

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
THROWAWAY = artefacts.Artefact("throwaway", "table", "stats", "table-throwaway",
                               "A throw-away table", "Declared by a test, computed by none.")


def test_every_artefact_has_one_declaration_and_a_stage_that_is_a_rule():
    names = [a.name for a in artefacts.ARTEFACTS]
    assert len(names) == len(set(names))
    rules = (ROOT / "rules" / "analyse.smk").read_text()
    for artefact in artefacts.ARTEFACTS:
        assert f"rule {artefact.stage}:" in rules, artefact
    assert set(artefacts.sections()) <= set(report.report_sections())


def test_a_declared_table_is_an_output_of_its_stage_and_an_input_of_the_report(tmp_path):
    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "sitecustomize.py").write_text(
        "from cpgmlp.report import artefacts\n"
        f"artefacts.ARTEFACTS += (artefacts.{THROWAWAY!r},)\n")
    smoke = load_config(ROOT / "config" / "smoke.yaml")
    config = {**smoke, "name": "throwaway", "rewards": ["speed"], "conditions": ["cma-cpg-0"],
              "seeds": [1, 2], "data_root": str(tmp_path / "data"),
              "report_root": str(tmp_path / "report")}
    (tmp_path / "throwaway.yaml").write_text(yaml.safe_dump(config))
    (tmp_path / "docs").symlink_to(ROOT / "docs")  # the report rule reads docs/methods.md
    result = subprocess.run(
        [SNAKEMAKE, "-n", "-s", str(ROOT / "Snakefile"), "--configfile", "throwaway.yaml",
         "--cores", "1"], cwd=tmp_path, capture_output=True, text=True, check=False,
        env={**os.environ, "PYTHONPATH": str(tmp_path / "site")})
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    jobs = {block.split("\n", 1)[0].strip(): block
            for block in (result.stdout + result.stderr).split("rule ")[1:]}
    throwaway = str(tmp_path / "report" / "tables" / "throwaway.csv")
    assert throwaway in jobs["stats:"].split("output:")[1].split("\n")[0]
    assert throwaway in jobs["report:"].split("input:")[1].split("\n")[0]


def test_a_title_is_read_from_the_declaration_and_an_unknown_name_is_named():
    assert artefacts.title("claims") == "Claims against evidence"
    with pytest.raises(KeyError, match="'claim'"):
        artefacts.title("claim")


def test_each_table_heading_of_the_rendered_report_is_its_declared_title():
    index = (ROOT / "report" / "results" / "index.html").read_text()
    for name in ("table1", "table2_summary", "table2_cross", "uncertainty", "improvement",
                 "held_out", "beyond_paper", "baselines", "against_untrained", "claims",
                 "tests_compared", "physics_checks", "calibration_screen", "calibration_cells",
                 "robot_outcomes", "wall_time", "cross_performance"):
        assert f">{escape(artefacts.title(name), quote=False)}</h" in index, name


def test_a_declared_table_that_no_renderer_shows_gets_its_own_section(monkeypatch):
    monkeypatch.setattr(artefacts, "ARTEFACTS", (*artefacts.ARTEFACTS, THROWAWAY))
    tables = {a.name: pd.DataFrame({"x": [1]}) for a in artefacts.of_kind("table")}
    shown = [name for name in report.report_sections() if name != "table-throwaway"]
    sections = declared_tables(tables, shown)
    assert [section.anchor for section in sections] == ["table-throwaway"]
    assert "A throw-away table" in sections[0].html and "Declared by a test" in sections[0].html
    assert "throwaway.csv" in report.files_html().html
    assert "table-throwaway" in report.report_sections()


SIMULATING = ("mujoco", "torch", "stable_baselines3", "gymnasium", "cma", "cpgmlp.evaluation",
              "cpgmlp.simulation.physics", "cpgmlp.simulation.rollout", "cpgmlp.simulation.env",
              "cpgmlp.simulation.render", "cpgmlp.simulation.gl", "cpgmlp.train",
              "cpgmlp.robot.build", *(f"cpgmlp.training.trainers.{name}" for name in
                                      ("cma", "ppo", "ppo_cpg", "ppo_cpg_policy", "large_cma")))
"""The modules that simulate, or load what does. Facts are not: the trainer registry
(:mod:`cpgmlp.training.trainers`), the robot's module tree and servo constants
(:mod:`cpgmlp.robot`) and
an episode's constants and record (:mod:`cpgmlp.simulation.episode`)."""
READING = sorted([*(ROOT / "src" / "cpgmlp" / "analysis").glob("*.py"),
                  *(ROOT / "src" / "cpgmlp" / "report").glob("*.py")])
"""The modules that read data only: the analysis and the report."""


def imported(source: str) -> set[str]:
    """Every module an import statement of ``source`` names, at any level (module, function,
    method), with ``from a import b`` naming ``a`` and ``a.b`` (``b`` may be a submodule), and a
    name :mod:`cpgmlp.robot` loads from :mod:`cpgmlp.robot.build` as that module."""
    import cpgmlp.robot

    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names |= {node.module, *(f"{node.module}.{alias.name}" for alias in node.names)}
    return {"cpgmlp.robot.build" if name.removeprefix("cpgmlp.robot.") in cpgmlp.robot._BUILD
            else name for name in names}


def simulating(names: set[str]) -> set[str]:
    return {name for name in names
            if any(name == module or name.startswith(f"{module}.") for module in SIMULATING)}


def test_the_import_walk_finds_a_simulating_import_inside_a_function():
    source = ("from cpgmlp.analysis.labels import GROUPS\n"
              "def transfer(runs):\n"
              "    from cpgmlp.evaluation.champion import replay\n"
              "    from cpgmlp.simulation import physics\n"
              "    from cpgmlp.robot import build_model, servo_set\n"
              "    import torch.nn\n")
    assert simulating(imported(source)) == {
        "cpgmlp.evaluation.champion", "cpgmlp.evaluation.champion.replay",
        "cpgmlp.simulation.physics", "cpgmlp.robot.build", "torch.nn"}


@pytest.mark.parametrize("path", READING, ids=lambda path: path.stem)
def test_the_analysis_and_the_report_import_nothing_that_simulates(path):
    """Simulation happens in declared rules only (training, baselines, transfer, gaits, robot):
    no import statement of the analysis or the report, at any level, names a simulating module,
    so a report re-renders without the physics."""
    assert not simulating(imported(path.read_text())), path
