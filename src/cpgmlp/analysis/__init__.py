"""Analysis of the grid's runs (docs/methods.md §7): Parameter Impact, champions, Table 2 and its
statistics, the paper comparison, the servo calibration, gait diversity, figures and table files.
Functions on pandas DataFrames."""

from cpgmlp.analysis.aggregate import RUN_COLUMNS, UNCHECKED, check_runs, collect_runs, load_runs
from cpgmlp.analysis.champions import champion_runs, champions
from cpgmlp.analysis.columns import CROSS_COLUMNS, SUMMARY_COLUMNS, Column, column_values
from cpgmlp.analysis.cross_performance import cross_performance_matrix
from cpgmlp.analysis.curves import curve_bands, learning_curves
from cpgmlp.analysis.diversity import (
    FEATURES,
    GaitPCA,
    align_gait,
    all_rejected,
    best_runs,
    fit_sinusoid,
    fit_summary,
    foot_features,
    gait_features,
    gait_pca,
    gait_table,
)
from cpgmlp.analysis.export import table2_layout, write_table, write_tables
from cpgmlp.analysis.figures import (
    diversity_figure,
    impact_figure,
    learning_curve_figure,
    performance_figure,
    violin_figure,
)
from cpgmlp.analysis.impact import add_impact
from cpgmlp.analysis.labels import GROUPS, SUBGROUPS, arch_key, paper_label
from cpgmlp.analysis.paper import compare_with_paper, paper_numbers, paper_table2
from cpgmlp.analysis.significance import column_tests, group_tests
from cpgmlp.analysis.stats import bonferroni, mann_whitney, stars, vargha_delaney
from cpgmlp.analysis.table2 import table2

__all__ = [
    "CROSS_COLUMNS",
    "FEATURES",
    "GROUPS",
    "RUN_COLUMNS",
    "SUBGROUPS",
    "SUMMARY_COLUMNS",
    "UNCHECKED",
    "Column",
    "GaitPCA",
    "add_impact",
    "align_gait",
    "all_rejected",
    "arch_key",
    "best_runs",
    "bonferroni",
    "champion_runs",
    "champions",
    "check_runs",
    "collect_runs",
    "column_tests",
    "column_values",
    "compare_with_paper",
    "cross_performance_matrix",
    "curve_bands",
    "diversity_figure",
    "fit_sinusoid",
    "fit_summary",
    "foot_features",
    "gait_features",
    "gait_pca",
    "gait_table",
    "group_tests",
    "impact_figure",
    "learning_curve_figure",
    "learning_curves",
    "load_runs",
    "mann_whitney",
    "paper_label",
    "paper_numbers",
    "paper_table2",
    "performance_figure",
    "stars",
    "table2",
    "table2_layout",
    "vargha_delaney",
    "violin_figure",
    "write_table",
    "write_tables",
]
