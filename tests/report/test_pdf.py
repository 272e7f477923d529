"""The report as one PDF: it opens, has its contents, a page per document, every figure
at print resolution, the audit's table whole, numbered pages; and the site links it.

The PDF is printed once per session from the built site's notebooks
(`rl687.report.pdf.build_pdf`: the single-page build, then chromium).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from bs4 import BeautifulSoup
from PIL import Image
from pypdf import PdfReader
from pypdf.generic import ContentStream

from rl687.cli import commands as cli
from rl687.report.pdf import CHROMIUM, PDF_NAME, PdfError, build_pdf, print_to_pdf
from rl687.study.judging import VERDICTS

pytestmark = pytest.mark.site

if TYPE_CHECKING:
    from conftest import BuiltSite

# Figures are printed with at least this many pixels per inch.
PRINT_PPI = 150
AUDIT_PAGE = "book/_generated/audit"


def _words(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


def _title(html_file: Path) -> str:
    """The page's own title: its first heading, without the '#' of the heading link."""
    soup = BeautifulSoup(html_file.read_text(encoding="utf-8"), "html.parser")
    heading = soup.select_one("article h1")
    assert heading is not None, f"{html_file} has no <h1>"
    for link in heading.select(".headerlink"):
        link.decompose()
    return _words(heading.get_text())


def _multiply(m: tuple[float, ...], n: tuple[float, ...]) -> tuple[float, ...]:
    """The PDF matrix product m × n (m applied first)."""
    a, b, c, d, e, f = m
    A, B, C, D, E, F = n
    return (
        a * A + b * C,
        a * B + b * D,
        c * A + d * C,
        c * B + d * D,
        e * A + f * C + E,
        e * B + f * D + F,
    )


def _placed_images(reader: PdfReader, content, resources, ctm, out: list) -> None:
    """Append (width px, height px, pixels per inch) for each image drawn by ``content``."""
    xobjects = resources.get("/XObject", {}) if resources is not None else {}
    xobjects = xobjects.get_object() if hasattr(xobjects, "get_object") else xobjects
    stack = []
    for operands, operator in ContentStream(content, reader).operations:
        if operator == b"q":
            stack.append(ctm)
        elif operator == b"Q":
            ctm = stack.pop()
        elif operator == b"cm":
            ctm = _multiply(tuple(float(v) for v in operands), ctm)
        elif operator == b"Do":
            xobject = xobjects[operands[0]].get_object()
            if xobject["/Subtype"] == "/Image":
                width_in = math.hypot(ctm[0], ctm[1]) / 72
                out.append(
                    (int(xobject["/Width"]), int(xobject["/Height"]), xobject["/Width"] / width_in)
                )
            elif xobject["/Subtype"] == "/Form":
                matrix = tuple(float(v) for v in xobject.get("/Matrix", (1, 0, 0, 1, 0, 0)))
                _placed_images(
                    reader, xobject, xobject.get("/Resources"), _multiply(matrix, ctm), out
                )


@pytest.fixture(scope="session")
def report_pdf(built_site: BuiltSite) -> Path:
    if not CHROMIUM.is_file():
        pytest.fail(
            f"{CHROMIUM} is missing: `make browser` installs Debian's chromium", pytrace=False
        )
    try:
        return build_pdf(built_site.root)
    except PdfError as err:
        pytest.fail(f"the PDF could not be made: {err}", pytrace=False)


@pytest.fixture(scope="session")
def reader(report_pdf: Path) -> PdfReader:
    return PdfReader(report_pdf)


@pytest.fixture(scope="session")
def page_texts(reader: PdfReader) -> list[str]:
    return [_words(page.extract_text()) for page in reader.pages]


@pytest.fixture(scope="session")
def titles(built_site: BuiltSite) -> dict[str, str]:
    """The title of every document of the table of contents, in its order."""
    return {page: _title(built_site.html_file(page)) for page in built_site.pages}


def _outline(reader: PdfReader) -> list[tuple[str, int]]:
    """The PDF's bookmarks (chromium makes one per heading) as (title, page index), in order."""

    def flat(items):
        for item in items:
            if isinstance(item, list):
                yield from flat(item)
            else:
                yield _words(item.title), reader.get_destination_page_number(item)

    return list(flat(reader.outline))


