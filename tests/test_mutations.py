"""The mutation suite: planted bugs that a lesson check and a unit test must each catch.

Each mutation is one edit of the library, applied to a copy of the repository in a
temporary folder (the real one is never touched). In that copy the mutation's unit tests
run (``pytest -x``: the first failure is enough) and its lessons run as they do in
``test_lessons.py`` (fast mode, top to bottom). A mutation is caught when at least one
of its tests fails and at least one of its lessons stops on a failed ``assert``. The
report lists, for every mutation, the test and the lesson cell that caught it.

A mutant's kernels run as plain Python (``NUMBA_DISABLE_JIT=1``, the same source, the
same checks): compiling a fresh copy of every kernel for each mutant cost a minute or
two of CPU each, running the small scenes of these tests and lessons uncompiled costs
seconds. A mutation whose lesson is too large for that (``compiled=True``) is compiled.

``GRANULAR_MUTATIONS=name,name`` runs only those (while writing a new one);
``GRANULAR_MUTATION_REPORT=path`` also writes the report there.
"""
import concurrent.futures
import dataclasses
import os
import pathlib
import re
import shutil
import subprocess
import sys
import textwrap

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
COPIED = ("granular", "tests", "lessons", "pyproject.toml")
#: Seconds each mutant may take for its tests and for its lessons.
TIMEOUT = 900


@dataclasses.dataclass(frozen=True)
class Mutation:
    name: str
    path: str          # in granular/
    old: object        # the exact text replaced (once), or a tuple of such texts
    new: object        # its replacement (a tuple for a tuple)
    tests: tuple       # pytest node ids expected to catch it
    lessons: tuple     # lesson stems expected to catch it
    compiled: bool = False   # run the mutant's kernels compiled (see the module's doc)

    def edits(self):
        if isinstance(self.old, str):
            return ((self.old, self.new),)
        return tuple(zip(self.old, self.new))


#: The reference test that catches most planted bugs in the per-contact sequence.
REFERENCE_2D = "tests/test_reference.py::test_friction_and_rotation[2d]"

MUTATIONS = (
    Mutation("contact point at the midpoint of the centres", "contact/forces.py",
             "arm_i = radius[i] - 0.5 * delta", "arm_i = 0.5 * dist",
             (REFERENCE_2D,), ("04_forces_and_moments",)),
    Mutation("overlap 2 min(R) - d instead of Eq. (2)", "contact/forces.py",
             "delta = reach - dist                         # Eq. (2)",
             "delta = 2.0 * min(radius[i], radius[j]) - dist",
             ("tests/test_reference.py::test_frictionless_without_rotation[2d]",),
             ("01_contact_geometry",)),
    Mutation("no turn of the stored shear force into the contact plane",
             "contact/tangential.py",
             "    if b2 > 0.0 and b2 != old2:\n        return V.scale(b, math.sqrt(old2 / b2))\n"
             "    return b",
             "    return a",
             (REFERENCE_2D,), ("03_shear_force",)),
    Mutation("rolling resistance off in the kernels", "contact/linear.py",
             "    m_roll = V.ZERO\n    if rolling:", "    m_roll = V.ZERO\n    if False:",
             ("tests/test_rolling.py::test_rolling_ball_decelerates_at_mu_r_g_over_one_plus_beta[2d]",),
             ("07_column_collapse",), compiled=True),
    Mutation("beta of a sphere for a disc", "_vec.py",
             "return 0.5 if dim == 2 else 0.4", "return 0.4",
             ("tests/test_physics.py::test_ball_on_incline[2d-roll-gravity]",),
             ("05_law_of_motion",)),
    Mutation("deformability rule with the larger radius", "contact/linear.py",
             "        r_bar = min(r1, r2)", "        r_bar = max(r1, r2)",
             ("tests/test_physics.py::test_deformability_rule[2d]",), ("02_normal_force",)),
    Mutation("no Coulomb cap", "contact/linear.py",
             "sliding = trial2 > f_max * f_max", "sliding = False",
             ("tests/test_physics.py::test_shear_force_saturates_at_coulomb_limit[2d]",),
             ("03_shear_force",)),
    Mutation("moment of the contact force with the wrong sign", "contact/sequence.py",
             "m_1 = V.scale(n_x_f, -arms[0])", "m_1 = V.scale(n_x_f, arms[0])",
             (REFERENCE_2D,), ("04_forces_and_moments",)),
    Mutation("dashpot mode 1 ignored (tension allowed)", "contact/linear.py",
             "if (mode == 1.0 or mode == 3.0) and fn_spring + fn_dash < 0.0:",
             "if False:",
             ("tests/test_reference.py::test_rolling_resistance_and_dashpots[2d-1]",),
             ("06_explicit_cycle",)),
    Mutation("local damping with the wrong sign", "motion.py",
             "    return (f[0] - alpha * abs(f[0]) * math.copysign(1.0, v[0]) * (v[0] != 0.0),\n"
             "            f[1] - alpha * abs(f[1]) * math.copysign(1.0, v[1]) * (v[1] != 0.0),\n"
             "            f[2] - alpha * abs(f[2]) * math.copysign(1.0, v[2]) * (v[2] != 0.0))",
             "    return (f[0] + alpha * abs(f[0]) * math.copysign(1.0, v[0]) * (v[0] != 0.0),\n"
             "            f[1] + alpha * abs(f[1]) * math.copysign(1.0, v[1]) * (v[1] != 0.0),\n"
             "            f[2] + alpha * abs(f[2]) * math.copysign(1.0, v[2]) * (v[2] != 0.0))",
             ("tests/test_physics.py::test_resting_overlap[2d-one_facet-local]",),
             ("05_law_of_motion",)),
    Mutation("critical timestep estimate twice too large", "timestep.py",
             "    return min(float(dt * model.timestep_factor()), by_clumps)",
             "    return min(float(2.0 * dt * model.timestep_factor()), by_clumps)",
             ("tests/test_physics.py::test_energy_ledger_closes_in_a_pile[2d]",),
             ("06_explicit_cycle",)),
    Mutation("2D tangent with the wrong sign: t = (n2, -n1) for the spins in Eq. (6)",
             "contact/forces.py",
             ("            w_i = V.load_angular(omega, i, dim) if rotation else V.ZERO\n"
              "            f_own = V.ZERO",
              "                w_j = V.load_angular(omega, j, dim) if rotation else V.ZERO"),
             ("            w_i = V.scale(V.load_angular(omega, i, dim), 1.0 - 2.0 * (dim == 2))"
              " if rotation else V.ZERO\n            f_own = V.ZERO",
              "                w_j = V.scale(V.load_angular(omega, j, dim), 1.0 - 2.0 * (dim == 2))"
              " if rotation else V.ZERO"),
             (REFERENCE_2D,), ("03_shear_force",)),
)

