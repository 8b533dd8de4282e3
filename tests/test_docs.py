"""The documentation site: builds with ``mkdocs build --strict`` and renders offline.

The site is built once per test session. It does not execute the lessons itself: it
renders the copies that the lesson tests of the same session executed (the
``lesson_runs`` fixture of ``tests/conftest.py``, ``GRANULAR_LESSON_FAST=1``: the smaller
scenes the lessons offer, the same pages and checks), so each lesson runs once and the
pages show that run's outputs. Static checks read the built HTML: nothing is loaded from the network, every
lesson shows its figures, every interactive widget has a static figure beside it. Where
Chromium is installed (CI installs it, see ``.ci/run``) a headless browser opens the home
page, a lesson and the API page from ``file://`` and the test asserts on the DOM it ends
with: KaTeX has typeset the math, the figures are images that exist, the docstrings are
there; and the screenshots are not blank. Set ``GRANULAR_DOCS_SCREENSHOTS=DIR`` to keep
the screenshots for a look.
"""
import os
import pathlib
import re
import shutil
import subprocess
import warnings
import sys
import urllib.parse

import pytest

#: slow: the whole site, and every lesson unless test_lessons ran them; one xdist worker
#: runs the lessons and the site, so the site renders the lessons that worker executed
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("lessons")]

ROOT = pathlib.Path(__file__).resolve().parent.parent
CHROMIUM = "/usr/bin/chromium"
BUILD_TIMEOUT = 300    # [s]; about 20 s on two cores, the lessons already executed
BROWSER_TIMEOUT = 60   # [s] per page

#: (page, what it must show) for the browser checks.
BROWSER_PAGES = {
    "home": "index.html",
    "lesson": "lessons/02_normal_force.html",
    "api": "api/simulation.html",
}


@pytest.fixture(scope="module")
def site(tmp_path_factory, lesson_runs):
    failed = []
    for path in sorted((ROOT / "lessons").glob("*.ipynb")):
        try:
            lesson_runs.run(path)          # at once, if test_lessons.py has run it already
        except Exception:
            failed.append(path.name)
    if failed:
        pytest.fail(f"the lessons {failed} fail (see tests/test_lessons.py): the site, "
                    "which shows their outputs, is not built")
    out = tmp_path_factory.mktemp("site")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1", GRANULAR_LESSON_FAST="1",
               MPLBACKEND="Agg", GRANULAR_LESSONS_EXECUTED=str(lesson_runs.dir))
    cmd = [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(out)]
    try:
        proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True,
                              timeout=BUILD_TIMEOUT)
    except subprocess.TimeoutExpired:
        # Seen once in a CI run: a notebook kernel that never answered (the same build
        # takes about a minute). A second hang fails the test.
        warnings.warn("mkdocs build timed out once; building again")
        proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True,
                              timeout=BUILD_TIMEOUT)
    if proc.returncode != 0:
        pytest.fail(f"mkdocs build --strict failed ({proc.returncode}):\n"
                    f"{proc.stdout[-3000:]}\n{proc.stderr[-6000:]}")
    return out


def lesson_pages(site):
    return sorted((site / "lessons").glob("[0-9]*.html"))


def test_site_builds_with_every_page(site):
    for page in ("index.html", "getting-started.html", "concepts/cycle.html",
                 "concepts/contact-model.html", "concepts/dimensions.html",
                 "concepts/units.html", "concepts/timestep.html", "concepts/damping.html",
                 "concepts/energy.html", "lessons/index.html", "api/index.html",
                 "api/simulation.html", "results.html", "performance.html", "cite.html",
                 "assets/katex/katex.min.js", "assets/katex/fonts/KaTeX_Main-Regular.woff2"):
        assert (site / page).is_file(), f"{page} missing from the built site"
    notebooks = sorted(p.stem for p in (ROOT / "lessons").glob("*.ipynb"))
    assert [p.stem for p in lesson_pages(site)] == notebooks, "every lesson becomes a page"
    index = (site / "lessons" / "index.html").read_text(encoding="utf-8")
    for name in notebooks:
        assert f'href="{name}.html"' in index, f"lessons/index.md does not list {name}"


_REMOTE = re.compile(r"""<(?:script|link|img|iframe|source)\b[^>]*\b(?:src|href)=["']?"""
                     r"""(?:https?:)?//|["'`(]https?://[^"'`)\s]+\.(?:m?js|css|woff2?|ttf)\b""",
                     re.I)


def test_nothing_is_loaded_from_the_network(site):
    """Pages and our own assets. (The theme's bundle can fetch mermaid from a CDN, but only
    for a mermaid diagram, and the site has none.)"""
    ours = [*site.rglob("*.html"), *(site / "assets" / "katex").rglob("*.*"),
            site / "assets" / "katex-init.js", site / "assets" / "extra.css"]
    for path in ours:
        if path.suffix in (".html", ".css", ".js"):
            text = path.read_text(encoding="utf-8", errors="replace")
            m = _REMOTE.search(text)
            assert m is None, (f"{path.relative_to(site)} loads "
                               f"{text[m.start():m.end() + 80]!r} from the network")


