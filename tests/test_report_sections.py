"""Sections of the report page that state what a config holds."""

import pandas as pd

from cpgmlp import workflow as wf
from cpgmlp.report_sections import beyond_paper

NO_CHAMPIONS = pd.DataFrame(columns=["group", "column", "median", "arch", "n", "beyond_paper"])


def test_beyond_paper_names_the_planned_conditions_that_have_no_finished_run():
    expected = wf.expand_runs(["speed"], {"speed": ["cma-cpg-6", "sepcma-mlp-2-64"]}, [1])
    section = beyond_paper(NO_CHAMPIONS, expected)
    assert "sepcma-mlp-2-64 on speed" in section and "not run" in section
    assert "cma-cpg-6" not in section


def test_beyond_paper_says_when_a_config_has_no_condition_beyond_the_paper():
    expected = wf.expand_runs(["speed"], {"speed": ["cma-cpg-6"]}, [1])
    assert "trains no condition beyond the paper" in beyond_paper(NO_CHAMPIONS, expected)


def test_a_flagged_gait_says_so_in_its_heading(tmp_path):
    from cpgmlp.report_sections import gaits

    png = tmp_path / "a.png"
    png.write_bytes(b"\x89PNG\r\n")
    rows = [{"reward": "speed", "group": "CMA/MLP", "arch": "mlp-2-8", "seed": seed,
             "value": 0.7, "flags": flags, "run": f"r{seed}", "video": "a.mp4",
             "filmstrip": "a.png", "feet": "a.png", "poster": "a.png"}
            for seed, flags in ((1, "timestep;penetration"), (2, ""))]
    pd.DataFrame(rows).to_csv(tmp_path / "gaits.csv", index=False)
    headings = [entry.split("</h3>")[0] for entry in gaits(tmp_path).split("<h3>")[1:]]
    assert "flagged by the physics checks: timestep, penetration" in headings[0]
    assert "flagged" not in headings[1]
