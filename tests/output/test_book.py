"""The offline book (``python -m handeye book``): reading the notebooks, links, no network resource, determinism.

The browser's view of the same pages is tested in ``test_browser.py``.
"""

import html
import re
import shutil
from pathlib import Path

import nbformat
import pytest

from handeye.output import book
from handeye.output.cli import main

REPO = Path(__file__).resolve().parents[2]

# Hosts a notebook page may pull scripts from by default (nbconvert's require.js, MathJax, widgets, mermaid).
CDN_HOSTS = ("cdnjs", "cdn.jsdelivr", "jsdelivr.net", "unpkg.com", "mathjax.org", "googleapis", "cloudflare")


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The book of a snapshot of the project's README, CONTRIBUTING, docs, notebooks and figures (so a second build
    sees the same sources)."""
    snapshot = tmp_path_factory.mktemp("source")
    for name in ("README.md", "CONTRIBUTING.md"):
        shutil.copyfile(REPO / name, snapshot / name)
    for folder in ("notebooks", "figures", "docs"):
        shutil.copytree(REPO / folder, snapshot / folder, ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"))
    out = tmp_path_factory.mktemp("book") / "book"
    pages = book.build_book(out, source=snapshot)
    return out, pages, snapshot


# ----------------------------------------------------------------------------------------- reading
def test_first_sentence_does_not_end_at_an_abbreviation_or_inside_maths():
    text = "The method (eq. 4–11) uses $a.b$ and `x. Y` here. Then more.\nSame paragraph."
    assert book.first_sentence_from_markdown(text) == "The method (eq. 4–11) uses $a.b$ and `x. Y` here."


def test_first_sentence_skips_headings_and_lists_and_stops_at_the_paragraph():
    assert book.first_sentence_from_markdown("## A heading\n\n- a list\n\nOne line\nwithout a stop\n\nNext. Para.") == \
        "One line without a stop"
    assert book.first_sentence_from_markdown("# only a heading\n") == ""


def test_title_and_summary_from_the_first_heading():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("x = 1"),
                nbformat.v4.new_markdown_cell("# 07 — The *method* `X`\n\nIt works. Really.")]
    assert book.title_and_summary_from_notebook(nb, "fallback") == ("07 — The method X", "It works.")
    assert book.title_and_summary_from_notebook(nbformat.v4.new_notebook(), "fallback") == ("fallback", "")


def test_every_notebook_is_a_chapter_in_file_name_order():
    chapters, solutions = book.chapters_from_notebooks(REPO / "notebooks")
    names = sorted(p.name for p in (REPO / "notebooks").glob("*.ipynb"))
    assert [p.source.name for p in chapters] == names
    assert [p.href for p in chapters] == [n.removesuffix(".ipynb") + ".html" for n in names]
    assert all(p.title and p.summary for p in chapters), [p.href for p in chapters if not (p.title and p.summary)]
    assert [p.source.name for p in solutions] == sorted(p.name for p in (REPO / "notebooks" / "solutions").glob("*.ipynb"))


# ----------------------------------------------------------------------------------------- links
def test_relative_href_climbs_out_of_subfolders():
    assert book.relative_href("index.html", page="index.html") == "index.html"
    assert book.relative_href("mathjax/MathJax.js", page="solutions/a.html") == "../mathjax/MathJax.js"


def test_links_point_into_the_book_or_are_unlinked():
    page_html = ('<a href="notebooks/02_x.ipynb">ch</a> <a href="datasets/LICENSE">src</a> <a href="https://x.org">ext</a> '
                 '<a class="anchor-link" href="#sec">¶</a> <a href="../figures/f.png">fig</a> <a href="../../up.html">up</a>')
    out = book.links_resolved(page_html, page="solutions/s.html", book_files={"figures/f.png", "02_x.html"},
                              notebook_pages={"02_x.ipynb": "02_x.html"})
    assert '<a href="../02_x.html">ch</a>' in out
    assert "<a>src</a>" in out and "<a>up</a>" in out  # not in the book: unlinked, text kept
    assert '<a href="https://x.org">ext</a>' in out and 'href="#sec"' in out
    assert '<a href="../figures/f.png">fig</a>' in out


def test_external_resources_are_found_and_links_are_not():
    page_html = ('<script src="https://cdnjs.cloudflare.com/require.js"></script><link rel="stylesheet" href="//fonts.x/css">'
                 '<style>@import url("http://a/b.css"); .x {background: url(https://a/i.png)}</style>'
                 '<img src="data:image/png;base64,AAAA"><script src="mathjax/MathJax.js?config=X"></script>'
                 '<a href="https://example.org/paper">the paper</a>')
    assert book.external_resources_from_html(page_html) == [
        "https://cdnjs.cloudflare.com/require.js", "//fonts.x/css", "http://a/b.css", "https://a/i.png"]


def test_links_are_read_from_the_source_files_folder_and_go_to_its_page():
    page_html = ('<a href="../README.md#quick-start">r</a> <a href="commands.md#calibrate">c</a> '
                 '<a href="../notebooks/00_primer.ipynb">nb</a> <a href="../figures/f.png">fig</a> '
                 '<a href="../handeye/realdata/dataset.py">src</a> <a href="from_opencv.md">not yet written</a>')
    pages = {"README.md": "readme.html", "docs/commands.md": "docs/commands.html", "CONTRIBUTING.md": "docs/contributing.html"}
    out = book.links_resolved(page_html, page="docs/contributing.html", source="docs/x.md", source_pages=pages,
                              book_files={"readme.html", "docs/commands.html", "00_primer.html", "figures/f.png"},
                              notebook_pages={"00_primer.ipynb": "00_primer.html"})
    assert re.findall(r'href="([^"]+)"', out) == ["../readme.html#quick-start", "../docs/commands.html#calibrate",
                                                  "../00_primer.html", "../figures/f.png"]
    assert "<a>src</a>" in out and "<a>not yet written</a>" in out
    # CONTRIBUTING.md sits at the top of the project but its page in docs/: its links are read from the top
    out = book.links_resolved('<a href="docs/commands.md">c</a> <a href="README.md">r</a>', page="docs/contributing.html",
                              source="CONTRIBUTING.md", source_pages=pages, book_files={"readme.html", "docs/commands.html"},
                              notebook_pages={})
    assert re.findall(r'href="([^"]+)"', out) == ["../docs/commands.html", "../readme.html"]


def test_headings_get_githubs_anchors():
    page_html = ('<h2 id="Engineer:-calibrate-your-own-arm">Engineer: calibrate your own arm<a class="anchor-link" '
                 'href="#Engineer:-calibrate-your-own-arm">¶</a></h2>\n'
                 '<h1 id="The-JSON-report-of-reproduce">The JSON report of <code>reproduce</code><a class="anchor-link" '
                 'href="#The-JSON-report-of-reproduce">¶</a></h1>\n'
                 '<h3 id="Notes">Notes<a class="anchor-link" href="#Notes">¶</a></h3><h3 id="Notes">Notes<a class="anchor-link" '
                 'href="#Notes">¶</a></h3>')
    out = book.github_anchors_in_html(page_html)
    assert re.findall(r'id="([^"]+)"', out) == ["engineer-calibrate-your-own-arm", "the-json-report-of-reproduce",
                                                "notes", "notes-1"]
    assert re.findall(r'href="#([^"]+)"', out) == re.findall(r'id="([^"]+)"', out)


def test_documentation_pages_are_the_docs_index_first_then_the_rest_then_contributing(tmp_path):
    (tmp_path / "docs").mkdir()
    for name in ("zeta.md", "README.md", "alpha.md"):
        (tmp_path / "docs" / name).write_text(f"# {name}\n\nAbout {name}. More.\n")
    (tmp_path / "CONTRIBUTING.md").write_text("# Contributing\n\nHow. Why.\n")
    pages = book.doc_pages_from_source(tmp_path)
    assert [p.href for p in pages] == ["docs/index.html", "docs/alpha.html", "docs/zeta.html", "docs/contributing.html"]
    assert (pages[1].title, pages[1].summary) == ("alpha.md", "About alpha.md.")
    (tmp_path / "docs" / "contributing.md").write_text("# clash\n")
    with pytest.raises(ValueError, match="contributing.md and CONTRIBUTING.md, which both become docs/contributing.html"):
        book.doc_pages_from_source(tmp_path)
    assert book.doc_pages_from_source(tmp_path / "nowhere") == []


def test_nav_has_previous_contents_next_and_extras():
    a, b = book.Page("a.html", "A <1>"), book.Page("solutions/b.html", "B")
    nav = book.nav_html(page="solutions/c.html", prev=a, next=b, extra=[("Worked solutions", "solutions/d.html")])
    assert re.findall(r'href="([^"]+)"', nav) == ["../a.html", "../index.html", "../solutions/b.html", "../solutions/d.html"]
    assert "A &lt;1&gt;" in nav and 'rel="prev"' in nav and 'rel="next"' in nav


# ----------------------------------------------------------------------------------------- folders
def test_a_folder_holding_other_files_is_refused_and_left_alone(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match=r"`DIR`: expected an empty folder or a book built earlier .* holds 1 entry"):
        book.build_book(tmp_path, source=REPO)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]
    with pytest.raises(ValueError, match="which is a file"):
        book.check_book_dir(tmp_path / "notes.txt")


def test_a_source_without_notebooks_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"`--source`: expected the project's folder, holding notebooks/\*\.ipynb"):
        book.build_book(tmp_path / "out", source=tmp_path)
    assert not (tmp_path / "out").exists()


def test_cli_bad_folder_is_status_2(tmp_path, capsys):
    (tmp_path / "x").write_text("")
    assert main(["book", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "book: error: `DIR`: expected a folder" in err and "which is a file" in err and err.count("\n") == 1


# ----------------------------------------------------------------------------------------- the built book
@pytest.mark.slow
def test_the_book_has_every_page_in_reading_order(built):
    out, pages, source = built
    chapters, solutions = book.chapters_from_notebooks(source / "notebooks")
    docs = book.doc_pages_from_source(source)
    assert {p.source.name for p in docs} == {p.name for p in (REPO / "docs").glob("*.md")} | {"CONTRIBUTING.md"}
    expected = ["index.html", "readme.html", *[p.href for p in chapters], "figures.html", *[p.href for p in solutions],
                *[p.href for p in docs]]
    assert [p.relative_to(out).as_posix() for p in pages] == expected
    index = (out / "index.html").read_text(encoding="utf-8")
    positions = [index.index(f'href="{p.href}"') for p in chapters]
    assert positions == sorted(positions)  # the contents list the chapters in reading order
    assert (out / book.MATHJAX_DIR / "MathJax.js").is_file() and (out / book.MARKER).is_file()


@pytest.mark.slow
def test_no_page_loads_anything_from_the_network(built):
    out, pages, source = built
    for page in pages:
        text = page.read_text(encoding="utf-8")
        assert book.external_resources_from_html(text) == [], page.name
        hosts = [h for h in CDN_HOSTS if h in text]
        assert hosts == [], f"{page.name} names {hosts}"
        scripts = re.findall(r'<script[^>]*\ssrc="([^"]+)"', text)
        mathjax = book.relative_href(f"{book.MATHJAX_DIR}/MathJax.js", page=page.relative_to(out).as_posix())
        assert [s.split("?")[0] for s in scripts] == [mathjax], page.name  # the only script file: the local MathJax
        assert (page.parent / mathjax).resolve().is_file()


@pytest.mark.slow
def test_every_relative_link_and_image_resolves_inside_the_book(built):
    out, pages, source = built
    for page in pages:
        text = page.read_text(encoding="utf-8")
        for url in re.findall(r'<(?:a|img|link|script)\b[^>]*?\s(?:href|src)="([^"#?]+)', text):
            if not re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:", url):
                target = (page.parent / url).resolve()
                assert target.is_file() and out.resolve() in target.parents, f"{page.name}: {url}"


@pytest.mark.slow
def test_every_anchor_of_a_link_into_the_book_exists(built):
    """The README and docs link to headings (``docs/calibrate.md#the-data-set``): in the book they land on one."""
    out, pages, source = built
    checked = 0
    for page in pages:
        for url in re.findall(r'<a\b[^>]*?\shref="([^"]*#[^"]+)"', page.read_text(encoding="utf-8")):
            path, _, anchor = html.unescape(url).partition("#")
            if re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:", path):
                continue
            target = (page.parent / path).resolve() if path else page
            assert f'id="{anchor}"' in target.read_text(encoding="utf-8"), f"{page.relative_to(out)}: {url}"
            checked += 1
    readme = (out / "readme.html").read_text(encoding="utf-8")
    assert 'href="docs/calibrate.html#the-data-set"' in readme and checked > 20


@pytest.mark.slow
def test_figures_are_embedded_in_chapters_and_copied_for_the_figures_page(built):
    out, _, source = built
    for nb_path in sorted((source / "notebooks").glob("*.ipynb")):
        nb = nbformat.read(nb_path, as_version=4)
        n_png = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
        text = (out / f"{nb_path.stem}.html").read_text(encoding="utf-8")
        assert text.count('src="data:image/png;base64,') >= n_png, nb_path.name
    pngs = sorted(p.name for p in (source / "figures").glob("*.png"))
    assert sorted(p.name for p in (out / "figures").glob("*.png")) == pngs
    for name in pngs:
        assert (out / "figures" / name).read_bytes() == (source / "figures" / name).read_bytes()
        assert f'<a href="figures/{name}">' in (out / "figures.html").read_text(encoding="utf-8")


@pytest.mark.slow
def test_chapters_and_solutions_link_each_other(built):
    out, _, source = built
    chapters, solutions = book.chapters_from_notebooks(source / "notebooks")
    for sol in solutions:
        chapter = book.chapter_href_for(sol, chapters)
        if chapter is not None:
            assert f'href="../{chapter}"' in (out / sol.href).read_text(encoding="utf-8")
            assert f'href="{sol.href}"' in (out / chapter).read_text(encoding="utf-8")


@pytest.mark.slow
def test_building_twice_gives_the_same_bytes_and_replaces_the_old_book(built, tmp_path):
    out, _, source = built
    again = tmp_path / "again"
    again.mkdir()
    (again / book.MARKER).write_text("")  # an older book, with a page the new one does not have
    (again / "stale.html").write_text("left from an older build")
    assert main(["book", str(again), "--source", str(source)]) == 0  # replaced, stale page and all
    first, second = _files(out), _files(again)
    assert sorted(first) == sorted(second)
    assert [name for name in first if first[name] != second[name]] == []


def test_never_executed_code_cells_are_counted(tmp_path):
    nb = nbformat.v4.new_notebook()
    done = nbformat.v4.new_code_cell("x = 1")
    done.execution_count = 1
    nb.cells = [done, nbformat.v4.new_code_cell("y = 2"), nbformat.v4.new_code_cell("  "), nbformat.v4.new_markdown_cell("# t")]
    (tmp_path / "solutions").mkdir()
    nbformat.write(nb, tmp_path / "01_a.ipynb")
    nbformat.write(nb, tmp_path / "solutions" / "01_a_solutions.ipynb")
    assert book.unexecuted_notebooks(tmp_path) == [(tmp_path / "01_a.ipynb", 1), (tmp_path / "solutions" / "01_a_solutions.ipynb", 1)]


def _tiny_project(root: Path) -> Path:
    """A project of two notebooks, one solutions notebook, one figure and a README with an image and links."""
    (root / "notebooks" / "solutions").mkdir(parents=True)
    (root / "figures").mkdir()
    png = bytes.fromhex("89504e470d0a1a0a0000000d4948445200000001000000010806000000"
                        "1f15c4890000000d49444154789c6360f8cfc0f01f0005fe02fea7d6a4ff0000000049454e44ae426082")
    (root / "figures" / "fig1_a.png").write_bytes(png)
    (root / "figures" / "README.md").write_text("# figures\n\n| file | the paper's | what |\n| --- | --- | --- |\n"
                                                "| `fig1_a` | Figure 1 | a one-pixel figure |\n")
    (root / "README.md").write_text("# tiny\n\nA tiny project about $x^2$.\n\n![Figure 1](figures/fig1_a.png)\n\n"
                                    "See [the first notebook](notebooks/01_one.ipynb), [the data](datasets/LICENSE) "
                                    "and [the web](https://example.org).\n")
    for stem, heading in (("01_one", "# 01 — One\n\nFirst $a$. Second."), ("02_two", "# 02 — Two\n\nThe second one.")):
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_markdown_cell(heading)]
        nbformat.write(nb, root / "notebooks" / f"{stem}.ipynb")
    sol = nbformat.v4.new_notebook()
    sol.cells = [nbformat.v4.new_markdown_cell("# 01 — Solutions\n\nAnswered.")]
    nbformat.write(sol, root / "notebooks" / "solutions" / "01_one_solutions.ipynb")
    return root


