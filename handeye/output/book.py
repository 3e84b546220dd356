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
"""

from __future__ import annotations

import html
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

MARKER = ".handeye-book"
"""File marking a folder as a book built here: only such a folder is replaced by a new build."""

MATHJAX_DIR = "mathjax"
"""Folder of the book holding the copy of MathJax."""

SITE_TITLE = "handeye"

_INSTALL_HINT = "the book needs nbconvert, nbformat and jupyter-server-mathjax: pip install 'handeye[book]'"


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


# --------------------------------------------------------------------------------------------- reading
def _markdown_sources(nb) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == "markdown"]


def _plain(markdown: str) -> str:
    """A one-line heading without markdown emphasis or code marks."""
    return re.sub(r"[*_`]", "", " ".join(markdown.split())).strip()


def first_sentence_from_markdown(text: str) -> str:
    """The first sentence of `text`'s first paragraph (markdown kept, on one line; "" if there is none).

    A sentence ends at ``.``, ``?`` or ``!`` followed by a space and a capital letter or the end of the
    paragraph, outside ``$…$`` mathematics and ``…`` code — so "eq. 4" or "$a.b$" do not end it. Headings,
    lists, fences and tables are not paragraphs.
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
    """
    title, summary = fallback, ""
    for source in _markdown_sources(nb):
        lines = source.splitlines()
        for k, line in enumerate(lines):
            m = re.match(r"#{1,6}\s+(.*)", line.strip())
            if m:
                title = _plain(m.group(1))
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


def _read_notebook(path: Path):
    import nbformat

    return nbformat.read(path, as_version=4)


def chapters_from_notebooks(notebooks_dir: Path) -> tuple[list[Page], list[Page]]:
    """The chapter pages (``notebooks/*.ipynb``) and the solutions pages (``notebooks/solutions/*.ipynb``), in file-name order."""
    chapters = []
    for path in sorted(Path(notebooks_dir).glob("*.ipynb")):
        title, summary = title_and_summary_from_notebook(_read_notebook(path), path.stem)
        chapters.append(Page(href=f"{path.stem}.html", title=title, summary=summary, source=path))
    solutions = []
    for path in sorted((Path(notebooks_dir) / "solutions").glob("*.ipynb")):
        title, summary = title_and_summary_from_notebook(_read_notebook(path), path.stem)
        solutions.append(Page(href=f"solutions/{path.stem}.html", title=title, summary=summary, source=path))
    return chapters, solutions


def title_and_summary_from_markdown(text: str, fallback: str) -> tuple[str, str]:
    """A Markdown file's first heading (plain text) and the first sentence after it (markdown)."""
    return title_and_summary_from_notebook(_markdown_notebook(text), fallback)


DOCS_DIR = "docs"
"""Folder of the book (and of the project) holding the documentation pages."""

CONTRIBUTING_HREF = f"{DOCS_DIR}/contributing.html"


def doc_pages_from_source(source: Path) -> list[Page]:
    """The documentation pages of the project in `source`: ``docs/README.md`` first (as ``docs/index.html``), the
    other ``docs/*.md`` in file-name order, then ``CONTRIBUTING.md``; those that exist.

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
    """
    found = []
    for path in sorted(Path(notebooks_dir).glob("*.ipynb")) + sorted((Path(notebooks_dir) / "solutions").glob("*.ipynb")):
        n = sum(1 for c in _read_notebook(path).cells if c.cell_type == "code" and c.source.strip() and c.get("execution_count") is None)
        if n:
            found.append((path, n))
    return found


def solutions_href_for(chapter: Page, solutions: list[Page]) -> str | None:
    """The solutions page of `chapter` (``<stem>_solutions``), or None."""
    stem = chapter.href.removesuffix(".html")
    for page in solutions:
        if page.href == f"solutions/{stem}_solutions.html":
            return page.href
    return None


def chapter_href_for(solution: Page, chapters: list[Page]) -> str | None:
    """The chapter whose worked solutions `solution` holds, or None."""
    stem = solution.href.removeprefix("solutions/").removesuffix("_solutions.html")
    for page in chapters:
        if page.href == f"{stem}.html":
            return page.href
    return None


# --------------------------------------------------------------------------------------------- links
def relative_href(target: str, *, page: str) -> str:
    """`target` (a path inside the book) as a link from `page` (another path inside the book)."""
    depth = page.count("/")
    return "../" * depth + target


def nav_html(*, page: str, prev: Page | None, next: Page | None, extra: list[tuple[str, str]] = ()) -> str:
    """The navigation bar of `page`: previous, contents, next, then `extra` (label, href) links."""
    links = []
    if prev is not None and prev.href != "index.html":  # the contents have their own link
        links.append(f'<a class="book-nav-link" rel="prev" href="{relative_href(prev.href, page=page)}">'
                     f"← {html.escape(prev.title)}</a>")
    links.append(f'<a class="book-nav-link" rel="contents" href="{relative_href("index.html", page=page)}">Contents</a>')
    if next is not None:
        links.append(f'<a class="book-nav-link" rel="next" href="{relative_href(next.href, page=page)}">'
                     f"{html.escape(next.title)} →</a>")
    for label, href in extra:
        links.append(f'<a class="book-nav-link" href="{relative_href(href, page=page)}">{html.escape(label)}</a>')
    return '<nav class="book-nav" aria-label="book navigation">\n  ' + "\n  ".join(links) + "\n</nav>"


_HREF = re.compile(r'(<a\b[^>]*?)\shref="([^"]*)"')


def _is_external(url: str) -> bool:
    return bool(re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:|//", url))


def links_resolved(page_html: str, *, page: str, book_files: set[str], notebook_pages: dict[str, str],
                   source: str | None = None, source_pages: dict[str, str] | None = None) -> str:
    """`page_html` with its relative links pointing into the book, or unlinked.

    A link to a notebook (``….ipynb``) becomes a link to its page; a relative link to a file that is not
    in the book (a source file of the repository, say) loses its ``href``, so a reader never meets a broken
    link. External links (``https:``, ``mailto:``) and anchors (``#…``) are kept.

    Parameters
    ----------
    page : str
        Path of the page inside the book.
    book_files : set of str
        Every path inside the book (forward slashes).
    notebook_pages : dict
        Notebook file name (``"01_x.ipynb"``) → page path inside the book.
    source : str, optional
        Path of the file the page renders, inside the project (``"docs/commands.md"``): relative links are then
        read from that file's folder, as a reader of the file itself follows them. Default: from the page's folder.
    source_pages : dict, optional
        Project file (``"docs/commands.md"``) → its page inside the book; a link to such a file goes to its page.
    """
    where = source if source is not None else page
    base = where.rsplit("/", 1)[0] + "/" if "/" in where else ""
    source_pages = source_pages or {}

    def fix(m: re.Match) -> str:
        head, url = m.group(1), html.unescape(m.group(2))
        if not url or url.startswith("#") or _is_external(url):
            return m.group(0)
        path, _, anchor = url.partition("#")
        name = path.rsplit("/", 1)[-1]
        if name in notebook_pages:
            target = notebook_pages[name]
        else:
            parts: list[str] = []
            for part in (base + path).split("/"):
                if part == "..":
                    if not parts:
                        return head
                    parts.pop()
                elif part not in ("", "."):
                    parts.append(part)
            target = "/".join(parts)
            target = source_pages.get(target, target)
            if target not in book_files:
                return head
        new = relative_href(target, page=page) + (f"#{anchor}" if anchor else "")
        return f'{head} href="{html.escape(new)}"'

    return _HREF.sub(fix, page_html)


def github_anchor_from_heading(text: str) -> str:
    """The anchor GitHub gives a heading of plain text `text`: lower case, punctuation dropped, spaces → ``-``."""
    return re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")


_HEADING = re.compile(r'<(h[1-6]) id="([^"]*)">(.*?)<a class="anchor-link" href="#\2">¶</a></\1>', re.S)


def github_anchors_in_html(page_html: str) -> str:
    """`page_html` with each heading's id (nbconvert's ``What-is-achievable``) replaced by GitHub's
    (``what-is-achievable``; repeated headings numbered ``-1``, ``-2``), so links written for GitHub resolve."""
    seen: dict[str, int] = {}

    def fix(m: re.Match) -> str:
        tag, inner = m.group(1), m.group(3)
        slug = github_anchor_from_heading(html.unescape(re.sub(r"<[^>]+>", "", inner)))
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        anchor = slug if n == 0 else f"{slug}-{n}"
        return f'<{tag} id="{anchor}">{inner}<a class="anchor-link" href="#{anchor}">¶</a></{tag}>'

    return _HEADING.sub(fix, page_html)


_EXTERNAL_RESOURCE = re.compile(
    r"""<(?:script|img|iframe|source|audio|video|embed)\b[^>]*?\ssrc\s*=\s*["']?((?:[a-zA-Z][a-zA-Z0-9+.-]*:)?//[^"'\s>]+)"""
    r"""|<link\b[^>]*?\shref\s*=\s*["']?((?:[a-zA-Z][a-zA-Z0-9+.-]*:)?//[^"'\s>]+)"""
    r"""|@import\s+(?:url\()?\s*["']?((?:[a-zA-Z][a-zA-Z0-9+.-]*:)?//[^"')\s;]+)"""
    r"""|url\(\s*["']?((?:https?:)?//[^"')\s]+)""",
    re.IGNORECASE)


def external_resources_from_html(page_html: str) -> list[str]:
    """Every URL from elsewhere that `page_html` would load: scripts, images, frames, style sheets, ``@import`` and
    CSS ``url(…)`` with a scheme or ``//`` (links a reader may follow are not resources and are not listed)."""
    return [next(g for g in m.groups() if g) for m in _EXTERNAL_RESOURCE.finditer(page_html)]


# --------------------------------------------------------------------------------------------- rendering
_MATHJAX_CONFIG = r"""<script type="text/x-mathjax-config">
// Only the STIX web fonts copied into the book, never the reader's fonts: the same rendering everywhere.
// MathJax's blank test font is url('about:blank'), which a file:// page may not load (a CORS error on the
// console); local() of a font nobody has is the same "no such font" without a request.
MathJax.Hub.Config({
  TeX: {equationNumbers: {autoNumber: "AMS", useLabelIds: true}, noErrors: {disabled: true}, noUndefined: {disabled: true}},
  tex2jax: {inlineMath: [["$", "$"], ["\\(", "\\)"]], displayMath: [["$$", "$$"], ["\\[", "\\]"]],
            processEscapes: true, processEnvironments: true},
  "HTML-CSS": {availableFonts: [], preferredFont: null, webFont: "STIX-Web", imageFont: null,
               styles: {"@font-face": {"font-family": "MathJax_Blank", src: "local('MathJax_Blank')"}}},
  displayAlign: "center",
  messageStyle: "none"
});
MathJax.Hub.Register.MessageHook("TeX Jax - parse error", function (m) { console.error("MathJax: TeX error: " + m[1]); });
MathJax.Hub.Register.MessageHook("Math Processing Error", function (m) { console.error("MathJax: processing error: " + m[2]); });
MathJax.Hub.Register.MessageHook("file load error", function (m) { console.error("MathJax: cannot load " + m[1]); });
</script>
<script src="{{ resources.book.mathjax }}"></script>"""

_BOOK_CSS = """<style type="text/css">
nav.book-nav { display: flex; flex-wrap: wrap; gap: 0.4em 1.5em; padding: 0.6em 1em; margin: 0 0 1em 0;
  background: #f3f5f8; border-bottom: 1px solid #d0d7de; font-family: var(--jp-ui-font-family); font-size: 14px; }
nav.book-nav.book-nav-bottom { border-top: 1px solid #d0d7de; border-bottom: none; margin: 1em 0 0 0; }
nav.book-nav a { color: #0550ae; text-decoration: none; }
nav.book-nav a:hover { text-decoration: underline; }
nav.book-nav a[rel="contents"] { font-weight: 600; }
.book-site { font-family: var(--jp-ui-font-family); font-size: 12px; color: #57606a; padding: 0 1em; }
main .jp-RenderedHTMLCommon pre { background: var(--jp-cell-editor-background, #f5f5f5); padding: 0.4em 0.6em;
  margin: 0.5em 0 1em 0; border: 1px solid var(--jp-cell-editor-border-color, #e0e0e0); }
figure.book-figure { margin: 1.5em 0; }
figure.book-figure img { max-width: 100%; border: 1px solid #d0d7de; }
figure.book-figure figcaption { color: #57606a; margin-top: 0.3em; }
</style>"""

_TEMPLATE = (
    "{%- extends 'index.html.j2' -%}\n"
    "{%- block html_head_js -%}{%- endblock html_head_js -%}\n"  # no require.js from a CDN: nothing here needs it
    "{% block jupyter_widgets %}{% endblock jupyter_widgets %}\n"  # widget state would load its renderer from a CDN
    "{% block extra_css %}" + _BOOK_CSS + "{% endblock extra_css %}\n"
    "{%- block html_head_js_mathjax -%}" + _MATHJAX_CONFIG + "{%- endblock html_head_js_mathjax -%}\n"
    "{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}\n"
    # an output image's alternative text is its text form (the package's figures name themselves there)
    "{% block data_png scoped %}"
    '<div class="jp-RenderedImage jp-OutputArea-output {{ extra_class }}">'
    "<img src=\"data:image/png;base64,{{ output.data['image/png'] | escape_html }}\" "
    "alt=\"{{ (output.data.get('text/plain') or 'figure') | string | escape_html }}\""
    "{%- set width=output | get_metadata('width', 'image/png') -%}"
    "{%- if width is not none %} width=\"{{ width | escape_html }}\"{%- endif %}"
    "{%- set height=output | get_metadata('height', 'image/png') -%}"
    "{%- if height is not none %} height=\"{{ height | escape_html }}\"{%- endif %}>"
    "</div>{% endblock data_png %}\n"
    "{%- block body_header -%}{{ super() }}\n"
    '<div class="book-site">{{ resources.book.site }}</div>\n'
    "{{ resources.book.nav }}\n{%- endblock body_header -%}\n"
    "{% block body_footer %}{{ resources.book.nav_bottom }}\n{{ super() }}{% endblock body_footer %}\n"
)


def _exporter():
    try:
        import jinja2
        from nbconvert import HTMLExporter
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ModuleNotFoundError(_INSTALL_HINT) from exc
    return HTMLExporter(template_name="lab", theme="light", embed_images=True,
                        extra_loaders=[jinja2.DictLoader({"handeye_book.html.j2": _TEMPLATE})],
                        template_file="handeye_book.html.j2")


def html_from_notebook(nb, *, page: str, title: str, nav: str, source_dir: Path, exporter=None) -> str:
    """One book page: the notebook `nb` (stored outputs) with the navigation bar `nav` above and below.

    Parameters
    ----------
    page : str
        Path of the page inside the book (sets the relative path of MathJax).
    title : str
        The page's ``<title>`` (the site's name is appended).
    source_dir : Path
        The folder that relative image paths in the markdown are read from (they are embedded).
    """
    exporter = exporter or _exporter()
    nb = nb.copy()
    nb.metadata = dict(nb.metadata, title=f"{title} · {SITE_TITLE}")
    resources = {
        "metadata": {"name": title, "path": str(source_dir)},
        "book": {
            "mathjax": relative_href(f"{MATHJAX_DIR}/MathJax.js", page=page) + "?config=TeX-AMS-MML_HTMLorMML-full",
            "nav": nav,
            "nav_bottom": nav.replace('class="book-nav"', 'class="book-nav book-nav-bottom"', 1),
            "site": f"{SITE_TITLE} — an offline book of the notebooks",
        },
    }
    body, _ = exporter.from_notebook_node(nb, resources=resources)
    return body


def _markdown_notebook(markdown: str):
    import nbformat

    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_markdown_cell(markdown)
    cell.id = "page"  # fixed, not random: the same bytes every build
    nb.cells = [cell]
    nb.metadata = {"language_info": {"name": "python"}}
    return nb


def _escape_link_text(text: str) -> str:
    return text.replace("[", r"\[").replace("]", r"\]")


def index_markdown(*, intro: str, chapters: list[Page], solutions: list[Page], extras: list[Page],
                   docs: list[Page] = ()) -> str:
    """The contents page: `intro`, then one line per chapter (title linked, first sentence), the solutions, the
    documentation pages `docs` and `extras`."""
    lines = [f"# {SITE_TITLE}", "", intro, "", "## Chapters", ""]
    lines += [f"- [{_escape_link_text(p.title)}]({p.href})" + (f" — {p.summary}" if p.summary else "") for p in chapters]
    if solutions:
        lines += ["", "## Worked solutions of the exercises", ""]
        titles = {p.href: p.title for p in chapters}
        lines += [f"- [{_escape_link_text(titles.get(chapter_href_for(p, chapters) or '', p.title))}]({p.href})" for p in solutions]
    if docs:
        lines += ["", "## Documentation", ""]
        lines += [f"- [{_escape_link_text(p.title)}]({p.href})" + (f" — {p.summary}" if p.summary else "") for p in docs]
    lines += ["", "## Also in this book", ""]
    lines += [f"- [{_escape_link_text(p.title)}]({p.href})" + (f" — {p.summary}" if p.summary else "") for p in extras]
    return "\n".join(lines) + "\n"


def _figure_captions(figures_readme: str) -> dict[str, str]:
    """File stem → "the paper's | what" from the table of ``figures/README.md`` (rows ``| `stem` | … | … |``)."""
    captions = {}
    for line in figures_readme.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and re.fullmatch(r"`[^`]+`", cells[0]):
            paper = "" if cells[1] in ("—", "-", "") else f"{cells[1]}: "
            captions[cells[0].strip("`")] = paper + " | ".join(cells[2:])
    return captions


def figures_markdown(figures_readme: str, pngs: list[str]) -> str:
    """The figures page: ``figures/README.md`` and every PNG with its caption from that README's table."""
    captions = _figure_captions(figures_readme)
    parts = [figures_readme.rstrip(), "", "## The figures", ""]
    for name in pngs:
        stem = name.removesuffix(".png")
        caption = f"<code>{stem}</code>" + (f" — {html.escape(captions[stem])}" if stem in captions else "")
        parts.append(f'<figure class="book-figure" id="{stem}"><a href="figures/{name}"><img src="figures/{name}" alt="{stem}"></a>'
                     f"<figcaption>{caption}</figcaption></figure>")
        parts.append("")
    return "\n".join(parts)


# --------------------------------------------------------------------------------------------- building
def mathjax_source_dir() -> Path:
    """The MathJax 2.7 files shipped by the PyPI package ``jupyter-server-mathjax``."""
    try:
        import jupyter_server_mathjax
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ModuleNotFoundError(_INSTALL_HINT) from exc
    static = Path(jupyter_server_mathjax.__file__).parent / "static"
    if not (static / "MathJax.js").is_file():  # pragma: no cover - a broken installation
        raise FileNotFoundError(f"jupyter-server-mathjax: expected MathJax.js in {static}, found none")
    return static


def check_book_dir(outdir: str | Path) -> Path:
    """`outdir` as a Path if a book may be written there: missing, empty, or a book built earlier.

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
    """`source` as a Path if it is a checkout of the project (``README.md`` and ``notebooks/*.ipynb``)."""
    p = Path(source)
    if not (p / "notebooks").is_dir() or not any((p / "notebooks").glob("*.ipynb")):
        raise ValueError(f"`--source`: expected the project's folder, holding notebooks/*.ipynb, got {str(source)!r}, "
                         "which holds no notebooks/ with notebooks")
    if not (p / "README.md").is_file():
        raise ValueError(f"`--source`: expected the project's folder, holding README.md, got {str(source)!r}, which has none")
    return p


def default_source_dir() -> Path:
    """The checkout this package was installed from (editable install): the folder above ``handeye/``."""
    return Path(__file__).resolve().parents[2]


def _readme_parts(readme: str) -> tuple[str, str]:
    """README's title line (without ``#``) and its first paragraph (markdown)."""
    m = re.search(r"^#\s+(.*)$", readme, flags=re.M)
    title = _plain(m.group(1)) if m else "README"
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
    exporter = _exporter()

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

    written = [write(index_page, _markdown_notebook(index_markdown(intro=readme_intro, chapters=chapters, solutions=solutions,
                                                                   extras=[readme_page, figures_page], docs=docs)),
                     nav_html(page=index_page.href, prev=None, next=reading[0]), src)]
    for k, page in enumerate(reading):
        prev = reading[k - 1] if k > 0 else index_page
        nxt = reading[k + 1] if k + 1 < len(reading) else None
        extra = []
        if page is readme_page:
            nb, source_dir = _markdown_notebook(readme), src
        elif page.source is not None:
            sol = solutions_href_for(page, solutions)
            if sol:
                extra.append(("Worked solutions", sol))
            nb, source_dir = _read_notebook(page.source), page.source.parent
        else:
            nb, source_dir = _markdown_notebook(figures_markdown(figures_readme, pngs)), src
        written.append(write(page, nb, nav_html(page=page.href, prev=prev, next=nxt, extra=extra), source_dir))
    for k, page in enumerate(solutions):
        extra = []
        chapter = chapter_href_for(page, chapters)
        if chapter:
            extra.append((f"Chapter: {next(p.title for p in chapters if p.href == chapter)}", chapter))
        nav = nav_html(page=page.href, prev=solutions[k - 1] if k > 0 else None,
                       next=solutions[k + 1] if k + 1 < len(solutions) else None, extra=extra)
        written.append(write(page, _read_notebook(page.source), nav, page.source.parent))
    for k, page in enumerate(docs):
        nav = nav_html(page=page.href, prev=docs[k - 1] if k > 0 else None, next=docs[k + 1] if k + 1 < len(docs) else None)
        written.append(write(page, _markdown_notebook(page.source.read_text(encoding="utf-8")), nav, page.source.parent))
    return written
