"""The built report: a clean build, complete pages, working links, and what a browser shows."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import unquote, urlsplit

import pytest

from rl687.report.pdf import CHROMIUM, CHROMIUM_ARGS

pytestmark = pytest.mark.site

if TYPE_CHECKING:
    from conftest import BuiltSite

# URL schemes that never leave the machine.
LOCAL_SCHEMES = {"file", "data", "blob", "about"}
# Links that are not files: other schemes, and in-page anchors.
NON_FILE_HREF = re.compile(r"^(?:[a-zA-Z][a-zA-Z0-9+.-]*:|#|$)")
# Sphinx's top-level index.html only redirects to the root page.
META_REFRESH = re.compile(r'<meta http-equiv="refresh" content="\d+;\s*url=([^"]+)"', re.IGNORECASE)


class _Links(HTMLParser):
    """Collect ``<img src>`` and every ``href``/``src`` of one html file."""

    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for name, value in attrs:
            if value is None:
                continue
            if tag == "img" and name == "src":
                self.images.append(value)
            elif name in ("href", "src"):
                self.links.append(value)


def _links_of(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8"))
    return parser


def _target(html_file: Path, url: str) -> Path:
    """The file that a relative URL in ``html_file`` points to (fragment and query dropped)."""
    target = html_file.parent / unquote(urlsplit(url).path)
    return target / "index.html" if url.split("#")[0].endswith("/") else target


def _html_files(site: BuiltSite) -> list[Path]:
    return sorted(
        p for p in site.html.rglob("*.html") if "_static" not in p.relative_to(site.html).parts
    )


def _refresh_target(html_file: Path) -> str | None:
    match = META_REFRESH.search(html_file.read_text(encoding="utf-8"))
    return match.group(1) if match else None


def _screenshot_name(site: BuiltSite, html_file: Path) -> str:
    return str(html_file.relative_to(site.html).with_suffix("")).replace("/", "__") + ".png"


# -- the build ------------------------------------------------------------------------------


def test_build_succeeds(built_site: BuiltSite) -> None:
    lines = built_site.output.splitlines()
    problems = [line for line in lines if re.search(r"WARNING|ERROR|Error|Exception", line)]
    assert built_site.returncode == 0, (
        f"{' '.join(built_site.command)} exited with {built_site.returncode}.\n"
        "Problems reported:\n" + "\n".join(problems) + "\n\nLast lines:\n" + "\n".join(lines[-40:])
    )


def test_build_has_no_warnings(built_site: BuiltSite) -> None:
    warnings = [line for line in built_site.output.splitlines() if "WARNING" in line]
    assert not warnings, "\n".join(warnings)


def test_every_toc_page_has_html(built_site: BuiltSite) -> None:
    missing = [page for page in built_site.pages if not built_site.html_file(page).is_file()]
    assert not missing, f"pages in _toc.yml without html: {missing}"
    index = built_site.html / "index.html"
    assert index.is_file()
    target = _refresh_target(index)
    if target is not None:
        assert _target(index, target).is_file(), f"index.html redirects to missing {target}"


def test_every_image_exists(built_site: BuiltSite) -> None:
    broken = []
    for html_file in _html_files(built_site):
        for src in _links_of(html_file).images:
            if src.startswith("data:"):
                continue
            if NON_FILE_HREF.match(src) or not _target(html_file, src).is_file():
                broken.append(f"{html_file.relative_to(built_site.html)}: {src}")
    assert not broken, "images that are not files of the site:\n" + "\n".join(broken)


def test_every_internal_link_resolves(built_site: BuiltSite) -> None:
    broken = []
    for html_file in _html_files(built_site):
        for url in _links_of(html_file).links:
            if NON_FILE_HREF.match(url):
                continue
            if not _target(html_file, url).exists():
                broken.append(f"{html_file.relative_to(built_site.html)}: {url}")
    assert not broken, "links to files that do not exist:\n" + "\n".join(broken)


# -- in a browser ---------------------------------------------------------------------------

# Runs in the page once it has loaded: waits for MathJax (when the page has math)
# to finish typesetting, then reports what did not render.
_RENDER_REPORT = """
async () => {
  // TeX that MathJax could not parse becomes an <merror>; an undefined macro
  // becomes red <mtext> (its "noundefined" extension).
  const mathErrors = () => {
    const errors = [];
    const items = window.MathJax && MathJax.startup && MathJax.startup.document
      ? Array.from(MathJax.startup.document.math) : [];
    for (const item of items) {
      item.root.walkTree((node) => {
        if (node.isKind("merror") ||
            (node.isKind("mtext") && node.attributes.get("mathcolor") === "red")) {
          errors.push(item.math.slice(0, 80));
        }
      });
    }
    return errors;
  };
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  const images = Array.from(document.images);
  return {
    brokenImages: images
      .filter((img) => !(img.complete && img.naturalWidth > 0))
      .map((img) => img.getAttribute("src")),
    untypesetMath: Array.from(document.querySelectorAll(".math"))
      .filter((el) => !el.querySelector("mjx-container"))
      .map((el) => el.textContent.slice(0, 80)),
    mathErrors: mathErrors(),
  };
}
"""


@pytest.fixture(scope="module")
def browser_context():
    if not CHROMIUM.is_file():
        pytest.fail(
            f"{CHROMIUM} is missing: `make browser` installs Debian's chromium "
            "(apt-get install chromium), which the browser checks drive through playwright.",
            pytrace=False,
        )
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=list(CHROMIUM_ARGS))
        context = browser.new_context(viewport={"width": 1280, "height": 900})
        yield context
        context.close()
        browser.close()


def _problems_in_browser(context, site: BuiltSite, html_file: Path) -> list[str]:
    """Open one page from ``file://`` and list everything that went wrong."""
    problems: list[str] = []

    def on_console(message) -> None:
        if message.type == "error":
            problems.append(f"console error: {message.text}")

    def on_request(request) -> None:
        if urlsplit(request.url).scheme not in LOCAL_SCHEMES:
            problems.append(f"network request: {request.url}")

    page = context.new_page()
    page.on("console", on_console)
    page.on("pageerror", lambda error: problems.append(f"page error: {error}"))
    page.on("request", on_request)
    page.on("requestfailed", lambda r: problems.append(f"failed request: {r.url} {r.failure}"))
    try:
        page.goto(html_file.as_uri(), wait_until="load")
        if _refresh_target(html_file) is not None:
            page.wait_for_url(lambda url: url != html_file.as_uri(), wait_until="load")
        report = page.evaluate(_RENDER_REPORT)
        problems += [f"image not rendered: {src}" for src in report["brokenImages"]]
        problems += [f"math not typeset: {tex}" for tex in report["untypesetMath"]]
        problems += [f"math error: {error}" for error in report["mathErrors"]]
        page.evaluate("window.scrollTo(0, 0)")
        screenshots = site.root / "_build" / "screenshots"
        screenshots.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=screenshots / _screenshot_name(site, html_file), full_page=True)
    finally:
        page.close()
    return problems


