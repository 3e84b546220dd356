"""The README, CONTRIBUTING.md and docs/*.md: links and anchors resolve, the README stays one short page whose first
screen routes each reader, its example ``dataset.toml`` loads with the package's own loader, and copied outputs
name the command that prints them."""

import math
import re
import textwrap
from pathlib import Path

import numpy as np
import pytest

from handeye.realdata.dataset import load_dataset

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
DOCS = sorted((REPO / "docs").glob("*.md"))
PAGES = [README, REPO / "CONTRIBUTING.md", *DOCS]

# The pages of the two readers the README routes beyond its own paths: the reviewer of stored outputs and the
# OpenCV user; both must exist and be linked from the README and the docs index.
ROUTED_PAGES = ("docs/reproducibility.md", "docs/from_opencv.md")

MAX_README_LINES = 150  # the target: a README a newcomer reads in a minute
MAX_PARAGRAPH_LINES = 6  # the target, counted in lines of 120 characters (a long line counts as several)
FIRST_SCREEN_LINES = 40  # what a 1080-pixel screen shows of the README rendered on GitHub, roughly

FENCE = re.compile(r"^```")
LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)")


def _rel(path: Path) -> str:
    return path.relative_to(REPO).as_posix()


def _prose_lines(text: str, *, keep_code: bool = False) -> list[tuple[int, str]]:
    """(line number, line) of every line outside fenced code blocks, inline code spans removed (or kept)."""
    out, fenced = [], False
    for k, line in enumerate(text.splitlines(), start=1):
        if FENCE.match(line.strip()):
            fenced = not fenced
            continue
        if not fenced:
            out.append((k, line if keep_code else re.sub(r"`[^`]*`", "", line)))
    return out


def _fenced_blocks(text: str) -> list[tuple[str, str, str]]:
    """(language, body, the nearest non-blank line above the fence) of every fenced code block."""
    blocks, lines, k = [], text.splitlines(), 0
    while k < len(lines):
        m = re.match(r"^```(\S*)\s*$", lines[k].strip())
        if m:
            above = next((lines[j].strip() for j in range(k - 1, -1, -1) if lines[j].strip()), "")
            end = next(j for j in range(k + 1, len(lines)) if lines[j].strip().startswith("```"))
            blocks.append((m.group(1), "\n".join(lines[k + 1:end]), above))
            k = end
        k += 1
    return blocks