def test_a_tiny_project_gives_a_linked_book_with_the_readme_figures(tmp_path):
    src = _tiny_project(tmp_path / "src")
    pages = book.build_book(tmp_path / "out", source=src)
    out = tmp_path / "out"
    assert [p.relative_to(out).as_posix() for p in pages] == [
        "index.html", "readme.html", "01_one.html", "02_two.html", "figures.html", "solutions/01_one_solutions.html"]
    readme = (out / "readme.html").read_text(encoding="utf-8")
    assert 'href="01_one.html"' in readme  # a notebook link goes to its page
    assert "<a>the data</a>" in readme and 'href="https://example.org"' in readme  # not in the book: unlinked
    assert re.search(r'<img[^>]*src="data:image/png;base64,', readme)  # the README's figure, embedded
    index = (out / "index.html").read_text(encoding="utf-8")
    assert "[01 — One](01_one.html)" not in index and 'href="01_one.html">01 — One</a> — First $a$.' in index
    assert 'href="solutions/01_one_solutions.html">01 — One</a>' in index  # solutions listed under their chapter
    one = (out / "01_one.html").read_text(encoding="utf-8")
    assert 'href="02_two.html" rel="next"' in one and 'href="solutions/01_one_solutions.html">Worked solutions' in one
    assert "Figure 1: a one-pixel figure" in (out / "figures.html").read_text(encoding="utf-8")
    assert (out / "figures" / "fig1_a.png").read_bytes() == (src / "figures" / "fig1_a.png").read_bytes()


