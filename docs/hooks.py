"""Build helpers for the documentation site (mkdocs ``hooks:`` and a griffe extension).

* The lessons stay in ``lessons/`` (where the notebook tests run them): ``on_files`` adds
  each ``lessons/*.ipynb`` to the site as ``lessons/<name>.ipynb``, a file whose source is
  the real notebook, before mkdocs-jupyter (priority 0) turns notebooks into pages. No
  copy, no symlink: the notebooks are read and executed where they are. ``on_config``
  puts every lesson in the nav (a new notebook needs no edit here), and
  ``on_page_markdown`` writes the list of lessons into ``lessons/index.md``.
* Lessons executed once: with ``GRANULAR_LESSONS_EXECUTED=DIR`` in the environment (the
  test suite sets it, ``tests/conftest.py``) the pages are rendered from the executed
  copies ``DIR/lessons/*.ipynb`` that the lesson tests of the same session produced, and
  mkdocs-jupyter does not execute them again. Each copy must have the cells of the
  notebook in ``lessons/`` (else the build fails: no stale outputs), and the download link
  still gets the notebook as stored. Without the variable mkdocs-jupyter executes them.
* Offline: nbconvert's widget loader fetches its renderer from a CDN and an interactive
  widget can only draw itself with a live kernel, so ``on_page_content`` removes the
  loader and puts a visible note where each widget would be (the static figure printed
  by the cell before it stays). ``on_post_page`` refuses any page that still loads a
  script, a style sheet or a font from the network.
* ``SphinxRoles`` (griffe extension, see ``mkdocs.yml``): the package's NumPy-style
  docstrings use Sphinx roles (``:class:`~granular.scene.Scene```) and ``::`` literal
  blocks. Roles become code spans (linked when the target is fully qualified, since every
  ``granular.*`` target named in a docstring is on an API page); ``::`` becomes ``:``.
"""
import json
import os
import pathlib
import re
import shutil

try:  # the hook module is imported by mkdocs, the extension class by griffe
    import griffe
except ImportError:  # pragma: no cover
    griffe = None
from mkdocs.exceptions import PluginError
from mkdocs.plugins import event_priority
from mkdocs.structure.files import File

ROOT = pathlib.Path(__file__).resolve().parent.parent
LESSONS = ROOT / "lessons"
EXECUTED = "GRANULAR_LESSONS_EXECUTED"   # DIR holding DIR/lessons/*.ipynb, already executed


def executed_lessons():
    """The folder holding ``lessons/*.ipynb`` already executed, or None (build runs them)."""
    folder = os.environ.get(EXECUTED)
    return pathlib.Path(folder).resolve() if folder else None


def _check_executed_copy(stored, executed):
    """The executed copy has exactly the stored notebook's cells: its outputs are current."""
    if not executed.is_file():
        raise PluginError(f"{EXECUTED}: {executed} is missing (run the lesson first)")
    cells = [json.loads(p.read_text(encoding="utf-8"))["cells"] for p in (stored, executed)]
    sources = [[(c["cell_type"], "".join(c["source"])) for c in cs] for cs in cells]
    if sources[0] != sources[1]:
        raise PluginError(f"{EXECUTED}: {executed} is not an execution of {stored} as it "
                          "is now (its cells differ): its outputs would be stale")

# ------------------------------------------------------------------ lessons as pages
LESSONS_TABLE = "<!-- lessons-list -->"