#: Runs one lesson in the mutant's copy as tests/conftest.py does; prints the failed cell.
LESSON_RUNNER = textwrap.dedent("""
    import os, sys, nbclient, nbformat
    path = sys.argv[1]
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": os.path.dirname(path)}})
    try:
        client.execute()
    except nbclient.exceptions.CellExecutionError as exc:
        cell = next((k for k, c in enumerate(nb.cells) if c.cell_type == "code"
                     and any(o.get("output_type") == "error" for o in c.get("outputs", []))),
                    -1)
        print(f"CAUGHT cell {cell}: {exc.ename}: {str(exc.evalue)[:160]}")
        sys.exit(1)
    print("PASSED")
""")


def _copy(where):
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, where / name,
                            ignore=shutil.ignore_patterns("__pycache__", ".ipynb_checkpoints"))
        else:
            shutil.copy(src, where / name)


def _plant(where, m):
    path = where / "granular" / m.path
    text = path.read_text(encoding="utf-8")
    for old, new in m.edits():
        assert text.count(old) == 1, f"{m.name}: the text to replace is not in {m.path} once"
        text = text.replace(old, new)
    path.write_text(text, encoding="utf-8")


def _env(where, compiled):
    env = dict(os.environ, PYTHONPATH=str(where), NUMBA_CACHE_DIR=str(where / "numba"),
               GRANULAR_CACHE_DIR=str(where / "cache"), MPLBACKEND="Agg")
    env.setdefault("GRANULAR_LESSON_FAST", "1")
    env.pop("NUMBA_DISABLE_JIT", None)
    if not compiled:
        env["NUMBA_DISABLE_JIT"] = "1"
    return env


def run_mutant(m, where):
    """(the test that caught ``m`` or None, the lesson and cell that caught it or None,
    the import path the copy used)."""
    where.mkdir(parents=True)
    _copy(where)
    _plant(where, m)
    env = _env(where, m.compiled)
    origin = subprocess.run([sys.executable, "-c", "import granular; print(granular.__file__)"],
                            cwd=where, env=env, capture_output=True, text=True).stdout.strip()
    tests = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                            "-o", "addopts=--import-mode=importlib", *m.tests],
                           cwd=where, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    failed = re.findall(r"^FAILED (\S+)", tests.stdout, flags=re.M)
    caught_by_test = failed[0] if tests.returncode == 1 and failed else None
    caught_by_lesson = None
    for stem in m.lessons:
        run = subprocess.run([sys.executable, "-c", LESSON_RUNNER,
                              str(where / "lessons" / f"{stem}.ipynb")],
                             cwd=where / "lessons", env=env, capture_output=True, text=True,
                             timeout=TIMEOUT)
        line = next((x for x in run.stdout.splitlines() if x.startswith("CAUGHT")), None)
        if line and "AssertionError" in line:
            caught_by_lesson = f"{stem} {line[len('CAUGHT '):]}"
            break
    return caught_by_test, caught_by_lesson, origin


def _chosen():
    names = os.environ.get("GRANULAR_MUTATIONS")
    if not names:
        return MUTATIONS
    wanted = {n.strip() for n in names.split(",")}
    return tuple(m for m in MUTATIONS if m.name in wanted or str(MUTATIONS.index(m)) in wanted)


def test_the_suite_plants_at_least_twelve_bugs_each_once():
    assert len(MUTATIONS) >= 12
    for m in MUTATIONS:
        text = (ROOT / "granular" / m.path).read_text(encoding="utf-8")
        assert all(text.count(old) == 1 for old, _ in m.edits()), m.name
        assert m.tests and m.lessons


@pytest.mark.slow   # every mutant compiles its kernels afresh: several minutes on two cores
def test_every_planted_bug_fails_a_lesson_check_and_a_unit_test(tmp_path):
    chosen = _chosen()
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda km: run_mutant(km[1], tmp_path / f"mutant{km[0]}"),
                                enumerate(chosen)))
    lines = [f"{'mutation':58s} | unit test that caught it | lesson check that caught it"]
    for m, (test, lesson, origin) in zip(chosen, results):
        assert origin.startswith(str(tmp_path)), f"{m.name}: the copy imported {origin}"
        lines.append(f"{m.name:58s} | {test or 'NOT CAUGHT'} | {lesson or 'NOT CAUGHT'}")
    report = "\n".join(lines)
    print(report)
    if os.environ.get("GRANULAR_MUTATION_REPORT"):
        pathlib.Path(os.environ["GRANULAR_MUTATION_REPORT"]).write_text(report + "\n")
    missed = [line for line in lines[1:] if "NOT CAUGHT" in line]
    assert not missed, "planted bugs that got through:\n" + report
