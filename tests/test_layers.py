"""Every import in python/landing points down the layers (within a layer it is free).

Read from the source with `ast`, so an import inside a function counts as much as one at the
top of a module: both make the lower layer depend on the upper one.
"""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "landing"

# Bottom to top. The base modules are one layer: config and provenance read paths.
LAYERS = (
    {"paths", "provenance", "config", "touchdown"},
    {"models"},
    {"wavemap"},
    {"bus"},
    {"ocp"},
    {"sim"},
    {"viz"},
    {"run"},
    {"campaign"},
    {"analysis"},
    {"cli"},
)
LAYER_OF = {name: rank for rank, names in enumerate(LAYERS) for name in names}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported(tree: ast.AST, module: str, is_package: bool) -> list[tuple[int, str]]:
    """(line, dotted name) of everything `module` imports, names taken from a package included
    (`from landing import config` imports landing.config)."""
    package = module if is_package else module.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([node.module] if node.module else []))
            out += [(node.lineno, f"{base}.{alias.name}") for alias in node.names]
    return out


def layer(dotted: str) -> str | None:
    """The layer's name of a module of the package (landing.bus.rules -> bus); None outside it."""
    parts = dotted.split(".")
    return parts[1] if parts[0] == "landing" and len(parts) > 1 else None


def upward_imports(source: str, module: str, is_package: bool = False) -> list[str]:
    """Each import of `module` that points at a higher layer, or at a name no layer holds."""
    own = layer(module)
    found = []
    for line, target in imported(ast.parse(source), module, is_package):
        other = layer(target)
        if other is None or other == own:
            continue
        if other not in LAYER_OF:
            found.append(f"{module} (line {line}) imports {target}: {other} is in no layer")
        elif own is not None and LAYER_OF[other] > LAYER_OF[own]:
            found.append(f"{module} (line {line}) imports {target}: {other} is above {own}")
    return found


def test_every_import_points_down_the_layers():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        found += upward_imports(path.read_text(), module_name(path), path.name == "__init__.py")
    assert not found, "\n".join(found)


def test_every_part_of_the_package_has_a_layer():
    parts = {p.stem for p in PACKAGE.glob("*.py")} | {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert parts - {"__init__"} == set(LAYER_OF)


def test_an_upward_import_inside_a_function_is_named():
    source = "from landing.bus import logs\n\ndef f():\n    from landing.run.summary import summarise\n"
    assert upward_imports(source, "landing.ocp.replay") == [
        "landing.ocp.replay (line 4) imports landing.run.summary.summarise: run is above ocp"]


def test_a_relative_import_is_resolved_against_its_package():
    assert upward_imports("from ..sim import waters\n", "landing.bus.logs") == [
        "landing.bus.logs (line 1) imports landing.sim.waters: sim is above bus"]
    assert upward_imports("from . import gp\n", "landing.wavemap", is_package=True) == []
