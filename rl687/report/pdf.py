"""Print the report to one PDF: ``make pdf``, ``rl687 report --pdf``.

The book is built a second time as a single html page (Jupyter Book's
``singlehtml`` builder, into ``_build/singlehtml/``), which the system chromium
prints through playwright into ``_build/pdf/rl687-report.pdf``. Jupyter Book's own
``pdfhtml`` builder would download a browser of its own, which cannot work offline.

Before printing, the page gets print styles (`PRINT_CSS`): the theme's printed
table of contents on the first page, with the sections of every chapter; each
document of ``_toc.yml`` on a new page; figures at their size on the site (drawn
with twice the pixels, so about 190 per inch on paper), never wider than the text;
wide tables set small and wrapped, and the API page's long signatures wrapped,
rather than cut at the margin; the code that the site folds away left out.
Printing refuses a page where anything is still wider than the paper. Each page's
footer has its number, "page / pages", and each entry of the contents the number of
the page it links to: the book is printed once to read where each link leads
(`link_pages`), then again with the numbers written in.

This module is also a Sphinx extension (listed in ``_config.yml``): the directive
``report-pdf`` links the PDF from a page of the html site when the PDF exists, and
the PDF is copied into the site at the end of each html build.
"""

from __future__ import annotations

import os
import posixpath
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from docutils import nodes

#: The PDF's file name, in ``_build/pdf/`` and in the html site's root.
PDF_NAME = "rl687-report.pdf"

#: Where the PDF is written, relative to the repository root.
PDF_DIR = Path("_build") / "pdf"

#: Where the single-page html version of the book is built.
SINGLEHTML_DIR = Path("_build") / "singlehtml"

#: The browser that prints, Debian's chromium (``make browser`` installs it).
CHROMIUM = Path("/usr/bin/chromium")

#: Flags for chromium on a machine without a display, sandbox or network.
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
)

#: How long the single page may take to load, in milliseconds (playwright's default of 30 s
#: is too short for the whole book on a machine busy with other work).
LOAD_TIMEOUT_MS = 300_000

#: The paper, and the margins around the text (the bottom one holds the page number).
PAPER = {
    "format": "A4",
    "margin": {"top": "16mm", "bottom": "18mm", "left": "14mm", "right": "14mm"},
}

#: The footer of every page: "page / pages".
FOOTER = (
    '<div style="width: 100%; font-size: 9px; text-align: center; color: #444;">'
    '<span class="pageNumber"></span> / <span class="totalPages"></span></div>'
)

#: Styles added for printing, on top of the theme's own print styles.
PRINT_CSS = """
@media print {
  html { font-size: 12px; }
  /* the article takes the whole width of the paper */
  .bd-container, .bd-container__inner, .bd-main, .bd-content, .bd-article-container,
  .bd-article { max-width: none !important; width: 100% !important; padding: 0 !important;
    margin: 0 !important; }
  .bd-sidebar-primary, .bd-sidebar-secondary, .bd-header-article, .bd-footer-article,
  .prev-next-area, .bd-footer, .headerlink, .sd-btn, .copybtn,
  #rl687-report-pdf { display: none !important; }
  /* code that the site folds away (cells tagged hide-input) stays out; the shown cells,
     such as each page's parameters, are printed */
  details.hide.above-input, details.hide.below-input { display: none !important; }
  /* every document of the book on a new page: the builder puts an anchor
     "document-<name>" before each */
  span[id^="document-"] + section { break-before: page; }
  h1, h2, h3, h4 { break-after: avoid; }
  figure, img, .cell_output img, tr, .cell_input { break-inside: avoid; }
  /* figures as wide as the text at most, never cut */
  img { max-width: 100% !important; height: auto !important; }
  /* wide tables: nothing scrolls or is hidden on paper; small type, wrapped cells */
  .pst-scrollable-table-container, .table-wrapper, .cell_output, .output, div.highlight,
  .output_html { overflow: visible !important; max-width: 100% !important; }
  table { font-size: 0.8rem; width: 100% !important; max-width: 100% !important;
    table-layout: auto; }
  th, td { overflow-wrap: break-word; word-break: normal; padding: 0.2rem 0.3rem !important; }
  pre { white-space: pre-wrap !important; overflow-wrap: anywhere; }
  /* the API page's signatures (a default such as a path is one long word) wrap too */
  dt.sig, dt.sig span.pre { white-space: normal !important; overflow-wrap: anywhere; }
  /* the theme's printed table of contents, with the sections of each chapter too,
     alone on the first page */
  #jb-print-docs-body { break-after: page; }
  #jb-print-toc .section-nav .nav { display: block !important; margin-left: 1.5em !important;
    list-style-type: circle !important; }
  /* each entry's page number, which printing writes in (`print_to_pdf`), at the right */
  #jb-print-toc a:has(.rl687-page) { display: flex !important;
    justify-content: space-between; gap: 1em; }
}
"""

