"""Shared by tests/test_lessons.py and tests/test_docs.py: every lesson runs once a session.

``lesson_runs.run(path)`` executes a notebook of ``lessons/`` top to bottom in a fresh
``python3`` kernel (nbclient, working in ``lessons/``) the first time it is asked, and
keeps the executed copy, outputs and figures included, under ``lesson_runs.dir/lessons/``.
``test_lessons.py`` asks for each lesson (one test each, so a broken lesson fails its own
test, named, and ``--durations`` times each lesson); the documentation build in
``test_docs.py`` asks for all of them and renders those executed copies instead of running
the notebooks again (``GRANULAR_LESSONS_EXECUTED``, see ``docs/hooks.py``). So the site
shows the outputs of this very run of this very engine, and CI pays for each lesson once.

The kernel runs with ``GRANULAR_LESSON_FAST=1`` (the smaller scenes the lessons offer, the
same checks) unless the environment sets it, and draws its figures inline (the site shows
them), whatever ``MPLBACKEND`` the tests run with.
"""
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
LESSONS = ROOT / "lessons"
NOTEBOOKS = sorted(LESSONS.glob("*.ipynb"))
CELL_TIMEOUT = 300  # [s] per cell


class LessonRuns:
    """Each lesson executed at most once; the executed copies in ``self.dir / "lessons"``."""

    def __init__(self, folder):
        self.dir = pathlib.Path(folder)
        (self.dir / "lessons").mkdir(parents=True, exist_ok=True)
        self._errors = {}   # notebook name -> the exception its run raised, or None

    def run(self, path):
        """Execute ``path`` unless done already; raise what its run raised (a
        ``CellExecutionError`` names the cell), every time it is asked."""
        import nbclient
        import nbformat

        path = pathlib.Path(path)
        if path.name not in self._errors:
            nb = nbformat.read(path, as_version=4)
            client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                                             resources={"metadata": {"path": str(LESSONS)}})
            env = dict(os.environ, MPLBACKEND="module://matplotlib_inline.backend_inline")
            env.setdefault("GRANULAR_LESSON_FAST", "1")
            try:
                client.execute(env=env)
                self._errors[path.name] = None
            except Exception as exc:   # kept, and raised to every test that asks
                self._errors[path.name] = exc
            nbformat.write(nb, self.dir / "lessons" / path.name)
        if self._errors[path.name] is not None:
            raise self._errors[path.name]
        return self.dir / "lessons" / path.name


@pytest.fixture(scope="session")
def lesson_runs(tmp_path_factory):
    return LessonRuns(tmp_path_factory.mktemp("lessons-executed"))


def pytest_collection_modifyitems(session, config, items):
    """The docs tests last: the lessons are then executed (and timed) by their own tests in
    test_lessons.py, and the site build only renders them."""
    docs = [item for item in items if item.path.name == "test_docs.py"]
    if docs:
        items[:] = [item for item in items if item.path.name != "test_docs.py"] + docs