def test_toc_page_renders_in_browser(browser_context, built_site: BuiltSite, toc_page: str) -> None:
    html_file = built_site.html_file(toc_page)
    assert html_file.is_file(), f"{toc_page} was not built"
    problems = _problems_in_browser(browser_context, built_site, html_file)
    assert not problems, f"{toc_page}:\n" + "\n".join(problems)


def test_other_pages_render_in_browser(browser_context, built_site: BuiltSite) -> None:
    toc_files = {built_site.html_file(page) for page in built_site.pages}
    others = [f for f in _html_files(built_site) if f not in toc_files]
    assert others, "expected the index, search and module pages"
    problems = []
    for html_file in others:
        name = html_file.relative_to(built_site.html)
        problems += [
            f"{name}: {p}" for p in _problems_in_browser(browser_context, built_site, html_file)
        ]
    assert not problems, "\n".join(problems)


# -- what a reader sees: tables, figures, the audit ------------------------------------------

# A pipe table that was not turned into a table: a line of |---| cells in the text.
_RAW_TABLE = re.compile(r"\|\s*:?-{3,}:?\s*\|")


class _Page(HTMLParser):
    """Collect a page's text outside code, its images with alt text, figures and tables."""

    def __init__(self) -> None:
        super().__init__()
        self.text: list[str] = []
        self.images: list[dict[str, str]] = []
        self.figures: list[dict] = []
        self.tables: list[int] = []  # body rows of each table
        self._skip = 0
        self._in_caption = False
        self._in_tbody = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        if tag in ("pre", "code", "script", "style"):
            self._skip += 1
        elif tag == "img":
            self.images.append(a)
            if self.figures and self.figures[-1]["open"]:
                self.figures[-1]["images"] += 1
        elif tag == "figure":
            self.figures.append({"id": a.get("id", ""), "caption": "", "images": 0, "open": True})
        elif tag == "figcaption":
            self._in_caption = True
        elif tag == "table":
            self.tables.append(0)
        elif tag == "tbody":
            self._in_tbody = True
        elif tag == "tr" and self._in_tbody and self.tables:
            self.tables[-1] += 1

    def handle_endtag(self, tag: str) -> None:
        if tag in ("pre", "code", "script", "style"):
            self._skip -= 1
        elif tag == "figcaption":
            self._in_caption = False
        elif tag == "figure" and self.figures:
            self.figures[-1]["open"] = False
        elif tag == "tbody":
            self._in_tbody = False

    def handle_data(self, data: str) -> None:
        if self._skip:
            return
        self.text.append(data)
        if self._in_caption and self.figures:
            self.figures[-1]["caption"] += data