def _cells(html):
    """The lesson page's notebook cells, in order, as HTML strings. (mkdocs-jupyter wraps
    each code cell's div in another one of the same class: empty pieces join the next.)"""
    cells, pending = [], ""
    for piece in re.split(r'<div class="jp-Cell ', html)[1:]:
        pending += piece
        if len(re.sub(r"<[^>]*>|\s", "", piece.split(">", 1)[-1])) > 0:
            cells.append(pending)
            pending = ""
    return cells + ([pending] if pending else [])


def test_lessons_show_their_outputs_and_widgets_have_a_static_figure(site):
    for page in lesson_pages(site):
        html = page.read_text(encoding="utf-8")
        assert 'src="data:image/png;base64,' in html, f"{page.name}: no figure rendered"
        assert "jp-OutputArea-output" in html, f"{page.name}: no outputs"
        assert "Traceback" not in html, f"{page.name}: an error was rendered"
        assert "application/vnd.jupyter.widget" not in html, f"{page.name}: widget left"
        cells = _cells(html)
        for k, cell in enumerate(cells):
            if "widget-offline" not in cell:
                continue
            code_before = [c for c in cells[:k] if "jp-CodeCell" in c[:400]]
            beside = cell[:cell.index("widget-offline")]
            if "<img" not in beside:
                beside = code_before[-1] if code_before else ""
            assert "<img" in beside, (f"{page.name}: an ipywidgets cell (cell {k}) has no "
                                      "static figure in it or in the code cell before it")


def test_api_reference_renders_docstrings(site):
    html = (site / "api" / "simulation.html").read_text(encoding="utf-8")
    assert "Advances a" in html and "contact model in time" in html
    assert "The contact law" in html
    assert ":class:" not in html and ":meth:" not in html, "Sphinx roles left in docstrings"
    contact = (site / "api" / "contact.html").read_text(encoding="utf-8")
    assert "deformability rule" in contact


# ------------------------------------------------------------------ in a browser
def _chromium(args, profile):
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--no-first-run", "--hide-scrollbars", "--virtual-time-budget=10000",
           f"--user-data-dir={profile}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=BROWSER_TIMEOUT)


def _strip(html, *tags):
    for tag in tags:
        html = re.sub(rf"<{tag}\b.*?</{tag}>", "", html, flags=re.S | re.I)
    return html


@pytest.mark.parametrize("kind", BROWSER_PAGES)
def test_page_in_a_browser(site, kind, tmp_path):
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"{CHROMIUM} is not installed (CI installs it: apt-get install chromium)")
    page = site / BROWSER_PAGES[kind]
    url = page.as_uri()
    proc = _chromium(["--dump-dom", url], tmp_path / "profile")
    dom = proc.stdout
    assert proc.returncode == 0 and "</html>" in dom, f"chromium failed: {proc.stderr[-2000:]}"

    # Math typeset by the bundled KaTeX: every formula became KaTeX, none failed.
    n_katex = dom.count('class="katex"')
    assert "katex-error" not in dom, "KaTeX could not parse a formula"
    if kind == "api":
        assert "contact model in time" in dom and "safety" in dom, "Simulation's docstring"
        assert 'id="granular.Simulation.run"' in dom
    else:
        assert n_katex >= (3 if kind == "home" else 10), f"only {n_katex} formulas typeset"
        n_arith = dom.count('class="arithmatex"')
        assert dom.count('class="katex-display"') + n_katex >= n_arith
        text = _strip(dom, "annotation", "script", "style", "pre", "code", "textarea")
        text = re.sub(r'<div class="clipboard-copy-txt".*?</div>', "", text, flags=re.S)
        for raw in ("$$", "\\(", "\\[", "$U^n", "$k_n"):
            assert raw not in text, f"raw TeX {raw!r} left on the page: not typeset"

    if kind == "lesson":
        srcs = re.findall(r'<img\b[^>]*\bsrc="([^"]+)"', dom)
        figures = [s for s in srcs if s.startswith("data:image/")]
        assert len(figures) >= 2, f"the lesson shows {len(figures)} figures"
        for src in srcs:
            if not src.startswith("data:"):
                target = (page.parent / urllib.parse.unquote(src.split("#")[0])).resolve()
                assert target.is_file(), f"image {src} does not exist"

    shot = tmp_path / f"{kind}.png"
    proc = _chromium([f"--screenshot={shot}", "--window-size=1280,2000", url],
                     tmp_path / "profile")
    assert shot.is_file(), f"no screenshot: {proc.stderr[-2000:]}"
    size = shot.stat().st_size
    assert size > 40_000, f"screenshot of {kind} is {size} bytes: a blank page?"
    keep = os.environ.get("GRANULAR_DOCS_SCREENSHOTS")
    if keep:
        pathlib.Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, pathlib.Path(keep) / shot.name)
