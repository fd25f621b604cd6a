"""The report page: what a rendered report holds and the HTML of its sections.

``report.ipynb`` builds ``index.html`` from the analysis tables and figures with these helpers.
``python -m cpgmlp.report [REPORT_ROOT]`` (default ``report/smoke``) exits 1 naming every table,
figure or section missing from a rendered report.
"""

from __future__ import annotations

import base64
import html
import re
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pandas as pd

from cpgmlp.analysis.claims import (
    FAILS,
    HOLDS,
    NOT_COMPARABLE,
    NOT_SHOWN,
    PAPER_SEEDS,
    UNDECIDABLE,
)
from cpgmlp.analysis.formats import P_SIGNIFICANT as P_SIGNIFICANT
from cpgmlp.analysis.formats import SIGNIFICANT as SIGNIFICANT
from cpgmlp.analysis.formats import SMALLEST_FIXED as SMALLEST_FIXED
from cpgmlp.analysis.formats import is_missing as _missing
from cpgmlp.analysis.formats import (
    is_number,
    number,
    number_format,
    paper_value,
    ratio,
    signed,
)
from cpgmlp.analysis.formats import p_value as p_value
from cpgmlp.analysis.gait_files import REPORT_MEDIA
from cpgmlp.analysis.labels import present
from cpgmlp.analysis.reproduction import ABOVE, BELOW, REPRODUCES
from cpgmlp.analysis.robots import CONSISTENT, INCOMPLETE, INCONSISTENT
from cpgmlp.analysis.untrained import LEARNED, NOT_SHOWN_TO_LEARN
from cpgmlp.report import artefacts
from cpgmlp.training import trainers

PAGE_SECTIONS = ("config", "gaits", "quirks", "errata", "provenance", "files")
"""The ``id`` of every section of ``index.html`` that shows no table or figure file."""


def report_sections(config: Mapping[str, Any] | None = None) -> tuple[str, ...]:
    """The ``id`` of every section ``index.html`` of a report on ``config`` must hold (without
    a config: those every report has): the page's own and those showing the tables and
    figures (:mod:`cpgmlp.report.artefacts`)."""
    return (*PAGE_SECTIONS, *artefacts.sections(config))


def report_files(report_root: str | Path,
                 config: Mapping[str, Any] | None = None) -> list[Path]:
    """Every file a finished report on ``config`` consists of (without a config: the files
    every report has)."""
    root = Path(report_root)
    return [root / "index.html", root / METHODS_PAGE,
            *(root / "tables" / f"{name}{suffix}" for name in artefacts.names("table", None, config)
              for suffix in (".csv", ".tex")),
            *(root / "figures" / f"{name}{suffix}"
              for name in artefacts.names("figure", None, config)
              for suffix in (".png", ".pdf")),
            *gait_files(root)]


def gait_files(report_root: str | Path) -> list[Path]:
    """``gaits/gaits.csv`` and every video and picture it lists."""
    folder = Path(report_root) / "gaits"
    index = folder / "gaits.csv"
    if not index.is_file():
        return [index]
    table = pd.read_csv(index)
    return [index, *(folder / name for column in REPORT_MEDIA
                     for name in table[column])]


def check_report(report_root: str | Path) -> list[str]:
    """What a rendered report lacks: missing or empty files, and section ids absent from
    ``index.html``. An empty list means complete."""
    problems = [f"missing {path}" for path in report_files(report_root)
                if not path.is_file() or path.stat().st_size == 0]
    index = Path(report_root) / "index.html"
    if index.is_file():
        html = index.read_text(errors="replace")
        problems += [f"{index} lacks section id {name!r}" for name in report_sections()
                     if f'id="{name}"' not in html]
        if 'class="jp-InputArea' in html:
            problems.append(f"{index} shows code cells (render with --no-input)")
    return problems