def lesson_title(path):
    """("3", "The shear force", full subtitle) from the notebook's first heading,
    "# Lesson 3 — The shear force: an incremental spring with a Coulomb limit"."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    for cell in nb["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        for line in "".join(cell["source"]).splitlines():
            m = re.match(r"#\s+Lesson\s+(\d+)\s*[—–-]+\s*(.+)", line)
            if m:
                full = m.group(2).strip()
                return m.group(1), full.split(":")[0].strip(), full
    raise PluginError(f"{path}: no '# Lesson N — Title' heading in the first markdown cells")


def on_config(config):
    # The lessons' figures are inline images: a kernel that inherits MPLBACKEND=Agg (as CI
    # sets for the tests) would draw them nowhere. The kernels start from this process.
    os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
    if executed_lessons() is not None:
        config.plugins["mkdocs-jupyter"].config["execute"] = False   # they ran already
    nav = config.nav or []
    section = next((item for item in nav if isinstance(item, dict) and "Lessons" in item), None)
    if section is None:
        raise PluginError("mkdocs.yml: the nav needs a 'Lessons' section (lessons/index.md)")
    entries = section["Lessons"]
    listed = {v for e in entries for v in (e.values() if isinstance(e, dict) else [e])}
    for path in sorted(LESSONS.glob("*.ipynb")):
        uri = f"lessons/{path.name}"
        if uri not in listed:
            number, short, _ = lesson_title(path)
            entries.append({f"{number}. {short}": uri})
    return config


def on_page_markdown(markdown, page, config, files):
    if page.file.src_uri != "lessons/index.md" or LESSONS_TABLE not in markdown:
        return markdown
    rows = []
    for path in sorted(LESSONS.glob("*.ipynb")):
        number, _, full = lesson_title(path)
        rows.append(f"{number}. [{full}]({path.name})")
    return markdown.replace(LESSONS_TABLE, "\n".join(rows))


@event_priority(50)  # before mkdocs-jupyter wraps notebooks (default priority 0)
def on_files(files, config):
    executed = executed_lessons()
    for path in sorted(LESSONS.glob("*.ipynb")):
        uri = f"lessons/{path.name}"
        if executed is not None:
            _check_executed_copy(path, executed / uri)
        if files.get_file_from_path(uri) is None:
            # src_dir = the repository root, so that src_uri "lessons/x.ipynb" resolves to
            # the real notebook (File.generated would hide the path from mkdocs-jupyter),
            # or the folder of the executed copies.
            src = ROOT if executed is None else executed
            files.append(File(uri, src_dir=str(src), dest_dir=config.site_dir,
                              use_directory_urls=config.use_directory_urls))
    return files


@event_priority(-50)  # after mkdocs-jupyter copied each page's source beside it
def on_post_build(config):
    if executed_lessons() is None:
        return
    for path in sorted(LESSONS.glob("*.ipynb")):   # the download is the notebook as stored
        target = pathlib.Path(config.site_dir) / "lessons" / path.name
        if target.is_file():
            shutil.copyfile(path, target)


# ------------------------------------------------------------------ widgets offline
_WIDGET_LOADER = re.compile(
    r"<script>\s*\(function\(\) \{\s*function addWidgetsRenderer\(\).*?</script>", re.S)
_WIDGET_VIEW = re.compile(
    r'<script type="application/vnd\.jupyter\.widget-view\+json">.*?</script>', re.S)
_WIDGET_STATE = re.compile(
    r'<script type="application/vnd\.jupyter\.widget-state\+json">.*?</script>', re.S)
WIDGET_NOTE = (
    '<div class="admonition note widget-offline"><p class="admonition-title">Interactive '
    "widget</p><p>Here the notebook shows ipywidgets controls, which need a live Jupyter "
    "kernel; the static figure above shows what they explore. Open the notebook from "
    "<code>lessons/</code> in JupyterLab to use them.</p></div>")
_MATHJAX = re.compile(r'<!-- Load mathjax -->\s*<script src="[^"]*"> </script>\s*'
                      r"<!-- MathJax configuration -->.*?<!-- End of mathjax configuration -->",
                      re.S)
_MERMAID = re.compile(r'<script type="module">\s*document\.addEventListener\('
                      r'"DOMContentLoaded", async \(\) => \{\s*const diagrams = '
                      r'document\.querySelectorAll\("\.jp-Mermaid.*?</script>', re.S)


DOWNLOAD = ('<p class="lesson-download"><a href="{name}" download>Download the notebook '
            "<code>{name}</code></a> (stored without outputs; run it in JupyterLab)</p>")


def on_page_content(html, page, config, files):
    if not page.file.src_uri.endswith(".ipynb"):
        return html
    html = DOWNLOAD.format(name=pathlib.PurePosixPath(page.file.src_uri).name) + html
    html = _WIDGET_LOADER.sub("", html)
    html = _WIDGET_VIEW.sub(WIDGET_NOTE, html)
    html = _WIDGET_STATE.sub("", html)
    html = _MERMAID.sub("", html)   # loads mermaid from a CDN (the lessons have no diagrams)
    return _MATHJAX.sub("", html)   # KaTeX (docs/assets/katex-init.js) typesets instead


_REMOTE = re.compile(r"""<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)=["']?"""
                     r"""(?:https?:)?//""", re.I)
_REMOTE_CSS = re.compile(r"""@import\s+url\(["']?(?:https?:)?//|url\(["']?https?://""", re.I)
_REMOTE_CODE = re.compile(r"""["'`]https?://[^"'`\s]+\.(?:m?js|css|woff2?|ttf)\b""", re.I)


def on_post_page(output, page, config):
    for pattern in (_REMOTE, _REMOTE_CSS, _REMOTE_CODE):
        m = pattern.search(output)
        if m:
            start = max(m.start() - 80, 0)
            raise PluginError(f"{page.file.src_uri}: the page loads a resource from the "
                              f"network, which the offline site must not: "
                              f"...{output[start:m.end() + 120]}...")
    return output


# ------------------------------------------------------------------ docstrings (griffe)
_ROLE = re.compile(r":(?:class|meth|func|mod|data|attr|exc|obj):`(~?)([\w.]+)`")


def _role_to_markdown(m):
    short, target = m.group(1), m.group(2)
    label = target.rsplit(".", 1)[-1] if short else target
    if target.startswith("granular."):
        return f"[`{label}`][{target}]"
    return f"`{label}`"


def rewrite_docstring(text):
    """Sphinx roles -> Markdown code (and links); a paragraph's ``::`` -> ``:``."""
    text = _ROLE.sub(_role_to_markdown, text)
    return re.sub(r"(\S)::(\s*\n)", r"\1:\2", text)


if griffe is not None:
    class SphinxRoles(griffe.Extension):
        """Rewrite every docstring of the loaded package with :func:`rewrite_docstring`."""

        def on_instance(self, *, obj, **kwargs):
            if obj.docstring is not None:
                obj.docstring.value = rewrite_docstring(obj.docstring.value)
