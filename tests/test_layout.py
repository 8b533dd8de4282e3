"""The engine stays open: short functions, kernels that take records, a thin Simulation.

Read from the source (ast), so a function that grows past the limits fails here with its
name, before it becomes the next crowded place.
"""
import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1] / "granular"
COMPILED = {"njit", "pjit", "inline", "inline_any_law", "pjit_uncached"}
#: Factories that compile kernels for a dimension and feature set: their length is the
#: kernels they hold.
KERNEL_FACTORIES = {"ball_ball_kernel", "ball_facet_kernel", "motion_kernels", "clump_kernels",
                    "bond_kernels"}


def _functions():
    for path in sorted(ROOT.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                names = {n.id for d in node.decorator_list for n in ast.walk(d)
                         if isinstance(n, ast.Name)}
                yield path.relative_to(ROOT.parent), node, bool(names & COMPILED)


def test_no_function_outside_the_kernels_is_longer_than_60_lines():
    long = [f"{path}:{node.lineno} {node.name} ({node.end_lineno - node.lineno + 1} lines)"
            for path, node, compiled in _functions()
            if not compiled and node.name not in KERNEL_FACTORIES
            and node.end_lineno - node.lineno + 1 > 60]
    assert not long, "split these: " + "; ".join(long)


def test_no_compiled_function_takes_more_than_10_arguments():
    wide = [f"{path}:{node.lineno} {node.name} ({len(node.args.args)} arguments)"
            for path, node, compiled in _functions()
            if compiled and len(node.args.args) > 10]
    assert not wide, "pass records (tuples) instead: " + "; ".join(wide)


def _simulation():
    tree = ast.parse((ROOT / "cycle.py").read_text(encoding="utf-8"))
    return next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Simulation")


def test_simulation_is_a_thin_owner_and_its_cycle_one_screen():
    sim = _simulation()
    assert sim.end_lineno - sim.lineno + 1 <= 250
    cycle = next(n for n in sim.body if isinstance(n, ast.FunctionDef) and n.name == "cycle")
    assert cycle.end_lineno - cycle.lineno + 1 <= 15


@pytest.mark.parametrize("stage", ["half_kick_and_drift", "advance_time", "update_neighbours",
                                   "contact_forces", "complete_velocities", "check_overlap",
                                   "deactivate_resting"])
def test_the_cycle_calls_its_named_stages_in_the_order_of_fig_1(stage):
    cycle = next(n for n in _simulation().body
                 if isinstance(n, ast.FunctionDef) and n.name == "cycle")
    calls = [n.func.attr for n in ast.walk(cycle)
             if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)]
    order = ["half_kick_and_drift", "advance_time", "update_neighbours", "contact_forces",
             "complete_velocities", "check_overlap", "deactivate_resting"]    # the last opt-in
    assert calls == order and stage in calls
