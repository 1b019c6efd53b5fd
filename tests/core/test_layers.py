"""The package's layers, read from the source with ast: every module imports only from its
own layer and the layers below it (forms, core, geometry, io, algorithms, studies,
references, cli), never from the front door, and no two modules import each other in a
cycle (imports inside functions included)."""

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LAYERS = ("forms", "core", "geometry", "io", "algorithms", "studies", "references", "cli")


def modules():
    """{dotted name: source path} of every module of fenics_membrane (forms/ included)."""
    out = {}
    for path in sorted((ROOT / "fenics_membrane").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    for path in sorted((ROOT / "forms").glob("*.py")):
        stem = path.stem
        out["fenics_membrane.forms" + ("" if stem == "__init__" else "." + stem)] = path
    return out


def imports(name, source, is_package=False):
    """The fenics_membrane modules that module `name` imports (absolute, resolved), each
    with its line."""
    base = name.split(".") if is_package else name.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names if a.name.startswith("fenics_membrane")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                mod = ".".join(base[:len(base) - node.level + 1] + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("fenics_membrane"):
                mod = node.module
            else:
                continue
            # `from pkg import x`: x is a module of pkg, or a name defined in pkg
            out += [(f"{mod}.{a.name}", node.lineno) for a in node.names]
    return out


def resolved(imported, mods):
    """The module an imported name comes from: itself if a module, else its parent."""
    return next((m for m in (imported, imported.rpartition(".")[0]) if m in mods), None)


def layer(name):
    """The layer of a module: its subpackage's; the front door (fenics_membrane and
    fenics_membrane.__main__) is above every layer."""
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else len(LAYERS)


def upward(mods, sources=None):
    """[(module, line, imported)] for every import of a higher layer or of the front door;
    sources: {module: text} read in place of those modules' files (all: None)."""
    bad = []
    for name, path in mods.items():
        if sources is not None and name not in sources or layer(name) == len(LAYERS):
            continue  # the front door and `python3 -m fenics_membrane` may import anything
        text = path.read_text() if sources is None else sources[name]
        for imported, line in imports(name, text, path.name == "__init__.py"):
            target = resolved(imported, mods)
            if imported == "fenics_membrane.__version__":
                continue  # the package's version string, defined at the front door
            if target is not None and layer(target) > layer(name):
                bad.append((name, line, target))
    return bad


def graph(mods):
    edges = {}
    for name, path in mods.items():
        targets = set()
        for imported, _ in imports(name, path.read_text(), path.name == "__init__.py"):
            target = resolved(imported, mods)
            if target is not None:
                targets.add(target)
        # a package's __init__ is where its lazy names are looked up, not an import of them
        edges[name] = {t for t in targets if not name.startswith(t + ".") and t != name}
    return edges


def cycle(edges):
    """One import cycle (a list of modules), or None."""
    state = {}

    def visit(n, path):
        state[n] = 1
        for m in sorted(edges.get(n, ())):
            if state.get(m) == 1:
                return path[path.index(m):] + [m]
            if m not in state:
                found = visit(m, path + [m])
                if found:
                    return found
        state[n] = 2
        return None

    for n in sorted(edges):
        if n not in state:
            found = visit(n, [n])
            if found:
                return found
    return None


def test_every_module_imports_only_its_own_or_lower_layers():
    bad = upward(modules())
    assert not bad, "\n".join(f"{m}:{line} imports {t}" for m, line, t in bad)


def test_an_upward_import_is_found():
    """A core module that imports a study, or the front door, is reported."""
    planted = {"fenics_membrane.core.scene": "from ..studies import drivers\n",
               "fenics_membrane.geometry.guesses": "def f():\n    from .. import solve\n",
               "fenics_membrane.io.results": "import fenics_membrane.cli\n"}
    bad = upward(modules(), planted)
    assert {(m, t) for m, _, t in bad} == {
        ("fenics_membrane.core.scene", "fenics_membrane.studies.drivers"),
        ("fenics_membrane.geometry.guesses", "fenics_membrane"),
        ("fenics_membrane.io.results", "fenics_membrane.cli")}


def test_no_import_cycle():
    found = cycle(graph(modules()))
    assert found is None, " -> ".join(found)


@pytest.mark.parametrize("edges, expected", [({"a": {"b"}, "b": {"c"}, "c": {"a"}}, True),
                                             ({"a": {"b"}, "b": {"c"}, "c": set()}, False)])
def test_a_cycle_is_found(edges, expected):
    assert (cycle(edges) is not None) == expected