# Runs in the single page: waits for MathJax to typeset, opens what the site folds (the
# audit's claims), then returns the number of entries of the theme's printed contents.
_PREPARE = """
async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  // the audit's folded details are printed open
  document.querySelectorAll("details.sd-dropdown").forEach((d) => { d.open = true; });
  // an entry of the contents leads to its document's section, on the page it starts,
  // rather than to the anchor the builder puts before it, at the foot of the page before
  for (const a of document.querySelectorAll('#jb-print-toc a[href^="#"]')) {
    const anchor = document.getElementById(decodeURIComponent(a.getAttribute("href").slice(1)));
    const section = anchor && anchor.tagName === "SPAN" ? anchor.nextElementSibling : null;
    if (section && section.tagName === "SECTION" && section.id) {
      a.setAttribute("href", "#" + section.id);
    }
  }
  return document.querySelectorAll("#jb-print-toc a").length;
}
"""

# Runs in the page once it is laid out at the width of the paper: what is wider than
# the text, as "tag: text". Chromium would shrink every page to make room for it (all
# text and figures smaller), and a table cut by its container would lose columns.
_TOO_WIDE = """
() => {
  const root = document.documentElement;
  const width = root.clientWidth;
  const describe = (el) => {
    const text = el.tagName === "IMG" ? el.getAttribute("src") : el.textContent;
    return el.tagName.toLowerCase() + ": " + text.trim().replace(/\\s+/g, " ").slice(0, 80);
  };
  const wide = [];
  for (const el of document.querySelectorAll("article table, article img")) {
    if (el.scrollWidth > el.clientWidth + 1 || el.getBoundingClientRect().right > width + 1) {
      wide.push(describe(el));
    }
  }
  if (root.scrollWidth > width + 1) {
    // the innermost elements that stick out, or whose content does (MathJax's hidden
    // copy for screen readers is clipped to nothing)
    const sticksOut = (el) =>
      el.getBoundingClientRect().right > width + 1 ||
      (getComputedStyle(el).display !== "inline" && el.scrollWidth > el.clientWidth + 1);
    for (const el of document.querySelectorAll("article *")) {
      if (el.closest("mjx-assistive-mml") || !sticksOut(el)) continue;
      if (!Array.from(el.children).some(sticksOut)) wide.push(describe(el));
      if (wide.length >= 10) break;
    }
    if (!wide.length) wide.push(`the page: ${root.scrollWidth} px for ${width} px of paper`);
  }
  return wide;
}
"""


class PdfError(Exception):
    """The PDF cannot be made: the reason, and what to do about it."""


def pdf_path(root: Path) -> Path:
    """The PDF of the report in the repository at ``root``."""
    return root / PDF_DIR / PDF_NAME


def build_singlehtml(root: Path) -> Path:
    """Build the book as one html page; return ``_build/singlehtml/report.html``.

    Raises
    ------
    PdfError
        If ``jupyter-book build --builder singlehtml`` fails (warnings are errors, as
        for the site).
    """
    import yaml

    from rl687.report.book import build_command

    command = build_command(root, "singlehtml")
    status = subprocess.run(command, cwd=root, check=False).returncode
    if status != 0:
        raise PdfError(
            f"the single-page build failed with exit status {status}: {' '.join(command)}"
        )
    toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
    written = root / SINGLEHTML_DIR / f"{toc['root']}.html"
    if not written.is_file():
        raise PdfError(f"the single-page build wrote no {written}")
    # The builder writes the root document under its own folder (book/intro.html), but
    # with links relative to the output's root (_static/, _images/): a copy at the root
    # is the page that loads its styles, scripts and figures.
    page = root / SINGLEHTML_DIR / "report.html"
    shutil.copyfile(written, page)
    return page


