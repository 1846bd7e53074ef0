"""The package's structure, read from its source (issue 27): data goes one way.

Every module belongs to one layer, and imports (at the top or inside a function, the same) only
from its own layer or those below; no import circle; no module over 400 lines; the web app
imports nothing from the command line.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "quiltroll"

LAYERS: list[tuple[str, set[str]]] = [
    ("foundations", {"", "errors", "atomic", "provenance", "interrupt", "pool", "presets", "presets.table2",
                     "scenario_fields", "scenario_sizing", "scenario_sections", "drive", "motors", "gearbox", "worm_rating", "tubes", "machine", "bushing", "felt_law", "summary", "result", "run",
                     "run.ledger", "run.stops", "web"}),
    ("scenario", {"geometry", "theory", "grid", "scenario", "conditions", "scenario_io", "sizing", "drive_design"}),
    ("physics and the run", {"felt_contact", "roll_support", "roll_layers", "roll_figures", "roll_model", "model", "model.bits",
                             "model.build", "model.built", "model.bushings", "model.double", "model.options",
                             "model.pose", "model.quilt", "model.roof", "model.shaft", "roll_core", "sleeping",
                             "run.stepper", "run.probes", "run.summary", "run.checkpoint", "engine",
                             "grid_error"}),
    ("outputs", {"plots", "render", "report", "runfolder", "staircase"}),
    ("studies", {"sweep", "studies", "sizing_loads", "design_search", "sizing_report", "sizing_study", "deviation_study", "roll_sensitivity", "validation",
                 "roll_fit"}),
    ("entry points", {"cli", "cli_parser", "__main__", "web.app", "web.cards", "web.editor", "web.fields",
                      "web.figures", "web.words", "web.house", "web.labels", "web.jobs", "web.results", "web.routes", "web.runs", "web.safety",
                      "web.start"}),
]
"""Layers from the bottom up; a module's name without ``quiltroll.`` ("" is the package itself)."""

MAX_LINES = 400


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    """Module name (without the package's) -> its file."""
    out = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imports(mods: dict[str, Path], package: str = "quiltroll") -> dict[str, set[str]]:
    """Module -> the package's modules it imports anywhere in its file (``from quiltroll import x``
    counts as an import of ``x`` where ``x`` is a module, else of the package)."""

    def resolve(name: str) -> str | None:
        while name not in mods:
            if "." not in name:
                return None
            name = name.rpartition(".")[0]
        return name

    graph = {}
    for mod, path in mods.items():
        pkg = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = [p for p in pkg.split(".") if p][:len(pkg.split(".")) - node.level + 1]
                    base = [package, *base]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                names = [f"{target}.{a.name}" for a in node.names] + [target]
                names = [n for n in names if n.removeprefix(f"{package}.") in mods] or [target]
            else:
                continue
            for n in names:
                if n == package or n.startswith(f"{package}."):
                    r = resolve("" if n == package else n.removeprefix(f"{package}."))
                    if r is not None and r != mod:
                        deps.add(r)
        graph[mod] = deps
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles: strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def upward(graph: dict[str, set[str]], layers=LAYERS) -> list[str]:
    """Imports from a lower layer to a higher one, as ``a -> b``."""
    level = {m: i for i, (_, members) in enumerate(layers) for m in members}
    return sorted(f"{a} -> {b}" for a, deps in graph.items() for b in deps if level[b] > level[a])


def test_every_module_has_a_layer():
    placed = set().union(*(m for _, m in LAYERS))
    assert set(modules()) - placed == set(), "put the new module in a layer of LAYERS"
    assert placed - set(modules()) == set(), "LAYERS names a module that is gone"


def test_no_import_circle_and_none_goes_up():
    graph = imports(modules())
    assert circles(graph) == []
    assert upward(graph) == []
    assert not any(d == "cli" or d.startswith("cli") for m, deps in graph.items() if m.startswith("web")
                   for d in deps)


def test_no_module_over_400_lines():
    long = {m: n for m, p in modules().items() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert long == {}


def test_the_checks_see_a_planted_circle_and_an_upward_import(tmp_path):
    """A toy package with one circle (a -> b -> a) and one import up (a, below, imports c)."""
    pkg = tmp_path / "toy"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from toy import b\n\ndef f():\n    from toy.c import g\n")
    (pkg / "b.py").write_text("import toy.a\n")
    (pkg / "c.py").write_text("def g():\n    pass\n")
    graph = imports(modules(pkg), package="toy")
    assert graph == {"": set(), "a": {"b", "c"}, "b": {"a"}, "c": set()}
    assert circles(graph) == [["a", "b"]]
    assert upward(graph, [("low", {"", "a", "b"}), ("high", {"c"})]) == ["a -> c"]
