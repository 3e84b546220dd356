"""The book's pages, read from the project: the chapters, the worked solutions and the documentation.

A :class:`Page` is a page's path inside the book, its title and its one-sentence summary, read from the
notebook's or Markdown file's first heading and first sentence (:func:`title_and_summary_from_notebook`);
:func:`chapters_from_notebooks` and :func:`doc_pages_from_source` list them in reading order.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Page:
    """One page of the book.

    Attributes
    ----------
    href : str
        Path of the page inside the book, with forward slashes (``"01_notation_and_frames.html"``,
        ``"solutions/01_notation_and_frames_solutions.html"``).
    title : str
        Plain-text title (a notebook's first heading).
    summary : str
        Markdown: the first sentence of the notebook's first paragraph ("" when there is none).
    source : Path or None
        The notebook the page renders; None for the pages the book writes itself.
    """

    href: str
    title: str
    summary: str = ""
    source: Path | None = None


def _markdown_sources(nb) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == "markdown"]


def plain_heading(markdown: str) -> str:
    """A one-line heading without markdown emphasis or code marks.

    Parameters
    ----------
    markdown : str
        A heading's text (without its ``#``), possibly over several lines.

    Returns
    -------
    str
        On one line, without ``*``, ``_`` and backquotes.
    """
    return re.sub(r"[*_`]", "", " ".join(markdown.split())).strip()


def first_sentence_from_markdown(text: str) -> str:
    """The first sentence of `text`'s first paragraph (markdown kept, on one line; "" if there is none).

    A sentence ends at ``.``, ``?`` or ``!`` followed by a space and a capital letter or the end of the
    paragraph, outside ``$…$`` mathematics and ``…`` code — so "eq. 4" or "$a.b$" do not end it. Headings,
    lists, fences and tables are not paragraphs.

    Parameters
    ----------
    text : str
        Markdown.

    Returns
    -------
    str
    """
    paragraph: list[str] = []
    for line in text.splitlines():
        s = line.strip()
        if not s:
            if paragraph:
                break
            continue
        if re.match(r"(#|```|\||[-*+] |\d+\. |<|>)", s):
            if paragraph:
                break
            continue
        paragraph.append(s)
    para = " ".join(paragraph)
    math = code = False
    for i, ch in enumerate(para):
        if ch == "`" and not math:
            code = not code
        elif ch == "$" and not code:
            math = not math
        elif ch in ".?!" and not (math or code):
            rest = para[i + 1:]
            if not rest.strip() or re.match(r"\s+[A-Z*(]", rest):
                return para[: i + 1]
    return para


def title_and_summary_from_notebook(nb, fallback: str) -> tuple[str, str]:
    """A notebook's first heading (plain text) and the first sentence after it (markdown).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    fallback : str
        The title when no markdown cell holds a heading (the file name's stem).

    Returns
    -------
    title : str
    summary : str
        "" when no markdown cell holds a sentence.
    """
    title, summary = fallback, ""
    for source in _markdown_sources(nb):
        lines = source.splitlines()
        for k, line in enumerate(lines):
            m = re.match(r"#{1,6}\s+(.*)", line.strip())
            if m:
                title = plain_heading(m.group(1))
                summary = first_sentence_from_markdown("\n".join(lines[k + 1:]))
                break
        else:
            continue
        break
    if not summary:  # the sentence may sit in the next markdown cell
        for source in _markdown_sources(nb)[1:]:
            summary = first_sentence_from_markdown(source)
            if summary:
                break
    return title, summary


def read_notebook(path: Path):
    """A notebook file, as nbformat version 4 (its stored outputs included).

    Parameters
    ----------
    path : Path
        The ``.ipynb`` file.

    Returns
    -------
    nbformat.NotebookNode
    """
    import nbformat

    return nbformat.read(path, as_version=4)


def chapters_from_notebooks(notebooks_dir: Path) -> tuple[list[Page], list[Page]]:
    """The chapter pages (``notebooks/*.ipynb``) and the solutions pages (``notebooks/solutions/*.ipynb``), in file-name order.

    Parameters
    ----------
    notebooks_dir : Path
        The project's ``notebooks/`` folder; its ``solutions/`` sub-folder holds the worked solutions.

    Returns
    -------
    chapters, solutions : list of Page
    """
    chapters = []
    for path in sorted(Path(notebooks_dir).glob("*.ipynb")):
        title, summary = title_and_summary_from_notebook(read_notebook(path), path.stem)
        chapters.append(Page(href=f"{path.stem}.html", title=title, summary=summary, source=path))
    solutions = []
    for path in sorted((Path(notebooks_dir) / "solutions").glob("*.ipynb")):
        title, summary = title_and_summary_from_notebook(read_notebook(path), path.stem)
        solutions.append(Page(href=f"solutions/{path.stem}.html", title=title, summary=summary, source=path))
    return chapters, solutions


def title_and_summary_from_markdown(text: str, fallback: str) -> tuple[str, str]:
    """A Markdown file's first heading (plain text) and the first sentence after it (markdown).

    Parameters
    ----------
    text : str
        The file's Markdown.
    fallback : str
        The title when the file has no heading (its stem).

    Returns
    -------
    title, summary : str
    """
    return title_and_summary_from_notebook(notebook_from_markdown(text), fallback)


def notebook_from_markdown(markdown: str):
    """A one-cell notebook holding `markdown`, so a Markdown file renders like a notebook page.

    The cell's id is fixed (``"page"``): the same bytes every build.

    Parameters
    ----------
    markdown : str
        The page's Markdown.

    Returns
    -------
    nbformat.NotebookNode
    """
    import nbformat

    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_markdown_cell(markdown)
    cell.id = "page"  # fixed, not random: the same bytes every build
    nb.cells = [cell]
    nb.metadata = {"language_info": {"name": "python"}}
    return nb


DOCS_DIR = "docs"
"""Folder of the book (and of the project) holding the documentation pages."""

CONTRIBUTING_HREF = f"{DOCS_DIR}/contributing.html"


def doc_pages_from_source(source: Path) -> list[Page]:
    """The documentation pages of the project in `source`: ``docs/README.md`` first (as ``docs/index.html``), the
    other ``docs/*.md`` in file-name order, then ``CONTRIBUTING.md``; those that exist.

    Parameters
    ----------
    source : Path
        The project's folder.

    Returns
    -------
    list of Page

    Raises
    ------
    ValueError
        If two files would become the same page (``docs/contributing.md`` beside ``CONTRIBUTING.md``, say).
    """
    docs = Path(source) / DOCS_DIR
    files = sorted(docs.glob("*.md"), key=lambda p: (p.name != "README.md", p.name)) if docs.is_dir() else []
    if (Path(source) / "CONTRIBUTING.md").is_file():
        files.append(Path(source) / "CONTRIBUTING.md")
    pages, seen = [], {}
    for path in files:
        if path.parent == docs:
            href = f"{DOCS_DIR}/index.html" if path.name == "README.md" else f"{DOCS_DIR}/{path.stem}.html"
        else:
            href = CONTRIBUTING_HREF
        if href in seen:
            raise ValueError(f"`--source`: expected one file per book page, got {seen[href].name} and {path.name}, "
                             f"which both become {href}")
        seen[href] = path
        title, summary = title_and_summary_from_markdown(path.read_text(encoding="utf-8"), path.stem)
        pages.append(Page(href=href, title=title, summary=summary, source=path))
    return pages


def unexecuted_notebooks(notebooks_dir: Path) -> list[tuple[Path, int]]:
    """Notebooks (chapters and solutions) with code cells that were never executed, and how many.

    The book shows stored outputs only, so such a page shows code without its results; the command says so.

    Parameters
    ----------
    notebooks_dir : Path
        The project's ``notebooks/`` folder.

    Returns
    -------
    list of (Path, int)
        Each such notebook and its count of never-executed, non-empty code cells.
    """
    found = []
    for path in sorted(Path(notebooks_dir).glob("*.ipynb")) + sorted((Path(notebooks_dir) / "solutions").glob("*.ipynb")):
        n = sum(1 for c in read_notebook(path).cells if c.cell_type == "code" and c.source.strip() and c.get("execution_count") is None)
        if n:
            found.append((path, n))
    return found


def solutions_href_for(chapter: Page, solutions: list[Page]) -> str | None:
    """The solutions page of `chapter` (``<stem>_solutions``), or None.

    Parameters
    ----------
    chapter : Page
        A chapter page (``<stem>.html``).
    solutions : list of Page
        Every solutions page.

    Returns
    -------
    str or None
        ``solutions/<stem>_solutions.html`` if the book holds it.
    """
    stem = chapter.href.removesuffix(".html")
    for page in solutions:
        if page.href == f"solutions/{stem}_solutions.html":
            return page.href
    return None


def chapter_href_for(solution: Page, chapters: list[Page]) -> str | None:
    """The chapter whose worked solutions `solution` holds, or None.

    Parameters
    ----------
    solution : Page
        A solutions page.
    chapters : list of Page
        Every chapter page.

    Returns
    -------
    str or None
        The chapter's path inside the book.
    """
    stem = solution.href.removeprefix("solutions/").removesuffix("_solutions.html")
    for page in chapters:
        if page.href == f"{stem}.html":
            return page.href
    return None
