"""The rendered report in a real headless browser (Debian's chromium, driven by selenium): it
loads from the file system alone, every picture, video and link resolves, every section of its
contents exists, and printed to PDF (its text read back by ``pdf_text``) it keeps every word
whole, every heading with what follows and every table within the page.

The report is rendered by the workflow from a small smoke config (every group, one reward, two
seeds) into a temporary folder, or, where ``CPGMLP_BROWSER_REPORT`` names the ``index.html`` of a
report already rendered by the workflow (e.g. ``make smoke``'s ``report/smoke``), that one.
Without chromium the test skips, in CI it fails.
"""

import json
import os
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
import yaml

from cpgmlp.report import artefacts
from cpgmlp.report import page as report
from cpgmlp.training.configs import load_config
from pdf_text import pieces

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
WIDTH = 1400


def _browser_or_skip():
    missing = [path for path in (CHROMIUM, CHROMEDRIVER) if not Path(path).is_file()]
    if missing:
        message = f"no {' or '.join(missing)}: run `make system-test` (Debian's chromium)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory) -> Path:
    """``index.html`` of a report rendered by the workflow from a small smoke config, or the one
    ``CPGMLP_BROWSER_REPORT`` names."""
    _browser_or_skip()
    if given := os.environ.get("CPGMLP_BROWSER_REPORT"):
        page = Path(given)
        assert page.is_file(), f"CPGMLP_BROWSER_REPORT={given}: no such report page"
        return page
    folder = tmp_path_factory.mktemp("report")
    smoke = load_config(ROOT / "config" / "smoke.yaml")
    config = {**smoke, "name": "browser", "rewards": ["speed"],
              "conditions": ["cma-cpg-0", "cma-mlp-0-0", "ppo-mlp-0-0"], "seeds": [1, 2],
              "data_root": str(folder / "data"), "report_root": str(folder / "report")}
    (folder / "browser.yaml").write_text(yaml.safe_dump(config))
    (folder / "docs").symlink_to(ROOT / "docs")  # the report links to docs/methods.md
    result = subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--configfile",
                             "browser.yaml", "--cores", "2"], cwd=folder, capture_output=True,
                            text=True, check=False, timeout=1200)
    assert result.returncode == 0, result.stderr[-3000:]
    return folder / "report" / "index.html"


@pytest.fixture(scope="module")
def browser():
    _browser_or_skip()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu",
                     "--disable-dev-shm-usage", f"--window-size={WIDTH},1000"):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def _requested_urls(driver) -> list[str]:
    """Every URL the page requested, from the DevTools network log."""
    events = [json.loads(entry["message"])["message"] for entry in driver.get_log("performance")]
    return [event["params"]["request"]["url"] for event in events
            if event["method"] == "Network.requestWillBeSent"]


def test_the_report_loads_offline_and_everything_in_it_resolves(rendered, browser):
    browser.get(rendered.as_uri())
    requested = _requested_urls(browser)
    assert requested, "the network log recorded nothing"
    outside = [url for url in requested if urlparse(url).scheme not in ("file", "data")]
    assert outside == []

    broken_images = browser.execute_script(
        "return [...document.images].filter(i => !i.complete || i.naturalWidth === 0)"
        ".map(i => i.alt || i.src.slice(0, 80));")
    assert broken_images == []
    assert browser.execute_script("return document.images.length;") >= len(
        artefacts.names("figure"))

    links = browser.execute_script(
        "return [...document.querySelectorAll('a[href], video source[src], video[src]')]"
        ".map(e => e.getAttribute('href') || e.getAttribute('src'));")
    anchors = [link[1:] for link in links if link.startswith("#")]
    files = [link for link in links if not link.startswith("#")]
    assert all(urlparse(link).scheme in ("", "file") for link in files), files
    missing = [link for link in files
               if not (rendered.parent / unquote(urlparse(link).path)).resolve().is_file()]
    assert missing == []
    ids = set(browser.execute_script("return [...document.querySelectorAll('[id]')]"
                                     ".map(e => e.id);"))
    assert set(anchors) - ids == set()
    contents = browser.execute_script(
        "return [...document.querySelectorAll('#contents a')].map(a => a.hash.slice(1));")
    assert set(report.report_sections()) <= set(contents) <= ids
    for name in artefacts.names("table"):  # every table's files are linked
        assert f"tables/{name}.csv" in files and f"tables/{name}.tex" in files

    width = browser.execute_script("return document.documentElement.scrollWidth;")
    assert width <= WIDTH  # wide tables scroll inside their section, not the page


def test_every_table_is_in_a_section_and_no_text_shows_a_raw_tag(rendered, browser):
    browser.get(rendered.as_uri())
    loose = browser.execute_script(
        "return [...document.querySelectorAll('table')].filter(t => !t.closest('section'))"
        ".length;")
    assert loose == 0
    text = browser.execute_script("return document.body.innerText;")
    assert "<b>" not in text and "</" not in text
    source = rendered.read_text()
    assert re.findall(r"<[\s\d=≤]", source) == []  # every "<" of the text is escaped