def github_slug(heading: str) -> str:
    """The anchor GitHub gives a heading: text without markup, lower case, punctuation dropped, spaces → ``-``."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    text = re.sub(r"<[^>]+>|[`*]", "", text).strip().lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors_of(path: Path) -> set[str]:
    """Every heading anchor of the Markdown file `path` (duplicates numbered ``-1``, ``-2`` as GitHub does)."""
    seen: dict[str, int] = {}
    anchors = set()
    for _, line in _prose_lines(path.read_text(encoding="utf-8"), keep_code=True):
        m = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            slug = github_slug(m.group(1))
            anchors.add(slug if slug not in seen else f"{slug}-{seen[slug]}")
            seen[slug] = seen.get(slug, 0) + 1
    return anchors


def links_of(path: Path) -> list[tuple[int, str]]:
    """(line number, target) of every Markdown link and image in `path` outside code."""
    return [(k, m.group(3)) for k, line in _prose_lines(path.read_text(encoding="utf-8")) for m in LINK.finditer(line)]


def broken_links(path: Path, root: Path = REPO) -> list[str]:
    """Relative links of `path` whose file, folder or heading anchor does not exist, or that leave `root` (pages
    written elsewhere aside)."""
    broken = []
    for k, url in links_of(path):
        if re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:", url):
            continue  # https:, mailto:: not this test's business
        target, _, anchor = url.partition("#")
        resolved = (path.parent / target).resolve() if target else path
        inside = resolved == root or root in resolved.parents
        where = f"{path.relative_to(root).as_posix()}:{k}: {url}"
        if not inside or not resolved.exists():
            broken.append(f"{where} (no such file)")
        elif anchor and resolved.suffix == ".md" and anchor not in anchors_of(resolved):
            broken.append(f"{where} (no heading #{anchor} in {resolved.relative_to(root).as_posix()})")
    return broken


def paragraphs_of(text: str) -> list[tuple[int, list[str]]]:
    """(first line number, lines) of every prose paragraph: not code, tables, headings or comments; a list item
    starts a paragraph of its own."""
    paragraphs: list[tuple[int, list[str]]] = []
    current: list[str] = []
    start, fenced = 0, False
    for k, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if FENCE.match(s):
            fenced = not fenced
        item = re.match(r"([-*+]|\d+\.)\s", s)
        if fenced or FENCE.match(s) or not s or s.startswith(("|", "#", "<!--", "![")) or item:
            if current:
                paragraphs.append((start, current))
            current = []
            if item and not fenced:
                start, current = k, [s]
            continue
        if not current:
            start = k
        current.append(s)
    if current:
        paragraphs.append((start, current))
    return paragraphs


def paragraph_length(lines: list[str]) -> int:
    """Lines of 120 characters the paragraph fills (a line of 300 characters counts as 3)."""
    return sum(max(1, math.ceil(len(line) / 120)) for line in lines)


# ----------------------------------------------------------------------------------------- the helpers themselves
def test_github_slugs_and_anchors(tmp_path):
    assert github_slug("Engineer: calibrate your own arm") == "engineer-calibrate-your-own-arm"
    assert github_slug("The JSON report of `reproduce`") == "the-json-report-of-reproduce"
    assert github_slug("What is achievable") == "what-is-achievable"
    page = tmp_path / "p.md"
    page.write_text("# A\n\n```\n# not a heading\n```\n\n## A\n\n[x](#a-1) [y](#nowhere) [z](missing.md)\n")
    assert anchors_of(page) == {"a", "a-1"}
    assert broken_links(page, root=tmp_path) == ["p.md:9: #nowhere (no heading #nowhere in p.md)",
                                                 "p.md:9: missing.md (no such file)"]


def test_paragraphs_count_list_items_apart_and_long_lines_as_several():
    text = "one\ntwo\n\n- item\n  more\n- next\n\n| a | b |\n\n```\nx\ny\n```\n" + "w" * 250 + "\n"
    paras = paragraphs_of(text)
    assert [p for _, p in paras] == [["one", "two"], ["- item", "more"], ["- next"], ["w" * 250]]
    assert [paragraph_length(p) for _, p in paras] == [2, 2, 1, 3]


# ----------------------------------------------------------------------------------------- every page
@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_every_relative_link_and_anchor_resolves(page):
    assert links_of(page), f"{_rel(page)} links nowhere"
    assert broken_links(page) == []


def test_the_routed_pages_exist_and_the_readme_links_them():
    assert all((REPO / name).is_file() for name in ROUTED_PAGES)
    linked = {_rel((README.parent / url.partition("#")[0]).resolve()) for _, url in links_of(README)}
    assert set(ROUTED_PAGES) <= linked  # the README routes readers to both


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_no_paragraph_is_over_six_lines(page):
    long = [(k, paragraph_length(p)) for k, p in paragraphs_of(page.read_text(encoding="utf-8"))
            if paragraph_length(p) > MAX_PARAGRAPH_LINES]
    assert long == [], f"{_rel(page)}: paragraphs (line, length) over {MAX_PARAGRAPH_LINES} lines: {long}"


def test_every_docs_page_is_in_the_docs_index_and_the_index_in_the_readme():
    index = REPO / "docs" / "README.md"
    listed = {_rel((index.parent / url.partition("#")[0]).resolve()) for _, url in links_of(index)}
    assert {_rel(p) for p in DOCS if p != index} <= listed
    assert set(ROUTED_PAGES) <= listed
    assert "docs/README.md" in {_rel((README.parent / url.partition("#")[0]).resolve()) for _, url in links_of(README)}


def test_copied_console_outputs_name_the_command_that_printed_them():
    """A block without a language in docs/ is a copied output; the comment above it says how to regenerate it."""
    found = 0
    for page in DOCS:
        for language, body, above in _fenced_blocks(page.read_text(encoding="utf-8")):
            if language == "":
                found += 1
                m = re.fullmatch(r"<!-- output: (python (-m handeye|benchmarks/)\S* .*?|python -m handeye \S+) -->", above)
                assert m, f"{_rel(page)}: an output block ({body[:60]!r}…) is not preceded by <!-- output: COMMAND -->"
    assert found >= 2  # achievable's table and calibrate's output on the real data set


def test_the_full_schema_in_docs_is_the_loaders_own():
    source = (REPO / "handeye" / "realdata" / "dataset.py").read_text(encoding="utf-8")
    docstring = source.split('"""')[1]
    schema = textwrap.dedent(docstring.split("::\n\n", 1)[1].split("\n\nThe pose file's lines")[0])
    blocks = [body for language, body, above in _fenced_blocks((REPO / "docs" / "calibrate.md").read_text(encoding="utf-8"))
              if language == "toml" and "dataset.py" in above]
    assert blocks == [schema.rstrip("\n")]


# ----------------------------------------------------------------------------------------- the README
def test_readme_is_at_most_150_lines():
    n = len(README.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_README_LINES, f"README.md has {n} lines; move detail to docs/"


def test_the_first_screen_routes_each_reader():
    first = "\n".join(README.read_text(encoding="utf-8").splitlines()[:FIRST_SCREEN_LINES])
    assert "notebooks/00_primer.ipynb" in first  # student or lecturer
    assert "handeye book" in first  # the offline book
    assert "handeye reproduce" in first and "docs/findings.md" in first  # reviewer of the paper
    assert "handeye calibrate" in first and "#engineer-calibrate-your-own-arm" in first  # engineer
    for word in ("CI", "chromium", "Chromium", "selenium"):  # those belong to CONTRIBUTING.md
        assert not re.search(rf"\b{word}\b", first), word


def _section(text: str, heading: str) -> str:
    return text.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]