ERRATA = (
    "The z kernel's c is 2000, not .002 (with .002 it would be a constant).",
    "The gym control term penalises the change of action, not its magnitude, and both penalties "
    "are squared sums, not L2 norms.",
    "R_s is a mean speed Δx/T in m/s, not a sum; R_k is the sum of step rewards divided by T.",
    "CMA-ES is not run with pure defaults: x0 = 0.5, σ0 = 0.5, tolfun = 0, tolflatfitness = 10.",
    "The CPG neighbourhoods follow module-tree distance (Table 1's 18/30/36 parameters), not "
    "Figure 2b's drawing (which would give 16/26/32).",
    "Table 2's caption says column A/B is metric B of the runs trained on A; its numbers are "
    "metric A of the runs trained on B, which is what we report.",
)
"""Paper errata where we follow the released code or the paper's own Table 1 (docs/methods.md
§3.5, §7)."""


def is_smoke(config: Mapping[str, Any]) -> bool:
    """Whether a config's numbers are not results: flagged smoke, or budgets below the paper's."""
    below = any(budget < trainers.get(name).default_budget
                for name, budget in config["budgets"].items())
    return bool(config.get("smoke")) or below


def report_title(config: Mapping[str, Any]) -> str:
    """The report's title: the config's name, for a smoke config that its numbers are not
    results, and for fewer seeds than the paper's how many."""
    title = (f"cpgmlp reproduction report: config {config['name']!r} "
             f"(quirk set {config['quirk_set']})")
    if is_smoke(config):
        return f"SMOKE TEST, numbers are not results. {title}"
    if len(config["seeds"]) < PAPER_SEEDS:
        title += f", {len(config['seeds'])} of the paper's {PAPER_SEEDS} seeds"
    return title


FLAG_MARK = "†"
"""Marks a number whose runs include a champion flagged by the physics checks."""

VERDICT_TONES: dict[str, str] = {
    **dict.fromkeys((HOLDS, REPRODUCES, LEARNED, CONSISTENT), "good"),
    **dict.fromkeys((FAILS, BELOW, ABOVE, NOT_SHOWN_TO_LEARN, INCONSISTENT, "rejected", "flagged"),
                    "bad"),
    **dict.fromkeys((NOT_SHOWN, INCOMPLETE), "open"),
    **dict.fromkeys((UNDECIDABLE, NOT_COMPARABLE, "not run"), "none")}
"""Every verdict word a table cell can hold (the claims', the fit to the paper's, the floors',
the servo identification's and the robots'), and its badge's tone."""


def badge(verdict: str) -> str:
    """A verdict as a badge that carries its word (the tone's colour and border are a second
    signal, never the only one): ``<span class="verdict verdict-good">holds</span>``."""
    return (f'<span class="verdict verdict-{VERDICT_TONES[verdict]}">'
            f"{html.escape(verdict)}</span>")


def side_by_side(comparison: pd.DataFrame, table: str) -> pd.DataFrame:
    """One half of Table 2 with each cell ours beside the paper's, for the report (HTML).

    ``comparison`` is :func:`cpgmlp.analysis.reproduction.comparison_table` (or
    :func:`cpgmlp.analysis.compare_with_paper`, which has no robust or fit columns). Columns: per
    Table 2 column ``robust`` (if there are robust values), ``recorded`` and ``paper``. Rows: per
    group ``median``, ``arch`` and ``n`` (our runs; the paper's 10 seeds), then, where the
    comparison has them, ``vs paper`` (our median over the paper's with its interval and the
    fit verdict, docs/methods.md §7.9) and ``last checkpoints`` (a PPO cell's median of its
    runs' last checkpoint evaluations). Our numbers by :func:`number`, the paper's as printed
    (:func:`paper_value`). A bold cell is ``<b>…</b>``, a starred median ends in ``*``, a cell
    we have no run of says ``not run``, a median whose runs include physics-flagged ones ends
    in :data:`FLAG_MARK` and its ``n`` says how many.
    """
    part = comparison[comparison["table"] == table]
    columns = list(dict.fromkeys(part["column"]))
    groups = list(dict.fromkeys(part["group"]))
    sides = {"robust": "robust", "recorded": "ours"} if "value_robust" in part else {
        "recorded": "ours"}
    rows = ["median", "arch", "n"]
    if "fit_ours" in part:
        rows.append("vs paper")
    if "checkpoint_median" in part and part["checkpoint_median"].notna().any():
        rows.append("last checkpoints")
    index = pd.MultiIndex.from_product([groups, rows])
    header = pd.MultiIndex.from_product([columns, [*sides, "paper"]])
    frame = pd.DataFrame("–", index=index, columns=header)
    for cell in part.itertuples():
        frame.loc[(cell.group, "n"), (cell.column, "paper")] = str(PAPER_SEEDS)
        for name, suffix in sides.items():
            _our_cell(frame, cell, name, suffix)
        if not _missing(cell.value_paper):
            frame.loc[(cell.group, "median"), (cell.column, "paper")] = _bold(
                f"{paper_value(cell.value_paper)}{'*' if cell.star_paper else ''}",
                bool(cell.bold_paper))
            frame.loc[(cell.group, "arch"), (cell.column, "paper")] = _bold(
                str(cell.arch_paper), bool(cell.bold_paper))
        if "last checkpoints" in rows and not _missing(cell.checkpoint_median):
            frame.loc[(cell.group, "last checkpoints"), (cell.column, "recorded")] = \
                number(cell.checkpoint_median)
    return frame


