"""The package reads top to bottom: no module imports from a layer above its own.

The layers are listed once, here (:data:`LAYERS`, bottom first); ``docs/explanation/layout.md``
lists the same and is checked against this list. Every import of every module under
``toolkit/`` is read with :mod:`ast` (at module level, inside functions and under
``TYPE_CHECKING`` alike). A unit (a top-level module or package of ``toolkit``) may import
itself and the units of lower layers only: never a layer above, never a unit beside it on its
own layer (tasks and solver stand side by side, neither naming the other).
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "toolkit"
LAYOUT_PAGE = ROOT / "docs" / "explanation" / "layout.md"

#: The layers, bottom first; each a tuple of units side by side. ``toolkit`` is the
#: package's own ``__init__`` (its public facade) and ``__main__`` is ``python -m toolkit``.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("arrays", "compiled", "errors", "io_utils", "lazy", "linalg", "text", "watched"),
    ("description", "model", "obstacles", "outputs", "trajectories"),
    ("collision", "dynamics"),
    ("kinematics",),
    ("analysis", "potentials", "validation"),
    ("solver", "tasks"),
    ("planning", "simulation"),
    ("viewer",),
    ("scenarios",),
    ("studies",),
    ("bench", "demo"),
    ("cli", "toolkit"),
    ("__main__",),
)

LAYER_OF = {unit: index for index, layer in enumerate(LAYERS) for unit in layer}


def module_name(path: Path) -> str:
    """``toolkit/scenarios/schema.py`` → ``toolkit.scenarios.schema`` (a package: its name)."""
    parts = path.relative_to(ROOT).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def unit_of(module: str) -> str:
    """The unit a module of the package belongs to: ``toolkit.a.b`` → ``a``; the root → ``toolkit``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "toolkit"


def _submodule(name: str) -> bool:
    """Whether ``toolkit.NAME`` is a module or package (not a name of the root package)."""
    return (PACKAGE / name).is_dir() or (PACKAGE / f"{name}.py").is_file()


def imported_modules(source: str, module: str, is_package: bool) -> list[tuple[int, str]]:
    """(line, module) of every ``toolkit`` import in ``source``, wherever it stands.

    ``from toolkit import linalg`` imports the module ``toolkit.linalg``; relative imports are
    resolved against ``module``.
    """
    found: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = module.split(".")
                anchor = anchor[: len(anchor) - node.level + (1 if is_package else 0)]
                base = ".".join([*anchor, base] if base else anchor)
            if base == "toolkit":  # from toolkit import linalg, ToolkitError
                found += [
                    (node.lineno, f"toolkit.{alias.name}" if _submodule(alias.name) else "toolkit")
                    for alias in node.names
                ]
            else:
                found.append((node.lineno, base))
    return [(line, name) for line, name in found if name.split(".")[0] == "toolkit"]


def violations(module: str, source: str, is_package: bool = False, where: str = "") -> list[str]:
    """One message per import of ``module`` that reaches a layer above its own or beside it."""
    unit = unit_of(module)
    if unit not in LAYER_OF:
        return [f"{where or module}: unit '{unit}' is in no layer of LAYERS (add it)"]
    own = LAYER_OF[unit]
    messages = []
    for line, target in imported_modules(source, module, is_package):
        other = unit_of(target)
        if other == unit:
            continue
        if other not in LAYER_OF:
            messages.append(f"{where}:{line} imports {target}: unit '{other}' is in no layer")
            continue
        layer = LAYER_OF[other]
        if layer > own:
            messages.append(
                f"{where}:{line} imports {target}: '{other}' (layer {layer + 1}) is above "
                f"'{unit}' (layer {own + 1})"
            )
        elif layer == own:
            messages.append(
                f"{where}:{line} imports {target}: '{other}' stands beside '{unit}' on layer "
                f"{own + 1}; neither may name the other"
            )
    return messages


def _modules() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def test_every_unit_of_the_package_is_in_one_layer() -> None:
    units = {unit_of(module_name(path)) for path in _modules()}
    listed = [unit for layer in LAYERS for unit in layer]
    assert len(listed) == len(set(listed)), "a unit is listed twice"
    assert units == set(listed), (
        f"not in LAYERS: {sorted(units - set(listed))}; listed but gone: "
        f"{sorted(set(listed) - units)}"
    )


def test_no_module_imports_from_a_layer_above_its_own() -> None:
    problems = []
    for path in _modules():
        problems += violations(
            module_name(path),
            path.read_text(encoding="utf-8"),
            path.name == "__init__.py",
            str(path.relative_to(ROOT)),
        )
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize(
    ("module", "source", "expected"),
    [
        (
            "toolkit.scenarios.runner",
            "def f():\n    from toolkit.studies.engine import run_sweep\n",
            "'studies' (layer 10) is above 'scenarios' (layer 9)",
        ),
        (
            "toolkit.tasks.potential_task",
            "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
            "    from toolkit.solver.priority import identity\n",
            "'solver' stands beside 'tasks' on layer 6",
        ),
        ("toolkit.solver.hqp", "from toolkit import simulation\n", "'simulation' (layer 7)"),
        ("toolkit.kinematics.x", "from ..simulation import controller\n", "'simulation'"),
        ("toolkit.newthing", "import numpy\n", "unit 'newthing' is in no layer"),
    ],
)
def test_an_import_back_up_is_reported_with_line_and_layers(
    module: str, source: str, expected: str
) -> None:
    found = violations(module, source, where="x.py")
    assert len(found) == 1 and expected in found[0], found


def test_imports_downwards_and_within_a_unit_pass() -> None:
    source = (
        "import numpy\nfrom toolkit.errors import InputError\nfrom toolkit import linalg\n"
        "from toolkit.simulation.simulator import Simulator\nfrom . import build\n"
    )
    assert violations("toolkit.scenarios.runner", source) == []


def _page_layers() -> list[tuple[str, ...]]:
    """The layers the page lists: lines ``N. `unit`, `unit` — what lives there``, in order."""
    text = LAYOUT_PAGE.read_text(encoding="utf-8")
    layers = []
    for number, units in re.findall(r"^(\d+)\. ((?:`[\w.]+`(?:, )?)+) —", text, re.MULTILINE):
        assert int(number) == len(layers) + 1, f"layer {number} out of order on the page"
        layers.append(tuple(re.findall(r"`([\w.]+)`", units)))
    return layers


def test_the_layout_page_lists_the_same_layers() -> None:
    assert LAYOUT_PAGE.read_text(encoding="utf-8").startswith("# Layout: the layers\n")
    assert _page_layers() == [tuple(sorted(layer)) for layer in LAYERS]
    assert all(tuple(sorted(layer)) == layer for layer in LAYERS)


def test_no_moved_path_is_kept() -> None:
    """No shim module or moved-names table: an old import path is an ImportError."""
    for old in ("toolkit.benchmark", "toolkit.deprecations", "toolkit.scenarios.report"):
        assert importlib.util.find_spec(old) is None, old
