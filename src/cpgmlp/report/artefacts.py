"""Every table and figure of the report, declared once: its file name, the analysis stage
(Snakemake rule and notebook) that writes it, the report section that shows it and what it
holds. The analysis rules' outputs, the report rule's inputs, the sections ``index.html`` must
hold, the figures' captions and the report's file list are all derived from :data:`ARTEFACTS`.

A table whose section no custom renderer of :mod:`cpgmlp.report.sections` makes is shown by a
generic section (its ``title`` and ``about`` as heading and caption), so that adding a table
to the report is one declaration here plus the code in its stage's notebook that writes it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

Kind = Literal["table", "figure"]


@dataclass(frozen=True)
class Artefact:
    """One table (``tables/<name>.csv`` and ``.tex``) or figure (``figures/<name>.png`` and
    ``.pdf``) of the report."""

    name: str
    kind: Kind
    stage: str
    """The analysis rule, and notebook, that writes it (``robot``: the rendering rule)."""
    section: str
    """The ``id`` of the report section that shows it."""
    title: str
    about: str
    """What it holds: the figure's caption, the table's description in the file list (and the
    caption of a generic table section)."""
    needs: str | None = None
    """The config key it needs (made only for a config that sets it)."""
    shows_impact: bool = False
    """Whether its section shows Parameter Impact, whose min–max scale is the paper's only over
    the paper's whole grid (the report says so in its section when the runs are not that
    grid)."""


_RUN_SHAPES = ("Crosses in a group's colour: runs flagged by the physics checks (docs/methods.md "
               "§10); hollow points: runs with a robust evaluation's mark, fragile or integrator "
               "(§10.4).")

_PERFORMANCE = ("Cf. the paper's Figure 4 (panels a–c: R_s, R_g, R_k). One panel per reward (the "
                "runs trained on it), the architectures along a log axis of their parameter "
                "count (PPO's count its critic). Every seed is a point in its group's colour and "
                "shape; each architecture's median over seeds is a bar; a family (CPGs, MLPs "
                "m1_w, MLPs m2_w dashed) of two or more architectures in a panel is joined by its "
                "medians' line over its seeds' min–max band. Circled and named: each group's "
                "champion (best median, as in Table 2), with a dotted line at its median. Grey "
                "lines: the untrained baselines (dashed: still, dash-dotted: random actions); one "
                "far beyond the runs is named with its value above the panel instead. "
                + _RUN_SHAPES + " The legend lists what is drawn.")

ARTEFACTS: tuple[Artefact, ...] = (
    Artefact("answer", "table", "stats", "answer",
             "The answer: what was reproduced and whether the paper holds",
             "The paper, what was run, the claims' verdicts and the findings a reader should "
             "leave with, each with its numbers and the report section that shows them "
             "(docs/methods.md §7.10)."),
    Artefact("table1", "table", "stats", "table-1", "Table 1: parameters per architecture",
             "The parameter count of every architecture and trainer."),
    Artefact("table2_summary", "table", "stats", "table-2-left",
             "Table 2, left: performance R of the runs trained on each reward",
             "Table 2's left half as computed: per group and column the champion's median."),
    Artefact("table2_cross", "table", "stats", "table-2-right",
             "Table 2, right: cross-performance, column A/B = metric A of the runs trained on B",
             "Table 2's right half as computed: the cross-performance of the champions."),
    Artefact("paper_comparison", "table", "stats", "table-2-left", "Table 2 beside the paper's",
             "Every cell of Table 2, ours beside the paper's: on the robust values and on the "
             "recorded metrics, each with its ratio to the paper's median, the interval of that "
             "ratio and whether the cell reproduces (docs/methods.md §7.9), and the architectures "
             "each cell's champion was chosen from."),
    Artefact("paper_comparison_fresh", "table", "stats", "table-2-fresh",
             "Table 2 on the fresh runs only",
             "Table 2 beside the paper's, without the servo identification's runs."),
    Artefact("parameter_impact", "table", "stats", "parameter-impact",
             "Parameter Impact beside the paper's",
             "Table 2's Parameter Impact cells, ours beside the paper's; the best group's mark "
             "and the tests' stars only over the paper's whole grid (docs/methods.md §7.2).",
             shows_impact=True),
    Artefact("tests_compared", "table", "stats", "table-tests",
             "Mann–Whitney U tests between the groups' best architectures",
             "Every test of the tests table beside the same pair's test as the verdicts make it "
             "and its test on the robust values.", shows_impact=True),
    Artefact("tests", "table", "stats", "table-tests", "Mann–Whitney tests",
             "The tests between the groups' champions, asymptotic with continuity correction.",
             shows_impact=True),
    Artefact("tests_exact", "table", "stats", "table-tests",
             "Mann–Whitney tests as the verdicts make them",
             "The same tests, exact where a test's samples have no ties, else asymptotic; each "
             "row names its method.", shows_impact=True),
    Artefact("tests_robust", "table", "stats", "table-tests",
             "Mann–Whitney tests on the robust values",
             "The same tests on each champion's robust value (docs/methods.md §10.4), exact "
             "where a test's samples have no ties; each row names its method.",
             shows_impact=True),
    Artefact("baselines", "table", "baselines", "baselines", "Untrained baselines",
             "The metrics of the robot standing still and under random actions."),
    Artefact("against_untrained", "table", "stats", "baselines",
             "Table 2's champions against the untrained robot",
             "Per performance cell of Table 2, how many of the champion's runs score below the "
             "untrained baselines and its median margin over the robot standing still."),
    Artefact("floors", "table", "stats", "baselines",
             "Did each cell learn? Table 2 against its floors",
             "Per performance cell of Table 2 and number (recorded, robust), the champion's runs "
             "tested one-sided against the robot standing still and under random actions "
             "(docs/methods.md §7.8): learned, or not shown to learn here."),
    Artefact("claims", "table", "stats", "claims", "Claims against evidence",
             "Every quantitative claim of the paper with its test and verdict."),
    Artefact("claims_needing_runs", "table", "stats", "claims",
             "Claims needing runs not made here",
             "Per claim these runs cannot test, the conditions and seeds it needs that are not "
             "run and their cost in core-hours at the measured run times (docs/methods.md "
             "§7.10)."),
    Artefact("uncertainty", "table", "stats", "uncertainty",
             "Uncertainty: every Table 2 median with its interval",
             "Per Table 2 cell the median with its interval and the interquartile mean.",
             shows_impact=True),
    Artefact("improvement", "table", "stats", "uncertainty",
             "Probability of improvement between the groups' champions",
             "Per column and pair of groups P(A > B) with its interval.", shows_impact=True),
    Artefact("held_out", "table", "stats", "uncertainty",
             "Champion selection on held-out seeds",
             "Champions chosen on the odd seeds, reported on the even ones."),
    Artefact("beyond_paper", "table", "stats", "beyond-paper",
             "Beyond the paper: the new groups beside the paper's",
             "Each group's champion per column, the groups beyond the paper included.",
             shows_impact=True),
    Artefact("physics_checks", "table", "stats", "physics-checks",
             "Physics checks and robust marks of every champion",
             "Per group, the champions flagged by the physics checks (or never checked) and "
             "those with each robust evaluation's mark (docs/methods.md §10, §10.4)."),
    Artefact("physics_flagged", "table", "stats", "physics-checks",
             "Champions flagged or marked",
             "Every champion flagged by the physics checks or marked by its robust evaluation, "
             "with its recorded and robust values."),
    Artefact("wall_time", "table", "stats", "wall-time",
             "Wall time of the training jobs per group",
             "From Snakemake's benchmark files: per group the training jobs, their total wall "
             "and CPU hours, median and maximum minutes per job."),
    Artefact("training_jobs", "table", "stats", "wall-time", "The training jobs",
             "One row per finished run's training job: its attempts, whether it has a "
             "benchmark file and the wall and CPU seconds of its last attempt."),
    Artefact("calibration_screen", "table", "stats", "calibration",
             "Servo identification: each setting's runs on the paper's trained champion cells",
             "The servo identification's screen: per servo setting its constants, the cells "
             "and seeds run, each family's word, the flagged champions, the log-likelihoods "
             "and the setting's verdict (docs/methods.md §11).", needs="calibration_root"),
    Artefact("calibration_cells", "table", "stats", "calibration",
             "Each setting's cells against the paper's",
             "Per servo setting and champion cell of the identification, our seeds against "
             "the paper's median: the ratio, its interval, p and the verdict.",
             needs="calibration_root"),
    Artefact("calibration_settings", "table", "stats", "calibration",
             "The identification's rule per setting",
             "Per servo setting the identification rule's table as cpgmlp calibration prints "
             "it: the constants, cells run, each family's verdict, the log-likelihoods and the "
             "verdict.", needs="calibration_root"),
    Artefact("calibration_outcome", "table", "stats", "calibration",
             "The identification's outcome",
             "The servo identification's outcome, the study's servo setting and why.",
             needs="calibration_root"),
    Artefact("calibration_transfer", "table", "transfer", "calibration",
             "Each champion replayed on every documented servo set",
             "The final episode of each servo-identification champion replayed on each "
             "documented servo set: the median over seeds of the reward it was trained on.",
             needs="calibration_root"),
    Artefact("robot_cells", "table", "robots", "robots",
             "The nine champion cells on each servo setting",
             "Each group's champion cell of R_s, R_g and R_k on every servo setting, recorded "
             "and robust, against the paper's median (docs/methods.md §7.9, §11.5).",
             needs="other_settings"),
    Artefact("robot_outcomes", "table", "robots", "robots",
             "Which verdicts depend on the robot: each servo setting against the paper's nine "
             "cells",
             "Per servo setting and number, each group's cells consistent with the paper's or "
             "not, and the setting's outcome named for what it is (docs/methods.md §11.5).",
             needs="other_settings"),
    Artefact("robot_shared_seeds", "table", "robots", "robots",
             "Each setting against the study's on the same seeds",
             "The nine cells of the study's setting and of each other setting on the seeds "
             "both have run, without the study's fitted runs: how many cells hold ×1 when "
             "neither setting has fewer runs (docs/methods.md §11.5).",
             needs="other_settings"),
    Artefact("robot_floors", "table", "robots", "robots",
             "The nine cells against the untrained robot on each servo setting",
             "Per servo setting and number, each of the nine cells against the robot standing "
             "still and under random actions on that setting (docs/methods.md §7.8, §11.5).",
             needs="other_settings"),
    Artefact("claims_by_setting", "table", "robots", "robots",
             "Every claim's verdict on each servo setting",
             "Every claim decided on each setting's runs alone (recorded and robust), and "
             "whether its verdict is the same on every setting, depends on the robot or is not "
             "decided on every setting.",
             needs="other_settings"),
    Artefact("cross_performance", "table", "cross_performance", "table-cross-performance",
             "Cross-performance of every condition",
             "Every condition's median of each metric, per reward it was trained on."),
    Artefact("gait_pca", "table", "diversity", "table-gait-pca",
             "Gait PCA: explained variance and loadings",
             "The gait PCA's explained variance and loadings."),
    Artefact("gait_fits", "table", "diversity", "table-gait-fits", "Gait fits kept and rejected",
             "Per group the feet whose sinusoid fits were kept and rejected, and why."),
    Artefact("robot_medians", "figure", "robots", "fig-robot-medians",
             "The nine champion cells on each servo setting beside the paper's",
             "One panel per champion cell of Table 2 (rows: groups, columns: rewards): per "
             "servo setting our median over seeds (filled: robust, hollow: recorded) with the "
             "95 % interval of its fit to the paper's median, which counts the paper's median "
             "as a 10-seed estimate (docs/methods.md §7.9), and to their left each run's "
             "robust value (crosses: flagged by the physics checks; hollow: a robust mark); "
             "dashed: the paper's median. Each "
             "setting's runs are its own robot: the panels set medians side by side, no test "
             "compares groups across settings.", needs="other_settings"),
    Artefact("robot", "figure", "robot", "fig-robot", "The robot: spider45",
             "The paper's Figure 1, rendered offscreen by MuJoCo (cpgmlp render)."),
    Artefact("performance_vs_params", "figure", "figures", "fig-performance",
             "Performance against the number of parameters", _PERFORMANCE),
    Artefact("impact_vs_params", "figure", "figures", "fig-impact",
             "Parameter Impact against the number of parameters",
             "Cf. the paper's Figure 5 (panels a–c: I_s, I_g, I_k). I_r = normalised R_r / "
             "log10(params) (docs/methods.md §7.2), drawn as the performance figure, without "
             "the baselines.", shows_impact=True),
    Artefact("violins", "figure", "figures", "fig-violins",
             "Each group's best architecture, with the tests' stars",
             "No figure of the paper: it gives these tests in the footnotes of its §4.1–§4.2. "
             "The runs of each group's best architecture per column: violins in a panel whose "
             "every group has 10 runs or more, else a box (a density of a few values would "
             "invent a shape); every run is a point in its group's colour and shape; brackets: "
             "Bonferroni-corrected Mann–Whitney U (asymptotic). " + _RUN_SHAPES,
             shows_impact=True),
    Artefact("learning_curves", "figure", "figures", "fig-learning-curves", "Learning curves",
             "Per condition, the trained reward against the budget spent: CMA-ES's best so "
             "far, PPO's deterministic policy at each tenth of its budget; median over seeds "
             "with the interquartile band, colour and marker by group. PPO's points are its "
             "policy as trained, evaluated in float32 torch; Table 2 holds the float64 "
             "re-evaluation of the final policy (docs/methods.md §4.3), so a curve's last "
             "point and the table may differ. Runs flagged by the physics checks count in the "
             "medians and bands, as in the tables (the physics checks section lists them)."),
    Artefact("diversity_pca", "figure", "diversity", "fig-diversity",
             "Gait diversity: PCA of the 16 gait values",
             "Cf. the paper's Figure 6. The PCA is centred and not scaled, as the paper's: the "
             "16 values keep their units, so those that vary most across runs make the axes, "
             "the feet's frequencies (Hz; 0 for a foot without a fit) and phases (rad), while "
             "amplitudes and offsets (a few cm) hardly count; each axis names its share of the "
             "variance and the foot parameter its loadings rest on (the loadings table has them "
             "all). A foot that does not move has no fit (docs/methods.md §7.6). Per group one "
             "KDE contour at the 5 % iso-proportion level of all groups' joint density "
             "(seaborn's thresh 0.05 with a common norm, as the paper's), so a group's contour "
             "need not hold 95 % of its runs; the PCA is fitted on the runs present, on the "
             "paper's components only over its whole grid. Points: every run, colour and shape "
             "by group; large with a black edge: the best run per (group, reward) by its robust "
             "value among the runs without a physics flag or robust mark (the gait to watch), "
             "its reward beside it; black plus: the runs whose every foot fit was rejected (one "
             "shared point, counted in the PCA and the contours). " + _RUN_SHAPES),
)
"""Every table and figure of the report, in the report's order within each kind."""


