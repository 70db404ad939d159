"""The package's import graph: one direction, no cycles, and the selector free of the simulator.

Every import statement counts, also those inside functions (ast, not the import system), so
a hidden import cannot break the layering unseen."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "vglb"

# Lowest first: a module may import from its own layer and the layers below it, never above.
LAYERS = [
    ("vglb.errors", "vglb.paths", "vglb.world", "vglb.jobs", "vglb.settings"),
    ("vglb.perception",),
    ("vglb.objects",),
    ("vglb.sim",),
    ("vglb.tasks",),
    ("vglb.behaviors",),
    ("vglb.labels",),
    ("vglb.selector",),
    ("vglb.baselines",),
    ("vglb.evaluation",),
    ("vglb.commands", "vglb.cli"),
]
# Read arrays only, so that frames from a real camera work the same: nothing that loads MuJoCo.
SIMULATOR_FREE = ("vglb.perception.geometry", "vglb.perception.lift", "vglb.perception.views",
                  "vglb.selector.model", "vglb.selector.checkpoint", "vglb.objects.catalogue")
SIMULATOR = ("mujoco", "vglb.sim", "vglb.tasks.tabletop", "vglb.behaviors")


def _modules() -> dict:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _imports(name: str) -> set:
    """Modules `name` imports (vglb ones resolved to the module file; others by top package)."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the package, up level - 1
                up = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            for a in node.names:  # `from pkg import module` imports the module
                found.add(f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base)
    return {m for m in found if m != name}


GRAPH = {name: _imports(name) for name in MODULES}


def _layer(module: str) -> int | None:
    for i, prefixes in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return i
    return None


def test_every_module_has_a_layer():
    # the package root only chooses the GL backend and registers the tasks with gymnasium
    assert [m for m in MODULES if m != "vglb" and _layer(m) is None] == []


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m != "vglb"))
def test_no_module_imports_from_a_layer_above_it(module):
    own = _layer(module)
    upward = sorted(m for m in GRAPH[module] if m.startswith("vglb.") and _layer(m) is not None and _layer(m) > own)
    assert upward == [], f"{module} (layer {own}) imports {upward}"


def test_the_import_graph_has_no_cycle():
    seen, stack, cycles = set(), [], []

    def visit(m):
        if m in stack:
            cycles.append(stack[stack.index(m):] + [m])
            return
        if m in seen:
            return
        seen.add(m)
        stack.append(m)
        for n in sorted(GRAPH.get(m, ())):
            if n in MODULES:
                visit(n)
        stack.pop()

    for m in sorted(MODULES):
        visit(m)
    assert cycles == []


@pytest.mark.parametrize("module", SIMULATOR_FREE)
def test_array_modules_never_reach_the_simulator(module):
    reached, todo = set(), [module]
    while todo:
        m = todo.pop()
        for n in GRAPH.get(m, ()):
            if n not in reached:
                reached.add(n)
                todo.append(n)
    hits = sorted(n for n in reached if any(n == s or n.startswith(s + ".") for s in SIMULATOR))
    assert hits == [], f"{module} reaches {hits}"


def test_the_checker_sees_an_upward_import(tmp_path, monkeypatch):
    """The layering test itself: a function-level import of the CLI from the perception layer is caught."""
    fake = tmp_path / "vglb" / "perception"
    fake.mkdir(parents=True)
    (fake / "bad.py").write_text("def f():\n    from vglb.cli import main\n")
    monkeypatch.setitem(MODULES, "vglb.perception.bad", fake / "bad.py")
    assert "vglb.cli" in _imports("vglb.perception.bad") and _layer("vglb.cli") > _layer("vglb.perception.bad")