def test_every_video_has_a_poster_and_plays_at_the_control_rate(rendered, browser):
    import imageio.v3 as iio

    browser.get(rendered.as_uri())
    videos = browser.execute_script(
        "return [...document.querySelectorAll('video')].map(v => [v.getAttribute('src'), "
        "v.getAttribute('poster')]);")
    assert videos
    for src, poster in videos:
        assert poster and (rendered.parent / poster).is_file(), src
        assert iio.immeta(rendered.parent / src, plugin="FFMPEG")["fps"] >= 20, src


def test_every_methods_reference_links_into_the_shipped_methods_page(rendered, browser):
    methods = rendered.parent / report.METHODS_PAGE
    assert methods.is_file()
    browser.get(rendered.as_uri())
    text = browser.execute_script("return document.body.innerText;")
    assert "docs/methods.md §" not in text  # every reference is a link
    targets = browser.execute_script(
        "return [...document.querySelectorAll('a[href^=\"methods.html\"]')]"
        ".map(a => a.getAttribute('href'));")
    assert any("#s" in target for target in targets)
    browser.get(methods.as_uri())
    ids = set(browser.execute_script("return [...document.querySelectorAll('[id]')]"
                                     ".map(e => e.id);"))
    anchors = {target.split("#", 1)[1] for target in targets if "#" in target}
    assert anchors <= ids
    inner = browser.execute_script(
        "return [...document.querySelectorAll('a[href^=\"#\"]')].map(a => a.hash.slice(1));")
    assert inner and set(inner) <= ids  # the methods page's own "§n" links resolve


def test_the_printed_report_shows_every_figure_and_table_unclipped(rendered, browser):
    import base64

    browser.get(rendered.as_uri())
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
    hidden = browser.execute_script(
        "return [...document.querySelectorAll('table, img')].filter(e => "
        "e.offsetWidth === 0 || e.offsetHeight === 0).map(e => e.tagName + ' ' + "
        "(e.alt || e.closest('section').id));")
    assert hidden == []
    clipped = browser.execute_script(
        "return [...document.querySelectorAll('section')].filter(s => "
        "s.scrollWidth > s.clientWidth + 1).map(s => s.id);")
    assert clipped == []
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
    pdf = base64.b64decode(browser.print_page())
    assert pdf.startswith(b"%PDF") and pdf.count(b"/Subtype /Image") >= len(
        artefacts.names("figure"))


PAGE_TEXT = """
const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT), texts = [];
while (walker.nextNode()) {
  const node = walker.currentNode;
  if (!node.parentElement.closest('nav, summary, video')) texts.push(node.data);
}
return texts;"""
"""Every text of the page that print shows: all but the contents, the folds' summaries (every
fold is open) and the videos."""
_BREAKS = re.compile(r"[ \t\r\n]+|(?<=[-–—/_])")


def _words(text: str) -> list[str]:
    """A text's words, cut where a line may break: at spaces and after a hyphen, a dash, a slash
    or an underscore (a header's ``<wbr>``)."""
    return [word for word in _BREAKS.split(text) if word]


def test_the_printed_report_keeps_words_whole_and_headings_with_what_follows(rendered, browser):
    """Print the page on A4 landscape, as its style asks, and read the PDF's text back: every
    printed word is a word of the page (none is split inside, as ``overflow-wrap: anywhere``
    split "does not hold" into "doe s not hol d"), every word of the page is printed (the
    long tables' folds open, nothing clipped), every verdict badge is printed whole on one
    line, no page ends with a heading, and the page prints at its own scale (Chromium shrinks
    every page when anything is wider than the paper)."""
    import base64

    from selenium.webdriver.common.print_page_options import PrintOptions

    browser.get(rendered.as_uri())
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
    page_words = {word for text in browser.execute_script(PAGE_TEXT) for word in _words(text)}
    badges = Counter(browser.execute_script(
        "return [...document.querySelectorAll('.verdict')].map(b => b.textContent);"))
    headings = browser.execute_script(
        "return [...document.querySelectorAll('h1, h2, h3, h4')].map(h => "
        "[h.textContent, parseFloat(getComputedStyle(h).fontSize)]);")
    browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
    options = PrintOptions()
    options.orientation, options.page_width, options.page_height = "landscape", 21.0, 29.7
    printed = pieces(base64.b64decode(browser.print_page(options)))

    words = {word for piece in printed for word in _words(piece.text)}
    assert words - page_words == set()  # no word split inside
    assert page_words - words == set()  # nothing folded away or cut off
    assert badges["does not hold"] + badges["not decidable"] > 0  # the claims' verdicts
    whole = Counter(piece.text for piece in printed if piece.text in badges)
    assert whole >= badges

    points = 0.75  # per CSS pixel
    assert max(piece.size for piece in printed) == pytest.approx(
        points * max(size for _, size in headings), rel=1e-3)

    def is_heading(piece) -> bool:
        return bool(piece.text) and any(
            piece.size == pytest.approx(points * size, rel=1e-3) and piece.text in text
            for text, size in headings)

    last = max(piece.page for piece in printed)
    feet = {page: min((p for p in printed if p.page == page), key=lambda p: p.bottom)
            for page in range(1, last)}
    stranded = {page: foot.text for page, foot in feet.items() if is_heading(foot)}
    assert stranded == {}
