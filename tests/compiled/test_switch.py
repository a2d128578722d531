"""One compiled unit behind one boundary, and the switch that turns it off.

The package has one extension, the fused step ``toolkit.compiled._fused_step``, imported by
one module (:mod:`toolkit.compiled.fused`) and called by one class
(:class:`~toolkit.compiled.fused.FusedStep`, made by the task-priority controller's plan);
everything else is the Python implementation. :func:`toolkit.compiled.reference_path` (and
``TOOLKIT_REFERENCE_PATH=1``) switches the fused step off.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from toolkit import compiled
from toolkit.bench.evaluation import arm_model, build_controller
from toolkit.compiled import fused, switch

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "toolkit"


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports, and every ``from X import Y`` as X.Y too."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
    return found


def test_the_package_has_one_compiled_source_and_one_extension() -> None:
    sources = sorted(
        str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*") if p.suffix in {".c", ".cpp"}
    )
    assert sources == ["compiled/fused_step.cpp"]
    built = sorted(p.name.split(".")[0] for p in PACKAGE.rglob("*.so"))
    assert built == ["_fused_step"]


def _names_the_extension(path: Path) -> bool:
    """Whether ``path`` imports the extension, or holds its import name as a string."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    strings = {
        node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str)
    }
    return any("_fused_step" in name for name in _imports(path)) or fused.MODULE in strings


def test_only_the_boundary_imports_the_extension() -> None:
    naming = sorted(
        str(path.relative_to(ROOT)) for path in PACKAGE.rglob("*.py") if _names_the_extension(path)
    )
    assert naming == ["toolkit/compiled/fused.py"]
    users = sorted(
        str(path.relative_to(ROOT))
        for path in PACKAGE.rglob("*.py")
        if "toolkit.compiled.fused" in _imports(path)
        and path.relative_to(PACKAGE).parts[0] != "compiled"
    )
    assert users == ["toolkit/simulation/fused_plan.py"]


def test_the_reference_path_switches_the_fused_step_off_and_nests() -> None:
    controller = build_controller(arm_model("arm4"), "velocity", "manipulability")
    q, qd = np.array([-1.2, 0.5, -0.4, 0.8]), np.full(4, 0.1)
    assert not compiled.switch.reference_active()
    controller.evaluate(0.3, q, qd)
    assert controller.last_solution is None  # fused: no record of the levels
    with compiled.reference_path():
        with compiled.reference_path():
            assert switch.reference_active()
        assert switch.reference_active()
        controller.evaluate(0.3, q, qd)
        assert controller.last_solution is not None  # the Python implementation
    assert not switch.reference_active()


def test_the_environment_switches_the_fused_step_off_for_a_process() -> None:
    code = (
        "import numpy as np; from toolkit.compiled import switch; "
        "from toolkit.bench.evaluation import arm_model, build_controller; "
        "c = build_controller(arm_model('arm4'), 'velocity', 'manipulability'); "
        "c.evaluate(0.3, np.array([-1.2, 0.5, -0.4, 0.8]), np.full(4, 0.1)); "
        "print(switch.reference_active(), c.last_solution is not None)"
    )
    for value, expected in (("1", "True True"), ("0", "False False")):
        ran = subprocess.run(
            [sys.executable, "-c", code],
            env={**os.environ, compiled.REFERENCE_VARIABLE: value},
            capture_output=True,
            text=True,
            check=False,
            cwd=ROOT,
        )
        assert ran.returncode == 0, ran.stderr
        assert ran.stdout.split() == expected.split()