def print_to_pdf(page: Path, out: Path, chromium: Path = CHROMIUM) -> int:
    """Print the html file ``page`` to ``out`` with the system chromium; return the TOC's size.

    Parameters
    ----------
    page : Path
        The single html page of the book.
    out : Path
        The PDF to write (its folder is created).
    chromium : Path
        The chromium executable.

    Returns
    -------
    int
        The number of entries of the table of contents.

    Raises
    ------
    PdfError
        If ``chromium`` is missing, or a table or a figure is wider than the paper.
    """
    if not Path(chromium).is_file():
        raise PdfError(
            f"chromium must be installed at {chromium} to print the PDF; "
            "`make browser` installs Debian's chromium (apt-get install chromium)"
        )
    from playwright.sync_api import sync_playwright

    out.parent.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(chromium), args=list(CHROMIUM_ARGS))
        try:
            tab = browser.new_page()
            # the single page is the whole book: on a busy machine it loads slowly
            tab.goto(page.resolve().as_uri(), wait_until="load", timeout=LOAD_TIMEOUT_MS)
            tab.emulate_media(media="print")
            tab.add_style_tag(content=PRINT_CSS)
            entries = tab.evaluate(_PREPARE)
            # the width of A4 less the margins, in CSS pixels, so that the check below
            # sees the layout that is printed
            tab.set_viewport_size({"width": round((210 - 28) / 25.4 * 96), "height": 1000})
            too_wide = tab.evaluate(_TOO_WIDE)
            if too_wide:
                raise PdfError(
                    "wider than the paper, so the PDF would cut them:\n  " + "\n  ".join(too_wide)
                )
            numbers: list[int] = []
            for _ in range(PASSES):
                tab.pdf(
                    path=str(out),
                    print_background=True,
                    display_header_footer=True,
                    header_template="<span></span>",
                    footer_template=FOOTER,
                    outline=True,
                    tagged=True,
                    **PAPER,
                )
                found = link_pages(out, entries)
                if found == numbers:
                    break
                numbers = found
                tab.evaluate(_NUMBER_CONTENTS, numbers)
            else:
                raise PdfError(f"the contents' page numbers did not settle in {PASSES} printings")
        finally:
            browser.close()
    return entries


#: How many times the book is printed at most to number its contents: once to see where
#: each entry's page falls, once with the numbers (which take no line of their own, so
#: nothing moves), and once more should they have moved a page.
PASSES = 3

# Runs in the page: writes each entry's page number after it in the printed contents,
# right-aligned on its line.
_NUMBER_CONTENTS = """
(numbers) => {
  const links = Array.from(document.querySelectorAll("#jb-print-toc a"));
  links.forEach((a, i) => {
    let span = a.querySelector(".rl687-page");
    if (!span) {
      // the title in one box and its page number in another, at the right of the line
      const title = document.createElement("span");
      title.className = "rl687-title";
      while (a.firstChild) title.appendChild(a.firstChild);
      a.appendChild(title);
      span = document.createElement("span");
      span.className = "rl687-page";
      a.appendChild(span);
    }
    span.textContent = i < numbers.length ? String(numbers[i]) : "";
  });
}
"""


def link_pages(pdf: Path, count: int) -> list[int]:
    """The page (from 1) that each of the first ``count`` links of ``pdf`` leads to.

    The links are read in the order of the pages, and on a page from the top down: the
    first ``count`` are those of the printed contents, which open the book.
    """
    from pypdf import PdfReader
    from pypdf.generic import ArrayObject

    reader = PdfReader(pdf)
    named = reader.named_destinations
    out: list[int] = []
    for page in reader.pages:
        links = []
        for ref in page.get("/Annots") or []:
            annot = ref.get_object()
            if annot.get("/Subtype") != "/Link":
                continue
            dest = annot.get("/Dest")
            if dest is None and "/A" in annot:
                dest = annot["/A"].get_object().get("/D")
            if dest is None:
                continue
            if isinstance(dest, ArrayObject):
                number = reader.get_page_number(dest[0].get_object())
            elif str(dest) in named:
                number = reader.get_destination_page_number(named[str(dest)])
            else:
                continue
            left, bottom, right, top = (float(x) for x in annot["/Rect"])
            links.append((-top, left, number + 1))
        out += [n for _, _, n in sorted(links)]
        if len(out) >= count:
            break
    return out[:count]


