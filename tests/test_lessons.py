"""The lessons (lessons/*.ipynb) run top to bottom, and are stored without outputs.

Each notebook is executed with nbclient in a fresh ``python3`` kernel, working in
``lessons/``. A cell that raises fails its notebook's test; every lesson ends in a check
cell that ``assert``s the library against the equations it restates, so a change in the
engine that breaks a lesson's physics fails here. ``GRANULAR_LESSON_FAST=1`` in the
environment makes the costlier cells use smaller scenes (the checks stay the same).
"""
import pathlib

import nbclient
import nbformat
import pytest

LESSONS = pathlib.Path(__file__).resolve().parent.parent / "lessons"
NOTEBOOKS = sorted(LESSONS.glob("*.ipynb"))
CELL_TIMEOUT = 300  # [s] per cell


def test_lessons_exist():
    assert len(NOTEBOOKS) >= 6, f"expected the six lessons in {LESSONS}, found {NOTEBOOKS}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_lesson_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    dirty = [k for k, cell in enumerate(nb.cells) if cell.cell_type == "code"
             and (cell.outputs or cell.execution_count is not None)]
    assert not dirty, f"{path.name}: cells {dirty} carry outputs; clear them before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_lesson_runs(path):
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                                     resources={"metadata": {"path": str(LESSONS)}})
    client.execute()   # raises CellExecutionError, naming the cell, if any cell fails
