"""The book's links: navigation bars, relative links into the book, GitHub's heading anchors, no network resource.

A page written for GitHub (the README, ``docs/*.md``) links to the project's files; :func:`links_resolved` points
each link at the file's page inside the book (or unlinks it), and :func:`external_resources_from_html` finds
anything a page would load from elsewhere, which the build refuses.
"""

from __future__ import annotations

import html
import re

from .book_pages import Page


def relative_href(target: str, *, page: str) -> str:
    """`target` (a path inside the book) as a link from `page` (another path inside the book).

    Parameters
    ----------
    target : str
        Path inside the book, forward slashes.
    page : str
        The page that links to it.

    Returns
    -------
    str
        ``../`` once per folder of `page`, then `target`.
    """
    depth = page.count("/")
    return "../" * depth + target


def nav_html(*, page: str, prev: Page | None, next: Page | None, extra: list[tuple[str, str]] = ()) -> str:
    """The navigation bar of `page`: previous, contents, next, then `extra` (label, href) links.

    Parameters
    ----------
    page : str
        Path of the page inside the book.
    prev, next : Page or None
        The pages before and after it in reading order.
    extra : list of (str, str)
        More links: label and path inside the book.

    Returns
    -------
    str
        A ``<nav class="book-nav">`` element.
    """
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
    page_html : str
        The rendered page.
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

    Returns
    -------
    str
        The page with its links rewritten.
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
    """The anchor GitHub gives a heading of plain text `text`: lower case, punctuation dropped, spaces → ``-``.

    Parameters
    ----------
    text : str
        The heading's plain text.

    Returns
    -------
    str
    """
    return re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")


_HEADING = re.compile(r'<(h[1-6]) id="([^"]*)">(.*?)<a class="anchor-link" href="#\2">¶</a></\1>', re.S)


def github_anchors_in_html(page_html: str) -> str:
    """`page_html` with each heading's id (nbconvert's ``What-is-achievable``) replaced by GitHub's
    (``what-is-achievable``; repeated headings numbered ``-1``, ``-2``), so links written for GitHub resolve.

    Parameters
    ----------
    page_html : str
        A page rendered by nbconvert.

    Returns
    -------
    str
    """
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
    CSS ``url(…)`` with a scheme or ``//`` (links a reader may follow are not resources and are not listed).

    Parameters
    ----------
    page_html : str
        A rendered page.

    Returns
    -------
    list of str
        The URLs, in the order they appear (empty for a page that needs no network).
    """
    return [next(g for g in m.groups() if g) for m in _EXTERNAL_RESOURCE.finditer(page_html)]