def test_pdf_opens_with_a_page_per_document(reader: PdfReader, titles: dict[str, str]) -> None:
    assert len(reader.pages) >= len(titles)
    outline = _outline(reader)
    root, *documents = titles
    assert outline[0] == (titles[root], 0), f"the first bookmark is {outline[0]}"
    found = {}
    for d in documents:
        at = [i for i, (title, _) in enumerate(outline) if title == titles[d]]
        assert at, f"no bookmark for {titles[d]!r} ({d})"
        found[d] = at[0]
    shared = [
        f"{titles[d]} (page {outline[i][1] + 1}, after {outline[i - 1][0]!r})"
        for d, i in found.items()
        if outline[i - 1][1] >= outline[i][1]
    ]
    assert not shared, f"documents that do not start a page of their own: {shared}"
    pages = [outline[i][1] for i in found.values()]
    assert pages == sorted(pages), "the documents are not in the order of _toc.yml"


def test_pdf_has_the_table_of_contents(page_texts: list[str], titles: dict[str, str]) -> None:
    root, *documents = titles
    contents = page_texts[0]
    assert "Contents" in contents
    positions = [contents.find(titles[d]) for d in documents]
    missing = [titles[d] for d, at in zip(documents, positions, strict=True) if at < 0]
    assert not missing, f"not in the contents on page 1: {missing}"
    assert positions == sorted(positions), "the contents are not in the order of _toc.yml"


def test_pdf_contents_give_the_page_of_every_chapter_and_page(
    report_pdf: Path, reader: PdfReader, page_texts: list[str], titles: dict[str, str]
) -> None:
    outline = dict(reversed(_outline(reader)))  # each title's first bookmark
    root, *documents = titles
    first = min(outline[titles[d]] for d in documents)
    contents = " ".join(page_texts[: max(1, first)])
    wrong = [
        f"{titles[d]} (page {outline[titles[d]] + 1})"
        for d in documents
        if not re.search(re.escape(titles[d]) + rf" {outline[titles[d]] + 1}\b", contents)
    ]
    assert not wrong, f"entries of the contents without their page number: {wrong}"
    # and every link of the contents leads to the page it names
    from rl687.report.pdf import link_pages

    numbers = link_pages(report_pdf, len(documents))
    assert len(numbers) == len(documents) and all(n > 1 for n in numbers), numbers


def test_pdf_pages_are_numbered(page_texts: list[str]) -> None:
    n = len(page_texts)
    unnumbered = [
        i for i, text in enumerate(page_texts, 1) if not re.search(rf"\b{i} / {n}\b", text)
    ]
    assert not unnumbered, f"pages without 'page / {n}' in their footer: {unnumbered}"


def test_pdf_has_every_figure_at_print_resolution(reader: PdfReader, built_site: BuiltSite) -> None:
    figures: dict[Path, tuple[int, int]] = {}
    for page in built_site.pages:
        html_file = built_site.html_file(page)
        soup = BeautifulSoup(html_file.read_text(encoding="utf-8"), "html.parser")
        for img in soup.select("article img"):
            path = (html_file.parent / img["src"]).resolve()
            if "_images" in path.parts:
                with Image.open(path) as image:
                    figures[path] = image.size
    assert len(figures) >= 40, f"expected the report's figures, found {len(figures)}"
    placed: list[tuple[int, int, float]] = []
    for page in reader.pages:
        _placed_images(reader, page.get_contents(), page["/Resources"], (1, 0, 0, 1, 0, 0), placed)
    in_pdf = Counter((w, h) for w, h, _ in placed)
    wanted = Counter(figures.values())
    missing = {size: k - in_pdf[size] for size, k in wanted.items() if in_pdf[size] < k}
    assert not missing, (
        f"figures of the site missing from the PDF (pixel size: how many): {missing}"
    )
    coarse = sorted({round(ppi) for w, h, ppi in placed if (w, h) in wanted and ppi < PRINT_PPI})
    assert not coarse, f"figures printed below {PRINT_PPI} pixels per inch: {coarse}"


def _audit_table(built_site: BuiltSite) -> tuple[list[str], list[list[str]]]:
    html_file = built_site.html_file(AUDIT_PAGE)
    soup = BeautifulSoup(html_file.read_text(encoding="utf-8"), "html.parser")
    for table in soup.select("article table"):
        header = [_words(th.get_text()) for th in table.select("thead th")]
        if any(re.match(r"\d+ runs", h) for h in header):
            rows = [
                [_words(td.get_text()) for td in tr.select("td")] for tr in table.select("tbody tr")
            ]
            return header, rows
    pytest.fail(f"{html_file} has no table with an 'N runs' verdict column", pytrace=False)


