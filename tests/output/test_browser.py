"""The offline book in a real browser: headless Chromium opens every page of a freshly built book.

The book is built from the current notebooks into a temporary folder, and Chromium (Debian's ``chromium`` and
``chromium-driver``, driven by selenium) opens each page from ``file://`` with the network cut off (a proxy that
refuses, a resolver that finds nothing), as a reader without network would. For every page it takes a
screenshot (into ``$HANDEYE_SCREENSHOTS`` if set, else a temporary folder, printed) and checks that

- MathJax typeset every formula and no raw TeX (``$…$``, ``\\begin``) is left in the visible text;
- every image loaded (``naturalWidth > 0``);
- the console holds no error (a resource that could not load, a script error, a TeX error — the book's MathJax
  configuration reports TeX errors on the console);
- every navigation link, and every other link into the book, points to a file that exists.

Without a browser the tests skip and say why; ``HANDEYE_REQUIRE_BROWSER=1`` (set by ``.ci/run``) makes that a
failure, so CI cannot pass by skipping.
"""

import os
import re
import shutil
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from handeye.output import book

REPO = Path(__file__).resolve().parents[2]
REQUIRE = os.environ.get("HANDEYE_REQUIRE_BROWSER", "") not in ("", "0")

# TeX a reader should never see: inline or display maths left as typed, environments, common commands.
RAW_TEX = re.compile(r"\$[^$\s][^$]*\$|\$\$|\\begin\{|\\end\{|\\frac\b|\\mathbf\b|\\left\b|\\[()\[\]]")

WAIT_FOR_MATHJAX = """
var done = arguments[arguments.length - 1];
if (!window.MathJax || !window.MathJax.Hub) { done({mathjax: false}); return; }
MathJax.Hub.Queue(function () {
  done({mathjax: true,
        scripts: document.querySelectorAll('script[type^="math/tex"]').length,
        typeset: MathJax.Hub.getAllJax().length,
        errors: document.querySelectorAll('.merror, [class*="MathJax_Error"], .noError').length});
});
"""

PAGE_FACTS = """
var images = Array.from(document.images).map(function (i) {
  return {src: i.getAttribute('src').slice(0, 60), complete: i.complete, width: i.naturalWidth}; });
var nav = Array.from(document.querySelectorAll('nav.book-nav a')).map(function (a) { return a.href; });
var links = Array.from(document.querySelectorAll('a[href]')).map(function (a) { return a.href; });
var next = document.querySelector('nav.book-nav a[rel="next"]');
return {images: images, nav: nav, links: links, next: next ? next.href : null};
"""

VISIBLE_TEXT_WITHOUT_CODE = """
document.querySelectorAll('pre, code, kbd, samp, textarea').forEach(function (e) { e.remove(); });
return document.body.innerText;
"""


def _browser(which=shutil.which, is_file=os.path.isfile) -> tuple[str | None, str | None, str | None]:
    """(chromium, chromedriver, the reason they cannot be used or None)."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return None, None, "selenium is not installed (pip install -e '.[dev]')"
    chromium = next((which(n) for n in ("chromium", "chromium-browser", "google-chrome") if which(n)), None)
    driver = which("chromedriver") or next((p for p in ("/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver")
                                            if is_file(p)), None)
    if chromium is None or driver is None:
        missing = " and ".join(n for n, p in (("chromium", chromium), ("chromedriver", driver)) if p is None)
        return chromium, driver, f"no {missing} on this machine (Debian: apt-get install chromium chromium-driver)"
    return chromium, driver, None


def _skip_or_fail(reason: str, *, require: bool) -> None:
    """Skip with `reason`, or fail with it when a browser is required (``HANDEYE_REQUIRE_BROWSER=1``, as in CI)."""
    if require:
        pytest.fail(f"HANDEYE_REQUIRE_BROWSER is set, but {reason}")
    pytest.skip(f"browser test skipped: {reason}; set HANDEYE_REQUIRE_BROWSER=1 to make this a failure")


def test_without_a_browser_the_tests_skip_with_the_reason_or_fail_when_required():
    _, _, reason = _browser(which=lambda name: None, is_file=lambda path: False)
    assert reason == "no chromium and chromedriver on this machine (Debian: apt-get install chromium chromium-driver)"
    assert _browser(which=lambda name: f"/x/{name}" if name == "chromium" else None, is_file=lambda p: False)[2].startswith(
        "no chromedriver on")
    with pytest.raises(pytest.skip.Exception, match="browser test skipped: no chromium"):
        _skip_or_fail(reason, require=False)
    with pytest.raises(pytest.fail.Exception, match="HANDEYE_REQUIRE_BROWSER is set, but no chromium"):
        _skip_or_fail(reason, require=True)


@pytest.fixture(scope="module")
def driver():
    chromium, chromedriver, reason = _browser()
    if reason is not None:
        _skip_or_fail(reason, require=REQUIRE)
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1280,1400",
                "--hide-scrollbars", "--force-device-scale-factor=1",
                "--proxy-server=127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND"):  # no network: as a reader offline
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=Service(chromedriver), options=options)
    d.set_page_load_timeout(120)
    d.set_script_timeout(120)
    yield d
    d.quit()


@pytest.fixture(scope="module")
def visits(driver, tmp_path_factory):
    """Every page of a freshly built book, opened once: its facts, console and visible text, and a screenshot."""
    out = tmp_path_factory.mktemp("browser") / "book"
    pages = book.build_book(out, source=REPO)
    shots = Path(os.environ.get("HANDEYE_SCREENSHOTS") or tmp_path_factory.mktemp("screenshots"))
    shots.mkdir(parents=True, exist_ok=True)
    print(f"\nscreenshots of the book's pages: {shots}")
    driver.get_log("browser")  # start with an empty console
    records = {}
    for page in pages:
        name = page.relative_to(out).as_posix()
        driver.get(page.as_uri())
        maths = driver.execute_async_script(WAIT_FOR_MATHJAX)
        facts = driver.execute_script(PAGE_FACTS)
        shot = shots / (name.replace("/", "__").removesuffix(".html") + ".png")
        driver.save_screenshot(str(shot))
        console = driver.get_log("browser")
        text = driver.execute_script(VISIBLE_TEXT_WITHOUT_CODE)
        records[name] = dict(maths=maths, console=console, text=text, shot=shot, **facts)
    return out, records


def _markdown_has_maths(page_html: str) -> bool:
    """Whether the page's rendered markdown, outside code, holds a ``$…$`` formula (as written in the HTML file)."""
    cells = re.findall(r'<div class="jp-RenderedHTMLCommon jp-RenderedMarkdown[^>]*>(.*?)</div>', page_html, flags=re.S)
    text = re.sub(r"<(pre|code)\b.*?</\1>", "", " ".join(cells), flags=re.S)
    return re.search(r"\$[^$\s][^$]*\$", text) is not None