def _page(path: Path) -> _Page:
    parser = _Page()
    parser.feed(path.read_text(encoding="utf-8"))
    return parser


def _generated_pages(site: BuiltSite) -> list[Path]:
    return [site.html_file(p) for p in site.pages if "_generated" in p]


def test_no_page_shows_markdown_table_syntax_as_text(built_site: BuiltSite) -> None:
    raw = []
    for html_file in _html_files(built_site):
        text = "\n".join(_page(html_file).text)
        if _RAW_TABLE.search(text):
            raw.append(str(html_file.relative_to(built_site.html)))
    assert not raw, f"pages with a table rendered as text: {raw}"


def test_every_image_has_alt_text_that_is_not_a_file_name(built_site: BuiltSite) -> None:
    bad = []
    for html_file in _generated_pages(built_site):
        for img in _page(html_file).images:
            alt = img.get("alt", "").strip()
            if len(alt) < 20 or re.search(r"\.(png|svg|jpe?g)$", alt) or alt == img.get("src"):
                bad.append(f"{html_file.name}: {img.get('src')} alt={alt!r}")
    assert not bad, "images without a description:\n" + "\n".join(bad)


def test_every_result_figure_is_a_captioned_labelled_figure(built_site: BuiltSite) -> None:
    problems = []
    for html_file in _generated_pages(built_site):
        page = _page(html_file)
        in_figures = sum(f["images"] for f in page.figures)
        if in_figures != len(page.images):
            problems.append(
                f"{html_file.name}: {len(page.images) - in_figures} image(s) outside a figure"
            )
        for f in page.figures:
            if not f["id"].startswith("fig-"):
                problems.append(f"{html_file.name}: a figure without a label ({f['id']!r})")
            if not re.search(r"(Study figs?\. \d|Not in the study)", f["caption"]):
                problems.append(f"{html_file.name}: {f['id']} does not name the study's figure")
    assert not problems, "\n".join(problems)


def test_algorithm_page_captions_give_the_runs(built_site: BuiltSite) -> None:
    page = _page(built_site.html_file("book/_generated/sarsa_cartpole"))
    assert page.figures
    for f in page.figures:
        assert re.search(r"over \d+ (independent )?runs", f["caption"]), f["caption"]


def test_the_audit_is_an_overview_with_the_claims_on_no_runs_apart(built_site: BuiltSite) -> None:
    from rl687.study.claims import load_claims

    html_file = built_site.html_file("book/_generated/audit")
    page = _page(html_file)
    claims = load_claims()
    measured = [c for c in claims if c.measured]
    textual = [c for c in claims if c.textual]
    unseen = [c for c in claims if not c.checkable]
    exact = len(claims) - len(measured) - len(textual) - len(unseen)
    # and, folded among the claims' details, the margins: a row for each kind of measure
    from rl687.study.margins import KINDS

    assert page.tables == [len(measured), exact, len(textual), len(unseen), len(KINDS)]
    text = " ".join(page.text)
    for verdict in ("holds", "does not hold", "inconsistent", "not checkable"):
        assert verdict in text
    # every row links to how it was measured, a claim's detail folded under its number
    html = html_file.read_text(encoding="utf-8")
    for claim in claims:
        assert f'id="audit-{claim.id}"' in html, claim.id
    # one folded detail per claim, and the folded margins
    assert html.count('<details class="sd-sphinx-override sd-dropdown') == len(claims) + 1
    assert 'id="audit-margins"' in html