def _our_cell(frame: pd.DataFrame, cell: Any, name: str, suffix: str) -> None:
    """Fill one of our sides (recorded ``ours`` or ``robust``) of a Table 2 cell."""
    n, flagged = getattr(cell, f"n_{suffix}"), getattr(cell, f"flagged_{suffix}")
    frame.loc[(cell.group, "n"), (cell.column, name)] = (
        f"{n} ({flagged} flagged)" if flagged else str(n))
    value = getattr(cell, f"value_{suffix}")
    if not n or _missing(value):
        frame.loc[(cell.group, "median"), (cell.column, name)] = "not run" if not n else "–"
        return
    bold = bool(getattr(cell, f"bold_{suffix}"))
    star = "*" if bool(getattr(cell, f"star_{suffix}")) else ""
    mark = FLAG_MARK if flagged else ""
    frame.loc[(cell.group, "median"), (cell.column, name)] = \
        _bold(f"{number(value)}{star}{mark}", bold)
    frame.loc[(cell.group, "arch"), (cell.column, name)] = \
        _bold(str(getattr(cell, f"arch_{suffix}")), bold)
    fit = getattr(cell, f"fit_{suffix}", None)
    if isinstance(fit, str) and fit:
        frame.loc[(cell.group, "vs paper"), (cell.column, name)] = fit_text(
            getattr(cell, f"scale_{suffix}"), getattr(cell, f"estimate_{suffix}"),
            getattr(cell, f"low_{suffix}"), getattr(cell, f"high_{suffix}"), fit)


def fit_text(scale: str, estimate: float, low: float, high: float, fit: str) -> str:
    """A cell's fit to the paper's median (HTML), its verdict a :func:`badge`: ``×0.84
    (0.68–1.04) not shown`` for a ratio, ``+1.20 (-0.500 to +2.10) above`` for a difference."""
    verdict = badge(fit)
    if _missing(estimate):
        return verdict
    if scale == "ratio":
        interval = f'<span class="nowrap">({ratio(low, "")}–{ratio(high, "")})</span>'
        return f"{ratio(estimate)} {interval} {verdict}"
    return f"{signed(estimate)} ({signed(low)} to {signed(high)}) {verdict}"


@dataclass(frozen=True)
class Section:
    """One section of the report page as data: its id, its heading, what it shows and the notes
    that close it; :attr:`html` renders every section alike."""

    anchor: str
    title: str
    """The heading (HTML)."""
    body: str = ""
    """What the section shows after its heading (HTML: its tables or figure with their
    captions, or its text)."""
    notes: tuple[str, ...] = ()
    """Plain-text paragraphs that close the section."""
    shows: bool = False
    """Whether it shows a table or a figure (not text only)."""
    states_impact_scale: bool = False
    """Whether its own text says whether Parameter Impact is on the paper's scale."""
    level: int = 2
    """Its heading's level: 1 for the answer the page opens with, else 2."""

    @property
    def html(self) -> str:
        """``<section id=…><h2>title</h2>body<p>note</p>…</section>``."""
        notes = "".join(f"<p>{html.escape(note, quote=False)}</p>" for note in self.notes)
        return (f'<section id="{self.anchor}"><h{self.level}>{self.title}</h{self.level}>'
                f"{self.body}{notes}</section>")

    def noted(self, note: str) -> Section:
        """The section with ``note`` closing it."""
        return replace(self, notes=(*self.notes, note))


