"""The package's import graph has no cycle, and every public name still imports.

The graph is read from the source (ast), every import counted, at the top of a module or
inside a function: a deferred import is a dependency all the same, and a circle of them
is a circle of modules that cannot be understood, tested or moved one at a time.
"""

import ast
import importlib
import sys
import warnings
from pathlib import Path

import pytest

import servotwin
from servotwin._moved import MOVED

PACKAGE = Path(servotwin.__file__).parent

# The stages, bottom up: a module imports from its own stage or those below, never above.
LAYERS = [
    ("servotwin.errors", "servotwin._moved"),
    ("servotwin.base",),
    ("servotwin.params",),
    ("servotwin.models",),
    ("servotwin.equivalence", "servotwin.reference"),
    ("servotwin.simulation",),
    ("servotwin.analysis",),
    ("servotwin.monitoring",),
    ("servotwin.export",),
    ("servotwin.app",),
    ("servotwin.cli",),
]

# The names `import servotwin` offered before the layout work: none may go.
PUBLIC = ["EHSA", "EMA", "MSD", "Comparison", "Equivalent", "InputFileError", "Monitor",
          "OutputFileError", "ParameterError", "Result", "ServotwinError", "SignalError",
          "StepSizeError", "StepSizeWarning", "UnstableLoopWarning", "UnitError",
          "analyse_frequency", "chirp", "compare", "equivalent", "export_fmu",
          "export_monitor", "faults", "fit_msd", "fit_physical", "linearise", "metrics_of",
          "ramp", "simulate", "simulate_batch", "sine", "step", "sweep", "table",
          "validity_map"]


def modules():
    """{dotted name: path} of every module of the package."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def imported(name, path, known):
    """The package's modules that module `name` imports anywhere in its source."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([node.module] if node.module else []))
            found.update(f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                         for a in node.names)
    # importing a module runs its packages' __init__ first: not an edge of its own
    return {m for m in found if m in known and m != name and not name.startswith(m + ".")}


def graph():
    known = modules()
    return {name: imported(name, path, known) for name, path in known.items()}


def cycles(edges):
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(component)

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_walk_finds_the_cli_modules_and_their_imports():
    edges = graph()
    assert "servotwin.cli.common" in edges["servotwin.cli.monitor"]
    assert {"servotwin.cli.sweep", "servotwin.cli.monitor"} <= edges["servotwin.cli.commands"]
    assert "servotwin.models.core" in edges["servotwin.models.msd"]  # relative, one dot
    assert "servotwin.base.units" in edges["servotwin.cli.common"]  # relative, two dots


def layer(name):
    """The index in LAYERS of the stage module `name` belongs to."""
    for i, stage in enumerate(LAYERS):
        if any(name == s or name.startswith(s + ".") for s in stage):
            return i
    raise AssertionError(f"{name} belongs to no stage of LAYERS: place it")


def upward(edges):
    """The imports (a, b) of `edges` where b stands on a higher stage than a."""
    return [(a, b) for a, deps in sorted(edges.items()) if a != "servotwin"
            for b in sorted(deps) if b != "servotwin" and layer(b) > layer(a)]


def test_every_module_belongs_to_a_stage_and_imports_from_below():
    assert upward(graph()) == []


def test_an_import_from_above_is_caught():
    edges = {"servotwin.monitoring.health": {"servotwin.cli.common", "servotwin.base.files"},
             "servotwin.analysis.sweep": {"servotwin.simulation.batch"}}
    assert upward(edges) == [("servotwin.monitoring.health", "servotwin.cli.common")]


def test_a_circle_is_found_when_there_is_one():
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(edges) == [{"a", "b", "c"}]


def test_the_command_line_imports_its_shared_helpers_from_below():
    edges = graph()
    for name in edges:
        if name.startswith("servotwin.cli.") and name != "servotwin.cli.__main__":
            assert "servotwin.cli.commands" not in edges[name], f"{name} imports cli.commands back"
    assert not {n for n in edges["servotwin.cli.common"] if n.startswith("servotwin.cli")}


def test_the_import_graph_has_no_cycle():
    assert cycles(graph()) == []


@pytest.mark.parametrize("name", PUBLIC)
def test_every_public_name_still_imports(name):
    assert name in servotwin.__all__
    assert getattr(servotwin, name) is not None
    module = importlib.import_module("servotwin")
    assert getattr(module, name) is getattr(servotwin, name)  # `from servotwin import name`


def test_every_module_imports_on_its_own():
    for name in sorted(modules()):
        if name.startswith("servotwin.app") or name == "servotwin.monitoring.prognostics":
            continue  # optional extras (panel, progpy): their own tests import them
        if name != "servotwin.cli.__main__":  # runs the command line
            importlib.import_module(name)


@pytest.mark.parametrize("old", sorted(MOVED))
def test_a_module_of_the_flat_layout_still_imports_by_its_old_name(old, monkeypatch):
    monkeypatch.delitem(sys.modules, f"servotwin.{old}", raising=False)  # as if the first
    with pytest.warns(DeprecationWarning, match=f"servotwin.{MOVED[old]}"):
        module = importlib.import_module(f"servotwin.{old}")
    assert module is importlib.import_module(f"servotwin.{MOVED[old]}")
    assert module.__spec__.name == f"servotwin.{MOVED[old]}"  # not renamed by the alias


def test_the_old_names_leave_the_functions_of_the_namespace_alone():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        importlib.import_module("servotwin.results")  # an old name: binds it on servotwin
        for name in ("simulate", "compare"):  # modules once, functions of the namespace now
            module = importlib.import_module(f"servotwin.{name}")
            assert getattr(module, name) is getattr(servotwin, name)

    assert callable(servotwin.simulate) and callable(servotwin.compare)
    assert servotwin.faults is importlib.import_module("servotwin.monitoring.faults")


def test_every_old_name_is_a_module_that_moved():
    assert set(MOVED) <= {"cli_" + n for n in ("common", "analysis", "monitor", "sweep",
                                              "export")} | {
        name.rpartition(".")[2] for name in modules() if name.count(".") == 2}
    assert not {old for old in MOVED if f"servotwin.{old}" in modules()}


def test_the_command_lines_entry_point_is_where_it_was(capsys):
    from servotwin.cli import commands, main, parser

    assert main is commands.main and parser is commands.parser
    assert main(["equivalent", "msd"]) == 0  # servotwin = "servotwin.cli:main"
    assert "Krel" in capsys.readouterr().out