# -- the audit at a glance: its height, its rows' verdicts, the first page's findings -------

#: The audit page's height at 1280 px, at most: an overview on a screen or two, the detail
#: of each claim folded below it.
AUDIT_HEIGHT = 15_000


def _height_and_overflow(context, html_file: Path, width: int) -> tuple[int, int]:
    page = context.new_page()
    try:
        page.set_viewport_size({"width": width, "height": 900})
        page.goto(html_file.as_uri(), wait_until="load")
        return page.evaluate(
            "() => [document.documentElement.scrollHeight,"
            " document.documentElement.scrollWidth - document.documentElement.clientWidth]"
        )
    finally:
        page.close()


def test_the_audit_page_is_at_most_15000_px_tall_and_fits_a_phone(
    browser_context, built_site: BuiltSite
) -> None:
    html_file = built_site.html_file("book/_generated/audit")
    height, _ = _height_and_overflow(browser_context, html_file, 1280)
    assert height <= AUDIT_HEIGHT, f"the audit page is {height} px tall at 1280 px"
    for page in ("book/_generated/audit", "book/intro"):
        _, overflow = _height_and_overflow(browser_context, built_site.html_file(page), 390)
        assert overflow <= 1, f"{page} is {overflow} px wider than a 390 px screen"


def test_a_link_to_a_claim_opens_its_folded_detail(browser_context, built_site: BuiltSite) -> None:
    from rl687.study.claims import load_claims

    claim = next(c for c in load_claims() if c.measured)
    page = browser_context.new_page()
    try:
        url = built_site.html_file("book/_generated/audit").as_uri() + f"#audit-{claim.id}"
        page.goto(url, wait_until="load")
        opened = page.evaluate(
            "(id) => { const el = document.getElementById(id);"
            " const d = el.tagName === 'DETAILS' ? el : el.nextElementSibling;"
            " return d && d.tagName === 'DETAILS' && d.open; }",
            f"audit-{claim.id}",
        )
        assert opened, f"#audit-{claim.id} does not open its detail"
    finally:
        page.close()


_BADGE = re.compile(r"^\{bdg-[a-z]+\}`([a-z ]+)`(?: \*\*(?:changed|differs)\*\*)? ?")
_INTERVAL = re.compile(r"([+−-]?[\d,.]+|–) \[([+−-]?[\d,.]+|–), ([+−-]?[\d,.]+|–|later)\]")


def _top_level_split(text: str, sep: str) -> list[str]:
    """``text`` split at ``sep`` outside brackets."""
    out, depth, start, i = [], 0, 0, 0
    while i < len(text):
        ch = text[i]
        depth += ch in "(["
        depth -= ch in ")]"
        if depth == 0 and text.startswith(sep, i):
            out.append(text[start:i])
            i += len(sep)
            start = i
            continue
        i += 1
    return [*out, text[start:]]


def _number(text: str) -> float:
    if text in ("–", "later"):
        return float("inf") if text == "later" else float("nan")
    return float(text.replace(",", "").replace("−", "-"))


def _part_verdict(part: str) -> str:
    """A part's verdict recomputed from its value and, in its last brackets, its rule."""
    import numpy as np

    from rl687.analysis.intervals import Interval
    from rl687.study.comparing import best_verdict, combine
    from rl687.study.judging import scalar_verdict

    part = _top_level_split(part, " — ")[0].strip()  # a caveat says why, it decides nothing
    if part.endswith(")"):
        depth, i = 0, len(part) - 1
        while True:
            depth += part[i] == ")"
            depth -= part[i] == "("
            if depth == 0:
                break
            i -= 1
        value, test = part[:i].strip(), part[i + 1 : -1]
    else:
        value, test = part, ""
    if test.startswith("margin ±"):
        what, _, counted = test.split("; ", 1)[1].partition(": ")
        words = {
            w: int(k) for k, w in (x.split(" ", 1) for x in counted.split(" of ")[0].split(", "))
        }
        if what == "rivals":
            names = {"beaten": "better", "tied": "tied", "undecided": "undecided", "ahead": "worse"}
            return best_verdict([names[w] for w, k in words.items() for _ in range(k)])
        names = {"hold": "holds", "fail": "does not hold", "undecided": "undecided"}
        return combine([names[w] for w, k in words.items() for _ in range(k)])
    if not test:  # a timed outcome, written as its side of the threshold
        return "holds" if value.split(": ")[-1].startswith("at or") else "does not hold"
    name, _, given = test.partition(" ")
    rule = {
        "in": lambda: {"between": [float(x) for x in given.strip("[]").split(", ")]},
        "≥": lambda: {"at_least": float(given)},
        "≤": lambda: {"at_most": float(given)},
        "=": lambda: {"equals": float(given)},
    }[name]()
    dtype = np.float32 if "(float32)" in value else None
    found = _INTERVAL.search(value)
    if found:
        est, lo, hi = (_number(x) for x in found.groups())
    elif "diverged in every run" in value:
        est = lo = hi = float("nan")
    elif "no median" in value:
        least = re.search(r"at least (-?[\d,.]+)", value)
        lo = _number(least.group(1)) if least else float("nan")
        est, lo, hi = (
            float("inf"),
            float("inf") if "later than the end of the runs" in value else lo,
            float("inf"),
        )
    else:
        est = lo = hi = _number(value.split(": ")[-1].split(" ")[0])
        if dtype is not None:  # written at float32's precision: the float32 it names
            est = lo = hi = float(np.float32(est))
    return scalar_verdict(Interval(est, lo, hi, 0, "t"), rule, dtype=dtype)


