"""The source study's equations are cited in one form, ``Eq. (k)``, and every one is cited
where it is explained, taught, tested and implemented (docs/STYLE: ``grep "Eq. (9)"`` finds
the theory page, the lesson, the test and the kernel).

* For every k in 1..14 the theory pages (``docs/concepts/*.md``), the lessons' cells
  (``lessons/*.ipynb``), the tests (``tests/*.py``, this file left out) and the package
  source (``granular/**/*.py``) each contain ``Eq. (k)``.
* No other form of citing the study is left: not ``Eq. 6``, ``Eqs. (4)-(9)``,
  ``Eq. (4)-(9)``, ``eq. 6``, ``equation (13)``, ``Eq.(6)``, nor a number outside 1..14. A
  range is written ``Eq. (4)–Eq. (9)``, so that the grep finds both ends. Another work's
  equations are cited with its name in the possessive right before them ("Chung & Ooi's
  eq. 3"); this file leaves those alone. This file itself is not scanned (its patterns
  would match themselves).

Where the files are being restructured elsewhere and do not cite ``Eq. (k)`` yet (see
``RESTRUCTURING``, ``KERNEL_MISSING``) the checks are ``xfail(strict=False)``: they report
what is left, and pass (XPASS) once those files cite ``Eq. (k)``; then drop the mark.
"""
import fnmatch
import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
EQUATIONS = range(1, 15)   # Eqs. (1)-(14) of the source study

#: files exempt from the form check (none now; see the
#: report of test_no_other_citation_form)
RESTRUCTURING = []
#: k whose citation ``Eq. (k)`` the compiled kernels do not have yet.
KERNEL_MISSING = set()


def _chunks(path):
    """(where, text) of what cites: each cell's source of a notebook, else the file."""
    if path.suffix == ".ipynb":
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        return [(f"cell {n}, ", "".join(cell["source"])) for n, cell in enumerate(cells)]
    return [("", path.read_text(encoding="utf-8"))]


def _text(path):
    return "\n".join(text for _, text in _chunks(path))


def _files(*patterns):
    found = {p for pattern in patterns for p in ROOT.glob(pattern) if p.is_file()}
    return sorted(p for p in found if p != pathlib.Path(__file__).resolve()
                  and "__pycache__" not in p.parts)


CORPORA = {
    "theory": ["docs/concepts/*.md"],
    "lessons": ["lessons/*.ipynb"],
    "tests": ["tests/*.py"],
    "package": ["granular/**/*.py"],
}
#: every file that may cite the study
SCANNED = ["README.md", "docs/**/*.md", "docs/**/*.py", "lessons/*.ipynb", "benchmarks/*.py",
           "granular/**/*.py", "tests/*.py"]


def cites(k):
    """``Eq. (k)``, not the start of ``Eq. (k0)``."""
    return re.compile(rf"\bEq\. \({k}\)")


#: anything that cites an equation by number: Eq/Eqs/Eqn/eq/equation(s), then a number
CITATION = re.compile(r"\b(?:[Ee]q(?:n?s?)|[Ee]quations?)\b\.?\s*[(\[]?\s*\d")
#: the one form: ``Eq. (k)``, k in 1..14, not followed by a bare range end ``–(9)`` / ``-9``
CANONICAL = re.compile(r"Eq\. \((?:[1-9]|1[0-4])\)(?!\s*[-–—]\s*\(?\d)")
#: another work's equations, its name in the possessive right before: "Chung & Ooi's eq. 3"
OTHER_WORK = re.compile(r"(\w+)['’]s\s+$")


def other_forms(text):
    """(line, citation) for every citation of the study that is not ``Eq. (k)``."""
    bad = []
    for m in CITATION.finditer(text):
        if CANONICAL.match(text, m.start()):
            continue
        before = text[max(0, m.start() - 60):m.start()]
        owner = OTHER_WORK.search(before)
        if owner and owner.group(1).lower() not in {"study", "paper"}:
            continue
        line = text.count("\n", 0, m.start()) + 1
        bad.append((line, text[m.start():m.start() + 24].split("\n")[0]))
    return bad


def _restructuring(path):
    rel = path.relative_to(ROOT).as_posix()
    return any(fnmatch.fnmatch(rel, pattern) for pattern in RESTRUCTURING)


# ------------------------------------------------------------------ the checker itself
@pytest.mark.parametrize("text", ["Eq. (6)", "Eq. (4)–Eq. (9)", "Eq. (6)'s V^s", "Eq. (14).",
                                  "Chung & Ooi's eq. 3", "shear_by_eq6(sim)", "u_eq = 1",
                                  "Eq. (1), Eq. (2), Eq. (3)"])
def test_checker_accepts(text):
    assert other_forms(text) == []


@pytest.mark.parametrize("text", ["Eq. 6", "Eqs. 4-9", "Eqs. (4)-(9)", "Eq. (4)–(9)",
                                  "Eqs. (11) and (14)", "(Eq. 10; lesson 4)", "eq. 6",
                                  "equation (1.13)", "Eq.(6)", "Eq. (15)", "Eqs.\n11-14",
                                  "Eq. (4)-9", "the study's Eq. 5", "Eqn. 3"])
def test_checker_refuses(text):
    assert other_forms(text), text


def test_cites_is_not_fooled_by_longer_numbers():
    assert cites(1).search("Eq. (1)") and not cites(1).search("Eq. (11)")


# ------------------------------------------------------------------ the repository
@pytest.mark.parametrize("corpus", ["theory", "lessons", "tests"])
@pytest.mark.parametrize("k", EQUATIONS)
def test_equation_is_cited(corpus, k):
    files = _files(*CORPORA[corpus])
    assert files, f"no files for {CORPORA[corpus]}"
    hits = [p for p in files if cites(k).search(_text(p))]
    assert hits, f"no {corpus} file ({', '.join(CORPORA[corpus])}) cites Eq. ({k})"


@pytest.mark.parametrize("k", [
    pytest.param(k, marks=pytest.mark.xfail(strict=False,
                                            reason="kernel files are being restructured"))
    if k in KERNEL_MISSING else k for k in EQUATIONS])
def test_equation_is_cited_in_the_package(k):
    hits = [p for p in _files(*CORPORA["package"]) if cites(k).search(_text(p))]
    assert hits, f"no file of granular/ cites Eq. ({k})"


def _scanned():
    marks = pytest.mark.xfail(strict=False, reason="file is being restructured elsewhere")
    return [pytest.param(p, id=p.relative_to(ROOT).as_posix(),
                         marks=[marks] if _restructuring(p) else [])
            for p in _files(*SCANNED)]


@pytest.mark.parametrize("path", _scanned())
def test_no_other_citation_form(path):
    bad = [f"{where}line {n}: {s!r}" for where, text in _chunks(path)
           for n, s in other_forms(text)]
    assert not bad, (f"{path.relative_to(ROOT)} cites the source study other than as "
                     "Eq. (k): " + "; ".join(bad))
