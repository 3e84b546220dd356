"""The offline book: a static HTML site of the executed notebooks (``python -m handeye book``).

The pages are the notebooks' *stored* outputs (nothing is re-executed), in file-name order, which is the
reading order, rendered by nbconvert's HTML exporter with the JupyterLab look. The site needs no network,
neither to build nor to read:

- the mathematics is typeset in the reader's browser by MathJax 2.7, whose files are copied into the book
  (``mathjax/``) from the PyPI package ``jupyter-server-mathjax``; only its bundled STIX web fonts are used
  (never fonts installed on the reader's machine), so the maths looks the same everywhere;
- the notebooks' figures are embedded in their pages (data URIs), the README's figures are copied
  (``figures/``);
- a link between the project's files (README, ``docs/*.md``, CONTRIBUTING, notebooks, figures) is resolved from
  the folder of the file that holds it and points to that file's page, and GitHub's heading anchors
  (``#reading-the-answer``) work on the Markdown pages too;
- no page loads a script, style sheet, font or image from elsewhere (:func:`external_resources_from_html`
  finds any, and the build refuses to write a page that has one).

The book holds a contents page (``index.html``: one line per notebook, its first heading and first sentence),
the README (``readme.html``), one page per notebook, the worked solutions (``solutions/``, linked from their
chapter), the figures (``figures.html``), and the documentation: ``docs/*.md`` (``docs/README.md`` as
``docs/index.html``) and ``CONTRIBUTING.md`` (``docs/contributing.html``), with previous / contents / next links on
every page. Building is deterministic: the same sources give the same bytes.

The modules: :mod:`.book_pages` (what the pages are), :mod:`.book_links` (links and resources),
:mod:`.book_render` (notebook to HTML), and this one, the build (:func:`build_book`); every name is re-exported here.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from .book_links import (external_resources_from_html, github_anchor_from_heading, github_anchors_in_html, links_resolved,
                         nav_html, relative_href)
from .book_pages import (CONTRIBUTING_HREF, DOCS_DIR, Page, notebook_from_markdown, plain_heading, read_notebook, chapter_href_for,
                         chapters_from_notebooks, doc_pages_from_source, first_sentence_from_markdown, solutions_href_for,
                         title_and_summary_from_markdown, title_and_summary_from_notebook, unexecuted_notebooks)
from .book_render import (INSTALL_HINT, MATHJAX_DIR, SITE_TITLE, html_exporter, figures_markdown, html_from_notebook,
                          index_markdown)

MARKER = ".handeye-book"
"""File marking a folder as a book built here: only such a folder is replaced by a new build."""


def mathjax_source_dir() -> Path:
    """The MathJax 2.7 files shipped by the PyPI package ``jupyter-server-mathjax``.

    Returns
    -------
    Path
        The package's ``static`` folder, holding ``MathJax.js``.

    Raises
    ------
    ModuleNotFoundError
        If jupyter-server-mathjax is missing.
    """
    try:
        import jupyter_server_mathjax
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ModuleNotFoundError(INSTALL_HINT) from exc
    static = Path(jupyter_server_mathjax.__file__).parent / "static"
    if not (static / "MathJax.js").is_file():  # pragma: no cover - a broken installation
        raise FileNotFoundError(f"jupyter-server-mathjax: expected MathJax.js in {static}, found none")
    return static


def check_book_dir(outdir: str | Path) -> Path:
    """`outdir` as a Path if a book may be written there: missing, empty, or a book built earlier.

    Parameters
    ----------
    outdir : str or Path
        The book's folder.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        If `outdir` is a file, or a folder holding other files (never overwritten).
    """
    p = Path(outdir)
    if p.exists() and not p.is_dir():
        raise ValueError(f"`DIR`: expected a folder for the book, got {str(outdir)!r}, which is a file")
    if p.is_dir() and any(p.iterdir()) and not (p / MARKER).is_file():
        n = sum(1 for _ in p.iterdir())
        raise ValueError(f"`DIR`: expected an empty folder or a book built earlier (holding {MARKER}), got {str(outdir)!r}, "
                         f"which holds {n} entr{'y' if n == 1 else 'ies'}; it is left as it is")
    return p


def check_source_dir(source: str | Path) -> Path:
    """`source` as a Path if it is a checkout of the project (``README.md`` and ``notebooks/*.ipynb``).

    Parameters
    ----------
    source : str or Path
        The project's folder (``--source``, or the checkout installed from).

    Returns
    -------
    Path
        `source`, checked.

    Raises
    ------
    ValueError
        Naming ``--source``, if the folder holds no notebooks or no README.
    """
    p = Path(source)
    if not (p / "notebooks").is_dir() or not any((p / "notebooks").glob("*.ipynb")):
        raise ValueError(f"`--source`: expected the project's folder, holding notebooks/*.ipynb, got {str(source)!r}, "
                         "which holds no notebooks/ with notebooks")
    if not (p / "README.md").is_file():
        raise ValueError(f"`--source`: expected the project's folder, holding README.md, got {str(source)!r}, which has none")
    return p


def default_source_dir() -> Path:
    """The checkout this package was installed from (editable install): the folder above ``handeye/``.

    Returns
    -------
    Path
    """
    return Path(__file__).resolve().parents[2]


def _readme_parts(readme: str) -> tuple[str, str]:
    """README's title line (without ``#``) and its first paragraph (markdown)."""
    m = re.search(r"^#\s+(.*)$", readme, flags=re.M)
    title = plain_heading(m.group(1)) if m else "README"
    body = readme[m.end():] if m else readme
    para: list[str] = []
    for line in body.splitlines():
        if line.strip():
            if line.lstrip().startswith(("#", "<!--", "```")):
                if para:
                    break
                continue
            para.append(line.strip())
        elif para:
            break
    return title, " ".join(para)


def build_book(outdir: str | Path = "build/book", *, source: str | Path | None = None) -> list[Path]:
    """Build the offline book of `source`'s executed notebooks into `outdir`.

    Parameters
    ----------
    outdir : str or Path
        The book's folder: created if missing; a book built earlier there is replaced; a folder holding
        anything else is refused.
    source : str or Path, optional
        The project's folder (``README.md``, ``notebooks/``, ``figures/``, and if present ``docs/*.md`` and
        ``CONTRIBUTING.md``); default the checkout the package was installed from.

    Returns
    -------
    list of Path
        The HTML pages written, contents page first, then in reading order.

    Raises
    ------
    ValueError
        If `outdir` or `source` is not usable (see :func:`check_book_dir`, :func:`check_source_dir`), or if a
        page would load anything from the network.
    ModuleNotFoundError
        If nbconvert or jupyter-server-mathjax is missing.
    """
    src = check_source_dir(source if source is not None else default_source_dir())
    out = check_book_dir(outdir)
    mathjax = mathjax_source_dir()
    exporter = html_exporter()

    chapters, solutions = chapters_from_notebooks(src / "notebooks")
    readme = (src / "README.md").read_text(encoding="utf-8")
    readme_title, readme_intro = _readme_parts(readme)
    figures_dir = src / "figures"
    pngs = sorted(p.name for p in figures_dir.glob("*.png")) if figures_dir.is_dir() else []
    figures_readme = (figures_dir / "README.md").read_text(encoding="utf-8") if (figures_dir / "README.md").is_file() else "# figures\n"

    docs = doc_pages_from_source(src)
    readme_page = Page(href="readme.html", title=f"README — {readme_title}", source=src / "README.md",
                       summary="the project's README: which path is yours, the quick start, calibrating your own arm.")
    figures_page = Page(href="figures.html", title="Figures",
                        summary=f"the {len(pngs)} figures of figures/, regenerated by the package, with their captions.")
    index_page = Page(href="index.html", title="Contents")
    reading = [readme_page, *chapters, figures_page]

    if out.exists():
        shutil.rmtree(out)
    (out / "solutions").mkdir(parents=True) if solutions else out.mkdir(parents=True)
    (out / MARKER).write_text("A book built by `python -m handeye book`; the next build replaces this folder.\n",
                              encoding="utf-8")
    shutil.copytree(mathjax, out / MATHJAX_DIR)
    if pngs:
        (out / "figures").mkdir()
        for name in pngs:
            shutil.copyfile(figures_dir / name, out / "figures" / name)
    if docs:
        (out / DOCS_DIR).mkdir()

    book_files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    book_files |= {p.href for p in [index_page, *reading, *solutions, *docs]}
    notebook_pages = {p.source.name: p.href for p in chapters + solutions if p.source is not None}
    source_pages = {p.source.relative_to(src).as_posix(): p.href for p in [*reading, *solutions, *docs] if p.source is not None}

    def write(page: Page, nb, nav: str, source_dir: Path) -> Path:
        text = html_from_notebook(nb, page=page.href, title=page.title, nav=nav, source_dir=source_dir, exporter=exporter)
        markdown = page.source is not None and page.source.suffix == ".md"
        if markdown:  # written for GitHub: its anchors, and links read from the file's own folder
            text = github_anchors_in_html(text)
        text = links_resolved(text, page=page.href, book_files=book_files, notebook_pages=notebook_pages,
                              source=page.source.relative_to(src).as_posix() if markdown else None,
                              source_pages=source_pages)
        found = external_resources_from_html(text)
        if found:
            raise ValueError(f"book page {page.href}: expected no resource from the network, found {found[:3]}")
        path = out / page.href
        path.write_text(text, encoding="utf-8")
        return path

    written = [write(index_page, notebook_from_markdown(index_markdown(intro=readme_intro, chapters=chapters, solutions=solutions,
                                                                   extras=[readme_page, figures_page], docs=docs)),
                     nav_html(page=index_page.href, prev=None, next=reading[0]), src)]
    for k, page in enumerate(reading):
        prev = reading[k - 1] if k > 0 else index_page
        nxt = reading[k + 1] if k + 1 < len(reading) else None
        extra = []
        if page is readme_page:
            nb, source_dir = notebook_from_markdown(readme), src
        elif page.source is not None:
            sol = solutions_href_for(page, solutions)
            if sol:
                extra.append(("Worked solutions", sol))
            nb, source_dir = read_notebook(page.source), page.source.parent
        else:
            nb, source_dir = notebook_from_markdown(figures_markdown(figures_readme, pngs)), src
        written.append(write(page, nb, nav_html(page=page.href, prev=prev, next=nxt, extra=extra), source_dir))
    for k, page in enumerate(solutions):
        extra = []
        chapter = chapter_href_for(page, chapters)
        if chapter:
            extra.append((f"Chapter: {next(p.title for p in chapters if p.href == chapter)}", chapter))
        nav = nav_html(page=page.href, prev=solutions[k - 1] if k > 0 else None,
                       next=solutions[k + 1] if k + 1 < len(solutions) else None, extra=extra)
        written.append(write(page, read_notebook(page.source), nav, page.source.parent))
    for k, page in enumerate(docs):
        nav = nav_html(page=page.href, prev=docs[k - 1] if k > 0 else None, next=docs[k + 1] if k + 1 < len(docs) else None)
        written.append(write(page, notebook_from_markdown(page.source.read_text(encoding="utf-8")), nav, page.source.parent))
    return written
