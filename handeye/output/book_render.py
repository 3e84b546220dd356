"""The book's rendering: one notebook (stored outputs) to one HTML page, and the pages the book writes itself.

:func:`html_from_notebook` runs nbconvert's HTML exporter (JupyterLab look) with the book's template: MathJax from
the book's own copy, no script from a CDN, a navigation bar above and below; :func:`index_markdown` and
:func:`figures_markdown` are the contents page and the figures page, as Markdown.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

from .book_links import relative_href
from .book_pages import Page, chapter_href_for


SITE_TITLE = "handeye"

MATHJAX_DIR = "mathjax"
"""Folder of the book holding the copy of MathJax."""

INSTALL_HINT = "the book needs nbconvert, nbformat and jupyter-server-mathjax: pip install 'handeye[book]'"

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


def html_exporter():
    """nbconvert's HTML exporter with the book's template (JupyterLab look, light theme, images embedded).

    Returns
    -------
    nbconvert.HTMLExporter

    Raises
    ------
    ModuleNotFoundError
        If nbconvert or jinja2 is missing (the message says which extra to install).
    """
    try:
        import jinja2
        from nbconvert import HTMLExporter
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ModuleNotFoundError(INSTALL_HINT) from exc
    return HTMLExporter(template_name="lab", theme="light", embed_images=True,
                        extra_loaders=[jinja2.DictLoader({"handeye_book.html.j2": _TEMPLATE})],
                        template_file="handeye_book.html.j2")


def html_from_notebook(nb, *, page: str, title: str, nav: str, source_dir: Path, exporter=None) -> str:
    """One book page: the notebook `nb` (stored outputs) with the navigation bar `nav` above and below.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook (or a Markdown page made one, :func:`~.book_pages.notebook_from_markdown`).
    page : str
        Path of the page inside the book (sets the relative path of MathJax).
    title : str
        The page's ``<title>`` (the site's name is appended).
    nav : str
        The navigation bar (:func:`~.book_links.nav_html`).
    source_dir : Path
        The folder that relative image paths in the markdown are read from (they are embedded).
    exporter : nbconvert.HTMLExporter, optional
        One made by :func:`html_exporter`, reused across pages (a new one if None).

    Returns
    -------
    str
        The page's HTML.
    """
    exporter = exporter or html_exporter()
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


def _escape_link_text(text: str) -> str:
    return text.replace("[", r"\[").replace("]", r"\]")


def index_markdown(*, intro: str, chapters: list[Page], solutions: list[Page], extras: list[Page],
                   docs: list[Page] = ()) -> str:
    """The contents page: `intro`, then one line per chapter (title linked, first sentence), the solutions, the
    documentation pages `docs` and `extras`.

    Parameters
    ----------
    intro : str
        Markdown: the README's first paragraph.
    chapters, solutions, extras, docs : list of Page
        The book's pages by section.

    Returns
    -------
    str
        The page's Markdown.
    """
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
    """The figures page: ``figures/README.md`` and every PNG with its caption from that README's table.

    Parameters
    ----------
    figures_readme : str
        The text of ``figures/README.md``.
    pngs : list of str
        The PNG file names in ``figures/``, in the order shown.

    Returns
    -------
    str
        The page's Markdown (figures as HTML ``<figure>`` elements).
    """
    captions = _figure_captions(figures_readme)
    parts = [figures_readme.rstrip(), "", "## The figures", ""]
    for name in pngs:
        stem = name.removesuffix(".png")
        caption = f"<code>{stem}</code>" + (f" — {html.escape(captions[stem])}" if stem in captions else "")
        parts.append(f'<figure class="book-figure" id="{stem}"><a href="figures/{name}"><img src="figures/{name}" alt="{stem}"></a>'
                     f"<figcaption>{caption}</figcaption></figure>")
        parts.append("")
    return "\n".join(parts)