LONG_TABLE = 25
"""A table of more rows than this folds into a ``<details>`` on screen (open in print)."""
WIDE_TABLE = 12
"""A table of more columns than this and no more than 3 rows is shown transposed, one row per
column, so that it fits the screen and the page."""


def table_html(frame: pd.DataFrame, section: str, title: str, caption: str = "",
               index: bool = False, escape: bool = True, more: str = "") -> Section:
    """A report section holding one table (:func:`plain_table`, folded under ``title`` if
    long), its plain text ``caption`` escaped, then ``more`` (HTML: further tables of the same
    section)."""
    note = f"<p>{html.escape(caption, quote=False)}</p>" if caption else ""
    return Section(section, title, f"{plain_table(frame, index, escape, title)}{note}{more}",
                   shows=True)


def plain_table(frame: pd.DataFrame, index: bool = False, escape: bool = True,
                title: str = "") -> str:
    """A table in the paper's names (:func:`present`), no section around it: every number by
    its column's :func:`number_format`, every verdict a :func:`badge`, a break opportunity
    after each ``_`` of a header, a wide short table transposed (:data:`WIDE_TABLE`), and a
    long one (:data:`LONG_TABLE`) folded in a ``<details>`` whose summary gives ``title`` and
    its number of rows. ``escape=False``: the frame's text cells are HTML already."""
    cells = present(frame)
    cells = cells.apply(lambda column: column.map(_cell(number_format(column.name), escape)))
    if escape:
        cells = cells.rename(columns=_escape_label, index=_escape_label)
    rows = len(cells)
    if len(cells.columns) > WIDE_TABLE and 0 < rows <= 3 and not index:
        cells, index = cells.set_index(cells.columns[0]).T, True
    columns = len(cells.columns) + (cells.index.nlevels if index else 0)
    cells = cells.rename(columns=_breakable, index=_breakable if index else None)
    cells.columns.names = [_breakable(name) for name in cells.columns.names]
    cells.index.names = [_breakable(name) for name in cells.index.names]
    table = cells.to_html(
        index=index, escape=False, border=0, na_rep="–",
        classes=["wide"] if columns > WIDE_TABLE else None)
    if rows <= LONG_TABLE:
        return table
    label = f"{title}: {rows} rows" if title else f"Show all {rows} rows"
    return f"<details><summary>{label}</summary>{table}</details>"


def _cell(write: Callable[[Any], str], escape: bool) -> Callable[[Any], str]:
    """How one cell of a column becomes HTML: a number by ``write``, a verdict as a badge,
    other text escaped unless ``escape`` is false."""
    def cell(value: Any) -> str:
        if isinstance(value, str):
            text = value.strip()
            if text in VERDICT_TONES:
                return badge(text)
            return html.escape(value, quote=False) if escape else value
        if not is_number(value):
            return "–" if _missing(value) else html.escape(str(value), quote=False)
        return write(value)
    return cell


def _breakable(label: Any) -> Any:
    """A header label (HTML) with a line break allowed after each ``_`` of its text, not of its
    tags."""
    if not isinstance(label, str):
        return label
    return "".join(part if part.startswith("<") else part.replace("_", "_<wbr>")
                   for part in _TAG.split(label))


def _escape_label(label: Any) -> Any:
    return html.escape(label, quote=False) if isinstance(label, str) else label


def image_html(png: str | Path, alt: str) -> str:
    """A PNG embedded in the page."""
    data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}"/>'


def figure_html(png: str | Path, section: str, title: str, caption: str = "") -> Section:
    """A report section holding one figure, the PNG embedded (the page is self-contained),
    with links to its PNG and PDF files."""
    png = Path(png)
    return Section(section, title, f"<figure>{image_html(png, title)}<figcaption>{caption} "
                   f"(files: {file_links(png.parent.name, png.stem)})</figcaption></figure>",
                   shows=True)