def _cell_verdict(numbers: str) -> str:
    """A claim's verdict recomputed from its cell: every part must hold, readings may split."""
    from rl687.study.comparing import combine
    from rl687.study.judging import combine_readings

    readings = _top_level_split(numbers, " / ")
    verdicts = []
    for reading in readings:
        m = re.match(r"^\*[^*]+\* \([a-z ]+\): ", reading)
        body = reading[m.end() :] if m else reading
        verdicts.append(combine([_part_verdict(p) for p in _top_level_split(body, "; ")]))
    return combine_readings(verdicts)


def _audit_rows(built_site: BuiltSite) -> dict[str, list[str]]:
    """The cells of each row of the audit's tables, as the executed notebook renders them."""
    import nbformat

    path = built_site.root / "book" / "_generated" / "audit.ipynb"
    rows = {}
    for cell in nbformat.read(path, as_version=4).cells:
        for out in cell.get("outputs", []):
            for line in out.get("data", {}).get("text/markdown", "").splitlines():
                m = re.match(r"\| \[\d+\]\(#audit-([a-z0-9-]+)\) \|", line)
                if m:
                    rows[m.group(1)] = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
    return rows


def test_every_badge_of_the_audit_follows_from_the_numbers_its_row_shows(
    built_site: BuiltSite,
) -> None:
    wrong = []
    checked = 0
    for cid, cells in _audit_rows(built_site).items():
        for cell in cells[2:]:
            badge = _BADGE.match(cell)
            if not badge:
                continue  # the study's text against itself: nothing to recompute
            again = _cell_verdict(cell[badge.end() :].replace("\\|", "|"))
            checked += 1
            if again != badge.group(1):
                wrong.append(f"{cid}: shows {badge.group(1)}, its numbers say {again}: {cell}")
    assert checked > 60
    assert not wrong, "\n".join(wrong)


def test_the_first_pages_findings_are_the_audits_numbers(built_site: BuiltSite) -> None:
    from rl687.study.claims import load_claims

    findings = (built_site.root / "book" / "_generated" / "audit_findings.md").read_text("utf-8")
    intro = " ".join(_page(built_site.html_file("book/intro")).text)
    rows = _audit_rows(built_site)
    key = [c for c in load_claims() if c.key]
    assert key
    for c in key:
        line = next(x for x in findings.splitlines() if f"<audit-{c.id}>" in x)
        thirty = rows[c.id][3]  # the row's verdict at the second number of runs
        badge = _BADGE.match(thirty)
        assert badge.group(1) in line
        assert re.search(r"\d+ runs", line)
        # each part's value, as the row gives it, is in the sentence and on the first page
        numbers = re.sub(r"^\*[^*]+\* \([a-z ]+\): ", "", thirty[badge.end() :])
        for reading in _top_level_split(numbers, " / "):
            reading = re.sub(r"^\*[^*]+\* \([a-z ]+\): ", "", reading)
            for part in _top_level_split(reading, "; "):
                value = _top_level_split(part, " — ")[0].rsplit(" (", 1)[0].split(": ", 1)[-1]
                assert value in line, (c.id, value, line)
                shown = _INTERVAL.search(value)
                assert (shown.group(0) if shown else value) in intro, (c.id, value)