def test_a_tiny_project_renders_its_docs_and_contributing_with_links_between_them(tmp_path):
    src = _tiny_project(tmp_path / "src")
    (src / "README.md").write_text("# tiny\n\nA tiny project.\n\n## Quick start\n\nSee [the data-set format](docs/format.md#the-keys), "
                                   "[the docs](docs/README.md) and [how to help](CONTRIBUTING.md).\n")
    (src / "docs").mkdir()
    (src / "docs" / "README.md").write_text("# Documentation\n\nThe pages. [Format](format.md).\n")
    (src / "docs" / "format.md").write_text("# The format\n\nKeys. Back to [the start](../README.md#quick-start).\n\n"
                                            "## The keys\n\n![Figure 1](../figures/fig1_a.png)\n")
    (src / "CONTRIBUTING.md").write_text("# Contributing\n\nRun [the tests](docs/format.md).\n")
    pages = book.build_book(tmp_path / "out", source=src)
    out = tmp_path / "out"
    assert [p.relative_to(out).as_posix() for p in pages][-3:] == ["docs/index.html", "docs/format.html", "docs/contributing.html"]
    readme = (out / "readme.html").read_text(encoding="utf-8")
    assert re.findall(r'href="(docs/[^"]+)"', readme) == ["docs/format.html#the-keys", "docs/index.html", "docs/contributing.html"]
    fmt = (out / "docs" / "format.html").read_text(encoding="utf-8")
    assert 'id="the-keys"' in fmt and 'href="../readme.html#quick-start"' in fmt and 'id="quick-start"' in readme
    assert 'href="../docs/format.html"' in (out / "docs" / "contributing.html").read_text(encoding="utf-8")
    assert 'rel="prev"' in fmt and 'rel="next"' in fmt  # docs/index ← format → contributing
    index = (out / "index.html").read_text(encoding="utf-8")
    assert '<h2 id="Documentation">' in index and 'href="docs/format.html">The format</a> — Keys.' in index