def title(name: str) -> str:
    """The title of the artefact ``name`` (the heading of its table wherever it is shown)."""
    for artefact in ARTEFACTS:
        if artefact.name == name:
            return artefact.title
    raise KeyError(f"no artefact is named {name!r}")


def made_for(config: Mapping[str, Any] | None = None) -> tuple[Artefact, ...]:
    """The artefacts of a report on ``config``, read from :data:`ARTEFACTS` at the call: those
    that need no config key and those whose ``needs`` the config sets (without a config: those
    every report has)."""
    return tuple(a for a in ARTEFACTS if a.needs is None or (config or {}).get(a.needs))


def of_kind(kind: Kind, stage: str | None = None,
            config: Mapping[str, Any] | None = None) -> tuple[Artefact, ...]:
    """Every artefact of ``kind`` (written by ``stage``, if given) of a report on ``config``."""
    return tuple(a for a in made_for(config) if a.kind == kind and stage in (None, a.stage))


def names(kind: Kind, stage: str | None = None,
          config: Mapping[str, Any] | None = None) -> tuple[str, ...]:
    """The file names of every artefact of ``kind`` (written by ``stage``, if given) of a report
    on ``config``."""
    return tuple(a.name for a in of_kind(kind, stage, config))


def impact_sections(config: Mapping[str, Any] | None = None) -> tuple[str, ...]:
    """The section ids that show Parameter Impact in a report on ``config``, each once."""
    return tuple(dict.fromkeys(a.section for a in made_for(config) if a.shows_impact))


def sections(config: Mapping[str, Any] | None = None) -> tuple[str, ...]:
    """The section ids the artefacts of a report on ``config`` are shown in, each once."""
    return tuple(dict.fromkeys(a.section for a in made_for(config)))
