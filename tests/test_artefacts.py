"""The report's tables and figures are declared once (cpgmlp.artefacts): the analysis rules'
outputs, the report rule's inputs, the page's sections and its file list follow the
declarations."""

import os
import subprocess
import sys
from html import escape
from pathlib import Path

import pandas as pd
import pytest
import yaml

from cpgmlp import artefacts, report
from cpgmlp.configs import load_config
from cpgmlp.report_sections import declared_tables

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
        "from cpgmlp import artefacts\n"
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
    for name in ("table1", "baselines", "against_untrained", "claims", "cross_performance"):
        assert f">{escape(artefacts.title(name), quote=False)}</h" in index, name


def test_a_declared_table_that_no_renderer_shows_gets_its_own_section(monkeypatch):
    monkeypatch.setattr(artefacts, "ARTEFACTS", (*artefacts.ARTEFACTS, THROWAWAY))
    tables = {a.name: pd.DataFrame({"x": [1]}) for a in artefacts.of_kind("table")}
    shown = "".join(f'<section id="{name}"></section>' for name in report.report_sections()
                    if name != "table-throwaway")
    html = declared_tables(tables, shown)
    assert html.count("<section") == 1 and 'id="table-throwaway"' in html
    assert "A throw-away table" in html and "Declared by a test" in html
    assert "throwaway.csv" in report.files_html()
    assert "table-throwaway" in report.report_sections()


def test_the_analysis_and_the_report_import_nothing_that_simulates():
    """Simulation happens in declared rules only (training, baselines, transfer, gaits, robot):
    the analysis and the report read data, so a report re-renders without the physics."""
    code = ("import pkgutil, sys, importlib\n"
            "import cpgmlp.analysis, cpgmlp.report, cpgmlp.report_sections, cpgmlp.artefacts\n"
            "for module in pkgutil.iter_modules(cpgmlp.analysis.__path__):\n"
            "    importlib.import_module(f'cpgmlp.analysis.{module.name}')\n"
            "print(' '.join(sorted(sys.modules)))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    loaded = set(result.stdout.split())
    simulating = {"mujoco", "torch", "stable_baselines3", "cpgmlp.physics", "cpgmlp.rollout",
                  "cpgmlp.env", "cpgmlp.robot.build", "cpgmlp.render", "cpgmlp.gait_media",
                  "cpgmlp.baselines"}
    assert not loaded & simulating, sorted(loaded & simulating)
    assert "cpgmlp.analysis.calibration" in loaded  # the walk did import every module