def file_links(folder: str, name: str) -> str:
    """Links to a table's (``tables``) or a figure's (``figures``) files, relative to the page."""
    suffixes = (".csv", ".tex") if folder == "tables" else (".png", ".pdf")
    return ", ".join(f'<a href="{folder}/{name}{suffix}">{name}{suffix}</a>'
                     for suffix in suffixes)


def files_html(config: Mapping[str, Any] | None = None) -> Section:
    """The section linking every table and figure file of a report on ``config``."""
    tables = "".join(f"<li>{file_links('tables', a.name)}: {html.escape(a.about)}</li>"
                     for a in artefacts.of_kind("table", None, config))
    figures = "".join(f"<li>{file_links('figures', a.name)}: {html.escape(a.title)}</li>"
                      for a in artefacts.of_kind("figure", None, config))
    return Section("files", "Files of this report", "<p>Tables (tidy CSV at full precision, "
                   f"LaTeX as typeset):</p><ul>{tables}</ul><p>Figures (PNG, PDF):</p>"
                   f"<ul>{figures}</ul>")


def _bold(text: str, bold: bool) -> str:
    return f"<b>{text}</b>" if bold else text


STYLE = """
body { font-family: system-ui, sans-serif; max-width: 72rem; margin: 1rem auto; padding: 0 1rem;
       line-height: 1.4; text-align: left; }
section { margin: 1.5rem 0; overflow-x: auto; }
#answer { border: 2px solid #345; padding: 0.5em 1em; }
figcaption, p { max-width: 60rem; }
table { border-collapse: collapse; font-size: 0.85rem; margin: 0.5rem 0;
        font-variant-numeric: tabular-nums; }
th, td { padding: 0.2rem 0.5rem; border-bottom: 1px solid #ddd; text-align: left;
         vertical-align: top; overflow-wrap: normal; word-break: normal; hyphens: manual; }
th { background: #f4f4f4; }
img { max-width: 100%; height: auto; }
nav ol { columns: 2; }
.nowrap { white-space: nowrap; }
details > summary { cursor: pointer; font-weight: 600; margin: 0.5rem 0; }
.verdict { display: inline-block; padding: 0 0.3em; border: 1px solid; border-radius: 0.25em;
           white-space: nowrap; font-weight: 600; line-height: 1.25;
           -webkit-print-color-adjust: exact; print-color-adjust: exact; }
.verdict-good { background: #dcfce7; color: #14532d; border-color: #15803d; }
.verdict-bad { background: #fee2e2; color: #7f1d1d; border: 2px solid #b91c1c; }
.verdict-open { background: #fef9c3; color: #713f12; border-color: #a16207; border-style: dotted; }
.verdict-none { background: #f3f4f6; color: #374151; border-color: #6b7280; border-style: dashed; }
@media print {
  @page { size: A4 landscape; margin: 1cm; }
  body { max-width: none; margin: 0; padding: 0; }
  nav, video, details > summary { display: none; }
  details::details-content { content-visibility: visible; display: block; }
  section { overflow: visible; }
  h1, h2, h3, h4, p:has(+ img) { break-after: avoid; break-inside: avoid; }
  table { font-size: 0.6rem; }
  th, td { padding: 0.1rem 0.25rem; }
  table.wide { font-size: 0.5rem; }
  table.wide th, table.wide td { padding: 0.1rem 0.15rem; }
  figure, img, tr { break-inside: avoid; }
  img { max-height: 11cm; }
  figure img { max-height: 16cm; }
}
"""
"""The page's own style: nothing is fetched from outside, so it opens offline and prints."""

def page_html(title: str, sections: Sequence[Section], lead: Section | None = None) -> str:
    """The whole report page: ``lead`` (the answer box), then a table of contents linking to
    it and to each of the sections, every reference to docs/methods.md a link into the methods
    page shipped beside it."""
    entries = [section for section in (lead, *sections) if section is not None]
    contents = "".join(f'<li><a href="#{s.anchor}">{s.title}</a></li>' for s in entries)
    return _document(title, link_methods(lead.html if lead else "")
                     + f'<nav id="contents"><h2>Contents</h2><ol>{contents}</ol></nav>'
                     + link_methods("".join(section.html for section in sections)))