def build_pdf(root: Path) -> Path:
    """Build the single html page of the book and print it; return the PDF.

    The notebooks must have been executed (``rl687 report --no-build``). A failed
    execution kept beside them is left out of the book, as from the site (the
    ``exclude_patterns`` of ``_config.yml``), and named here.

    Raises
    ------
    PdfError
        See `build_singlehtml` and `print_to_pdf`.
    """
    from rl687.report.execution import failures_notice

    notice = failures_notice(root)
    if notice:
        print(f"pdf: {notice}", file=sys.stderr)
    start = time.perf_counter()
    page = build_singlehtml(root)
    out = pdf_path(root)
    entries = print_to_pdf(page, out)
    print(f"pdf: {out} ({entries} entries in its contents, {time.perf_counter() - start:.0f} s)")
    return out


def report_with_pdf(overrides: list[str], cache: bool, workers: int | None) -> int:
    """``rl687 report --pdf``: execute the notebooks, print the PDF, then build the site.

    The site is built last, so that it links the PDF and carries a copy of it.

    Parameters
    ----------
    overrides, cache, workers
        As for `rl687.report.build.main`.

    Returns
    -------
    int
        0 on success, 1 if a notebook, the PDF or the build failed.
    """
    from rl687.report.build import command
    from rl687.report.lock import one_build
    from rl687.report.plan import find_root

    with one_build(find_root(), command(overrides) + " --pdf"):
        return _report_with_pdf(overrides, cache, workers)


def _report_with_pdf(overrides: list[str], cache: bool, workers: int | None) -> int:
    """`report_with_pdf` with the build lock held."""
    from rl687.report.book import build_book, built_overrides
    from rl687.report.build import main
    from rl687.report.plan import find_root, load_report

    status = main(overrides=overrides, build=False, cache=cache, workers=workers)
    if status != 0:
        return status
    root = find_root()
    try:
        build_pdf(root)
    except PdfError as err:
        print(f"rl687 report: the PDF failed: {err}", file=sys.stderr)
        return 1
    # the site says on every page which overrides its notebooks ran with, as without --pdf
    status = build_book(root, built_overrides(load_report(root), root))
    if status != 0:
        print(f"jupyter-book build failed with exit status {status}", file=sys.stderr)
        return 1
    print(
        f"the report is at {root / '_build' / 'html' / 'index.html'}, its PDF at {pdf_path(root)}"
    )
    return 0


# -- the Sphinx extension -------------------------------------------------------------------


def _source_pdf(srcdir: str | os.PathLike) -> Path:
    return pdf_path(Path(srcdir))


def _make_directive():
    """The ``report-pdf`` directive's class (Sphinx is imported only when it is used)."""
    from sphinx.util.docutils import SphinxDirective

    class ReportPdf(SphinxDirective):
        """The ``report-pdf`` directive: a link to the PDF, or how to make it.

        The paragraph links the PDF when ``_build/pdf/rl687-report.pdf`` exists and says
        that ``make pdf`` makes it otherwise; the page is read again whenever the PDF
        appears, changes or disappears. `PRINT_CSS` leaves it out of the PDF itself.
        """

        has_content = False

        def run(self) -> list[nodes.Node]:
            pdf = _source_pdf(self.env.srcdir)
            self.env.note_dependency(str(pdf))
            paragraph = nodes.paragraph(ids=["rl687-report-pdf"])
            if pdf.is_file():
                href = posixpath.relpath(PDF_NAME, posixpath.dirname(self.env.docname) or ".")
                paragraph += nodes.Text("The whole report as one PDF, to print or hand on: ")
                paragraph += nodes.reference(PDF_NAME, PDF_NAME, refuri=href)
                paragraph += nodes.Text(".")
            else:
                paragraph += nodes.Text("The whole report as one PDF: ")
                paragraph += nodes.literal("make pdf", "make pdf")
                paragraph += nodes.Text(" prints it and links it here.")
            return [paragraph]

    return ReportPdf


def _copy_into_site(app: Any, exception: Exception | None) -> None:
    """At the end of an html build, copy the PDF (if there is one) into the site's root."""
    if exception is not None or app.builder.name != "html":
        return
    pdf = _source_pdf(app.srcdir)
    target = Path(app.outdir) / PDF_NAME
    if pdf.is_file():
        shutil.copy2(pdf, target)
    elif target.exists():
        target.unlink()


def setup(app: Any) -> dict[str, Any]:
    """Register the ``report-pdf`` directive and the copy of the PDF into the html site."""
    app.add_directive("report-pdf", _make_directive())
    app.connect("build-finished", _copy_into_site)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