def test_pdf_has_the_audit_table_whole(
    reader: PdfReader, page_texts: list[str], titles: dict[str, str], built_site: BuiltSite
) -> None:
    header, rows = _audit_table(built_site)
    assert rows, "the audit table has no rows"
    # its pages: from its bookmark to the next document's
    outline = dict(reversed(_outline(reader)))
    pages = list(titles)
    following = pages[pages.index(AUDIT_PAGE) + 1]
    assert titles[AUDIT_PAGE] in outline and titles[following] in outline
    start, end = outline[titles[AUDIT_PAGE]], outline[titles[following]]
    audit = " ".join(page_texts[start:end])
    missing_columns = [h for h in header if h and h not in audit]
    assert not missing_columns, (
        f"columns of the audit table missing from the PDF: {missing_columns}"
    )
    # a verdict cell is the verdict, then the number that decides it
    columns = [i for i, h in enumerate(header) if re.match(r"\d+ runs", h)]
    offset = len(header) - len(rows[0])

    def verdict(cell: str) -> str:
        return next(v for v in VERDICTS if cell.startswith(v))

    verdicts = Counter(verdict(row[i - offset]) for row in rows for i in columns)
    short = {v: k for v, k in verdicts.items() if audit.count(v) < k}
    assert not short, f"verdicts of the audit (verdict: rows) not all in the PDF: {short}"


def test_site_links_the_pdf(report_pdf: Path, built_site: BuiltSite) -> None:
    # the site as `rl687 report` builds it: only what changed, here the page with the link
    jupyter_book = Path(sys.executable).parent / "jupyter-book"
    command = [str(jupyter_book), "build", str(built_site.root), "--warningiserror", "--keep-going"]
    build = subprocess.run(
        command, cwd=built_site.root, capture_output=True, text=True, check=False
    )
    assert build.returncode == 0, build.stdout[-5000:] + build.stderr[-5000:]
    intro = built_site.html_file(built_site.pages[0])
    soup = BeautifulSoup(intro.read_text(encoding="utf-8"), "html.parser")
    links = [a["href"] for a in soup.select("#rl687-report-pdf a[href]")]
    assert links, f"{intro.name} does not link the PDF"
    target = (intro.parent / links[0]).resolve()
    assert target == (built_site.html / PDF_NAME).resolve()
    assert target.read_bytes() == report_pdf.read_bytes(), "the site's copy is not the PDF"


def test_print_refuses_a_page_wider_than_the_paper(tmp_path: Path) -> None:
    if not CHROMIUM.is_file():
        pytest.fail(
            f"{CHROMIUM} is missing: `make browser` installs Debian's chromium", pytrace=False
        )
    page = tmp_path / "wide.html"
    page.write_text(
        "<html><body><article class='bd-article'><p>text</p>"
        f"<table><tr><td>{'x' * 400}</td><td>last column</td></tr></table></article></body></html>",
        encoding="utf-8",
    )
    with pytest.raises(PdfError, match="wider than the paper") as raised:
        print_to_pdf(page, tmp_path / "wide.pdf")
    assert "table: " + "x" * 40 in str(raised.value)
    assert not (tmp_path / "wide.pdf").exists()


def test_pdf_option_needs_the_build(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["report", "--pdf", "--no-build"]) == 2
    assert "--pdf" in capsys.readouterr().err


def test_a_kept_failed_execution_stops_neither_the_site_nor_the_pdf(
    built_site: BuiltSite, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    """A failed execution kept in book/_generated/.failed/ is no page of either build.

    Every builder leaves it out through the ``exclude_patterns`` of ``_config.yml``;
    the PDF build names it.
    """
    if not CHROMIUM.is_file():
        pytest.skip(f"{CHROMIUM} is missing: `make browser` installs Debian's chromium")
    import nbformat

    from rl687.report.book import build_book
    from rl687.report.execution import execute_one
    from rl687.report.plan import failed_path, load_report

    root = built_site.root
    (audit,) = [e for e in load_report(root) if e.name == "audit"]
    kept = failed_path(audit.output(root))
    assert not kept.exists(), f"{kept} is left from an earlier failure: rl687 report removes it"
    raises = tmp_path / "raises.ipynb"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("raise RuntimeError('no')")])
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, raises)
    good = audit.output(root).read_bytes()
    try:
        _, ok, _, message = execute_one(
            "audit", str(raises), str(audit.output(root)), {}, {}, str(root)
        )
        assert not ok and "RuntimeError: no" in message and kept.is_file()
        assert audit.output(root).read_bytes() == good
        capfd.readouterr()
        assert build_book(root) == 0, capfd.readouterr().out[-5000:]
        assert not list(built_site.html.rglob(".failed")), "the site has a page of the failure"
        pdf = build_pdf(root)
        said = capfd.readouterr().err
        assert "1 failed execution kept in book/_generated/.failed/: audit" in said
        assert PdfReader(pdf).pages
    finally:
        kept.unlink(missing_ok=True)