def test_quick_start_keeps_the_ci_commands_and_names_the_lighter_installs():
    quick = _section(README.read_text(encoding="utf-8"), "Quick start")
    assert ("<!-- ci:setup -->\n```bash\npython3 -m venv .venv && .venv/bin/pip install -c environment/constraints.txt "
            "-e \".[dev]\" && .venv/bin/python -m handeye reproduce\n```") in quick  # .ci/run reads these
    assert "<!-- ci:test -->\n```bash\n.venv/bin/python -m pytest -n 2 --dist loadfile\n```" in quick
    assert "`pip install -c environment/constraints.txt .`" in quick  # the library alone, no extras
    assert "`pip install -c environment/constraints.txt \".[notebooks]\"`" in quick


def _example_dataset(root: Path) -> Path:
    """The README's example ``dataset.toml`` and ``poses.csv`` written into `root`, with the images they list."""
    blocks = _fenced_blocks(_section(README.read_text(encoding="utf-8"), "Engineer: calibrate your own arm"))
    (toml,) = [body for language, body, _ in blocks if language == "toml"]
    (poses,) = [body for language, body, _ in blocks if language == "csv"]
    (root / "dataset.toml").write_text(toml + "\n", encoding="utf-8")
    (root / "poses.csv").write_text(poses + "\n", encoding="utf-8")
    for row in poses.splitlines()[1:]:
        image = root / row.split(",")[0]
        image.parent.mkdir(parents=True, exist_ok=True)
        image.write_bytes(b"")  # the loader checks that each image exists; detection is calibrate's business
    return root


def test_the_readme_example_dataset_loads_with_the_package_loader(tmp_path):
    dataset = load_dataset(_example_dataset(tmp_path))
    assert dataset.setup == "eye_in_hand" and dataset.target.type == "chessboard"
    assert dataset.camera is None  # Zhang intrinsics from the images, as the README says
    assert dataset.n_views == 3 and dataset.declared["frame"] == "gripper2base"
    assert dataset.repeatability_mm == 0.05 and dataset.jitter_deg == 0.005
    np.testing.assert_allclose(dataset.Ts_gripper2base[0, :3, 3], [412.0, -105.0, 630.0], rtol=0, atol=1e-9)  # m → mm
    turned = [np.degrees(np.arccos(np.clip((np.trace(dataset.Ts_gripper2base[0, :3, :3].T @ T[:3, :3]) - 1) / 2, -1, 1)))
              for T in dataset.Ts_gripper2base[1:]]
    np.testing.assert_allclose(turned, [20.0, 20.0], atol=0.01)  # the README asks for turns of 20–90°; its rows do


LABELS = ("recommended:", "T_cam2gripper (mm)", "1σ", "99.73 %", "warnings:")  # calibrate's console output


def test_the_readme_explains_the_labels_of_calibrates_output():
    reading = README.read_text(encoding="utf-8").split("### Reading the answer\n", 1)[1].split("\n## ", 1)[0]
    for label in LABELS[:-1]:
        assert f"`{label}" in reading, label
    assert "warning" in reading
    (copied,) = [body for language, body, above in _fenced_blocks((REPO / "docs" / "calibrate.md").read_text(encoding="utf-8"))
                 if language == "" and "handeye calibrate" in above]
    assert [label for label in LABELS if label not in copied] == []  # the output the README explains, as docs/ shows it


@pytest.mark.slow
def test_calibrate_still_prints_the_labels_the_readme_explains(capsys):
    from handeye.output.cli import main

    assert main(["calibrate", str(REPO / "datasets" / "ros-industrial-test_set_10x10")]) == 0
    printed = capsys.readouterr().out
    assert [label for label in LABELS if label not in printed] == []


# ----------------------------------------------------------------------------------------- CONTRIBUTING.md
def test_contributing_covers_ci_and_every_environment_variable_the_checks_read():
    text = (REPO / "CONTRIBUTING.md").read_text(encoding="utf-8")
    sources = [REPO / ".ci" / "run", *sorted((REPO / "tests").rglob("*.py"))]
    names = {n for p in sources for n in re.findall(r"\bHANDEYE_[A-Z_]+\b", p.read_text(encoding="utf-8"))}
    assert {"HANDEYE_REQUIRE_BROWSER", "HANDEYE_SCREENSHOTS"} <= names
    assert [n for n in sorted(names) if n not in text] == []
    for needed in (".ci/run", "<!-- ci:setup -->", "chromium-driver", "environment/environment.yml", "binder/",
                   "python -m handeye figures", "--save-results results/study_full.json", "fresh kernel"):
        assert needed in text, needed