def _document(title: str, body: str) -> str:
    """A stand-alone HTML page with the report's style."""
    return ('<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>"
            f"{body}</body></html>\n")


METHODS_PAGE = "methods.html"
"""The methods (docs/methods.md) as shipped in every report folder, so that a report copied
alone keeps them."""
_METHODS_REFERENCE = re.compile(r"docs/methods\.md(?: §(\d+(?:\.\d+)*))?")
_TAG = re.compile(r"(<[^>]*>)")
_NUMBERED_HEADING = re.compile(r"<h([1-4])>(\d+(?:\.\d+)*)\.? ")
_SECTION_REFERENCE = re.compile(r"§(\d+(?:\.\d+)*)")
_PAPER_SIGN = "\u2e39"  # a placeholder sign no text of the methods uses
_PAPER_LINE = re.compile(r"^\*\*Paper:\*\*.*$", re.M)
_PAPER_REFERENCE = re.compile(r"paper's §|§\d+(?:\.\d+)* of the paper")


def section_anchor(number: str) -> str:
    """The id of the methods page's section ``number`` (``7.2`` -> ``s7.2``)."""
    return f"s{number}"


def link_methods(text: str) -> str:
    """HTML ``text`` with every ``docs/methods.md`` and ``docs/methods.md §n`` between its tags
    a link to the methods page (its section ``n``); inside a tag (an image's alt text, say)
    the reference reads ``methods §n``."""
    def link(match: re.Match[str]) -> str:
        anchor = f"#{section_anchor(match[1])}" if match[1] else ""
        return f'<a href="{METHODS_PAGE}{anchor}">{label(match)}</a>'

    def label(match: re.Match[str]) -> str:
        return f"methods §{match[1]}" if match[1] else "methods"

    return "".join(_METHODS_REFERENCE.sub(label if part.startswith("<") else link, part)
                   for part in _TAG.split(text))


def methods_html(markdown: str) -> str:
    """The methods page from docs/methods.md's text: every numbered heading with its anchor
    (:func:`section_anchor`) and every "§n" a link to it."""
    import mistune

    # The paper's own sections ("**Paper:** §3.3", "the paper's §4", "§3.4 of the paper") are
    # not this page's: their sign is held apart while the page's own are linked.
    markdown = _PAPER_LINE.sub(lambda m: m[0].replace("§", _PAPER_SIGN), markdown)
    markdown = _PAPER_REFERENCE.sub(lambda m: m[0].replace("§", _PAPER_SIGN), markdown)
    body = mistune.create_markdown(plugins=["table"])(markdown)
    body = _NUMBERED_HEADING.sub(
        lambda m: f'<h{m[1]} id="{section_anchor(m[2])}">{m[2]}{"." if "." not in m[2] else ""} ',
        body)
    body = _SECTION_REFERENCE.sub(lambda m: f'<a href="#{section_anchor(m[1])}">§{m[1]}</a>', body)
    body = body.replace(_PAPER_SIGN, "§")
    # The contents' links, written for a Markdown viewer (#7-analysis), to the anchors here.
    body = re.sub(r'href="#(\d+)-[^"]*"', lambda m: f'href="#{section_anchor(m[1])}"', body)
    return _document("Methods", body)


def write_methods(markdown_path: str | Path, report_root: str | Path) -> Path:
    """Write :data:`METHODS_PAGE` into ``report_root`` from the Markdown at ``markdown_path``."""
    path = Path(report_root) / METHODS_PAGE
    path.write_text(methods_html(Path(markdown_path).read_text()))
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """``[REPORT_ROOT]``: print what a rendered report lacks; exit 1 if anything."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) > 1 or any(arg.startswith("-") for arg in args):
        print("usage: python -m cpgmlp.report [REPORT_ROOT]", file=sys.stderr)
        return 2
    root = args[0] if args else "report/smoke"
    problems = check_report(root)
    for problem in problems:
        print(problem, file=sys.stderr)
    if not problems:
        print(f"{root}: complete ({len(report_files(root))} files, "
              f"{len(report_sections())} sections)")
    return 1 if problems else 0

