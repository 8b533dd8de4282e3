"""The folders show the layers, and no import runs back up (DESIGN.md): the engine, then
scenes and measurements, then the tools, then the figures and the command line."""
import ast
import pathlib

PACKAGE = pathlib.Path(__file__).resolve().parent.parent / "granular"

#: Layer of a module by where it lives; everything else in the package is the engine.
LAYERS = {"scenes": 1, "measure": 1, "tools": 2, "viz": 3, "cli": 3}
NAMES = {0: "the engine", 1: "scenes and measurements", 2: "the tools",
         3: "the figures and the command line"}


def layer(module):
    """``module``: dotted name inside the package, e.g. ``tools.bench``."""
    return LAYERS.get(module.split(".")[0], 0)


def imports(path):
    """The package modules that ``path`` imports (dotted, without ``granular.``)."""
    package = path.relative_to(PACKAGE).parts[:-1]     # the folder: what "." means
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name[len("granular."):] for a in node.names
                      if a.name.startswith("granular.")}
        elif isinstance(node, ast.ImportFrom):
            module = node.module.split(".") if node.module else []
            if node.level:
                base = list(package[:len(package) - (node.level - 1)])
            elif module[:1] == ["granular"]:
                base, module = [], module[1:]
            else:
                continue
            if module:
                found.add(".".join(base + module))
            else:                                      # from . import walls
                found |= {".".join(base + [a.name]) for a in node.names}
    return found


def test_no_import_runs_back_up():
    wrong = []
    for path in sorted(PACKAGE.rglob("*.py")):
        module = ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
        if module == "__init__":
            continue                                   # granular's public API
        for target in imports(path):
            if layer(target) > layer(module):
                wrong.append(f"granular/{path.relative_to(PACKAGE)} ({NAMES[layer(module)]}) "
                             f"imports granular.{target} ({NAMES[layer(target)]})")
    assert not wrong, "imports that run back up:\n" + "\n".join(wrong)


def test_the_public_api_is_the_engine():
    targets = imports(PACKAGE / "__init__.py")
    assert targets and all(layer(t) == 0 for t in targets), targets
