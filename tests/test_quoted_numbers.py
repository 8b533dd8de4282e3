"""Numbers quoted in prose stay true: each result figure a lesson or a docs page quotes
carries its source, and this test reads the source and compares.

A quoted figure is written ``349 mm<!-- docs/results/case2_2d_s1.json: height_mm -->``: the
number (and unit), then an HTML comment (invisible on the page) naming a result file of
the repository and the key in it. The figure must equal the value rounded to the decimals
quoted.
"""
import json
import pathlib
import re

import nbformat
import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
QUOTE = re.compile(r"(-?\d[\d,]*(?:\.\d+)?)\s*(?:mm|°|deg|s|%|m)?\s*"
                   r"<!--\s*([\w./-]+\.json):\s*(\w+)\s*-->")
LESSONS = sorted((ROOT / "lessons").glob("*.ipynb"))
PAGES = sorted((ROOT / "docs").rglob("*.md"))


def _prose(path):
    if path.suffix == ".ipynb":
        nb = nbformat.read(path, as_version=4)
        return "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    return path.read_text(encoding="utf-8")


def quotes(text):
    """``(figure as written, file, key)`` of every quoted figure in ``text``."""
    return QUOTE.findall(text)


def test_a_quote_is_found_and_a_wrong_one_is_caught():
    text = "H = 349 mm<!-- docs/results/case2_2d_s1.json: height_mm --> and 18.9°<!-- x.json: a -->"
    assert quotes(text) == [("349", "docs/results/case2_2d_s1.json", "height_mm"),
                            ("18.9", "x.json", "a")]
    assert not _agrees("334", 348.93) and _agrees("349", 348.93) and _agrees("18.9", 18.878)


def _agrees(written, value):
    decimals = len(written.split(".")[1]) if "." in written else 0
    return float(written.replace(",", "")) == round(float(value), decimals)


@pytest.mark.parametrize("path", LESSONS + PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_quoted_figures_equal_their_source(path):
    wrong = []
    for written, source, key in quotes(_prose(path)):
        data = json.loads((ROOT / source).read_text())
        if not _agrees(written, data[key]):
            wrong.append(f"{written} for {source}: {key} = {data[key]}")
    assert not wrong, f"{path.name}: " + "; ".join(wrong)


def test_the_lessons_quote_their_results_with_sources():
    """The lessons that quote docs/results do it through sources (at least one each)."""
    for stem in ("07_column_collapse", "08_double_baffle"):
        assert quotes(_prose(ROOT / "lessons" / f"{stem}.ipynb")), stem