def _path_of(url: str) -> Path | None:
    u = urlparse(url)
    return Path(unquote(u.path)) if u.scheme == "file" else None


@pytest.mark.slow
def test_every_page_was_opened_and_photographed(visits):
    out, records = visits
    assert len(records) == len(list(out.rglob("*.html"))) >= 3
    for name, r in records.items():
        assert r["shot"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


@pytest.mark.slow
def test_mathematics_is_typeset_and_no_raw_tex_is_visible(visits):
    out, records = visits
    for name, r in records.items():
        m = r["maths"]
        assert m["mathjax"], f"{name}: MathJax did not load"
        assert m["typeset"] == m["scripts"] and m["errors"] == 0, f"{name}: {m}"
        raw = RAW_TEX.findall(r["text"])
        assert raw == [], f"{name}: raw TeX in the visible text: {raw[:5]}"
    assert sum(r["maths"]["typeset"] for r in records.values()) > 0  # the notebooks do hold mathematics
    for name, r in records.items():  # a page whose markdown holds $…$ shows typeset maths
        if _markdown_has_maths((out / name).read_text(encoding="utf-8")):
            assert r["maths"]["typeset"] > 0, name


@pytest.mark.slow
def test_every_image_loaded(visits):
    _, records = visits
    for name, r in records.items():
        broken = [i for i in r["images"] if not (i["complete"] and i["width"] > 0)]
        assert broken == [], f"{name}: images not loaded: {broken}"
    assert len(records["figures.html"]["images"]) == len(list((REPO / "figures").glob("*.png")))


@pytest.mark.slow
def test_no_console_error(visits):
    _, records = visits
    errors = {name: [e["message"] for e in r["console"] if e["level"] == "SEVERE"] for name, r in records.items()}
    assert {name: msgs for name, msgs in errors.items() if msgs} == {}


@pytest.mark.slow
def test_navigation_and_links_into_the_book_resolve(visits):
    out, records = visits
    root = out.resolve()
    for name, r in records.items():
        assert len(r["nav"]) >= 2, f"{name}: no navigation bar"  # top and bottom, each with at least Contents
        for url in r["nav"] + r["links"]:
            path = _path_of(url.split("#")[0])
            if path is not None:
                assert path.resolve().is_file() and root in path.resolve().parents, f"{name}: {url} does not exist in the book"
    # "next" leads from the contents through the README, every chapter in file-name order and the figures
    chain, here = ["index.html"], "index.html"
    while records[here]["next"] is not None and len(chain) <= len(records):
        here = _path_of(records[here]["next"]).resolve().relative_to(root).as_posix()
        chain.append(here)
    chapters = sorted(n for n in records if "/" not in n and n not in ("index.html", "readme.html", "figures.html"))
    assert chain == ["index.html", "readme.html", *chapters, "figures.html"]
