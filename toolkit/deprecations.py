"""Import paths that moved: each keeps working for one release with a DeprecationWarning.

Two kinds of move. A module that moved whole (``toolkit.benchmark`` →
``toolkit.bench.evaluation``) leaves a shim module at its old path which calls
:func:`alias_moved_module`: importing the old path warns and gives the new module itself
(the same object, so every name, private ones included, is there). A name that moved out
of a module that stays (``toolkit.solver.priority.identity`` → ``toolkit.linalg.identity``)
is served by a module ``__getattr__`` made with :func:`moved_names_getattr`: reading it
warns and returns the new object.

:data:`MOVED_MODULES` and :data:`MOVED_NAMES` list every such path once;
``tests/test_layers.py`` imports each old path and checks it warns.
"""

from __future__ import annotations

import importlib
import sys
import types
import warnings
from collections.abc import Callable

#: Old module path → new module path (a shim module stays at the old path).
MOVED_MODULES: dict[str, str] = {
    "toolkit.benchmark": "toolkit.bench.evaluation",
    "toolkit.benchmark_peers": "toolkit.bench.peers",
    "toolkit.scenarios.demo_plan": "toolkit.demo.plan",
    "toolkit.solver.hqp_bench": "toolkit.bench.hqp",
    "toolkit.studies.bench": "toolkit.bench.sweep",
}

#: Old dotted name → new dotted name, for names that left a module that stays, or a module
#: split in several (its old path is then a module serving only these names).
MOVED_NAMES: dict[str, str] = {
    "toolkit.scenarios.report.GAIN_SWEEP_SUFFIX": "toolkit.demo.orchestration.GAIN_SWEEP_SUFFIX",
    "toolkit.scenarios.report.ReportRow": "toolkit.demo.rows.ReportRow",
    "toolkit.scenarios.report.default_jobs": "toolkit.demo.orchestration.default_jobs",
    "toolkit.scenarios.report.gain_sweeps": "toolkit.demo.orchestration.gain_sweeps",
    "toolkit.scenarios.report.plan": "toolkit.demo.plan.plan",
    "toolkit.scenarios.report.render": "toolkit.demo.report.render",
    "toolkit.scenarios.report.run_all": "toolkit.demo.orchestration.run_all",
    "toolkit.scenarios.report.run_gain_sweeps": "toolkit.demo.orchestration.run_gain_sweeps",
    "toolkit.scenarios.report_sections.CONTACT": "toolkit.demo.gain_studies.CONTACT",
    "toolkit.scenarios.report_sections.GainRow": "toolkit.demo.gain_studies.GainRow",
    "toolkit.scenarios.report_sections.GainStudy": "toolkit.demo.gain_studies.GainStudy",
    "toolkit.scenarios.report_sections.extension_reach": (
        "toolkit.demo.figure_sections.extension_reach"
    ),
    "toolkit.scenarios.report_sections.gain_lines": "toolkit.demo.gain_studies.gain_lines",
    "toolkit.scenarios.report_sections.gain_studies": "toolkit.demo.gain_studies.gain_studies",
    "toolkit.scenarios.report_sections.run_as_gain_row": (
        "toolkit.demo.gain_studies.run_as_gain_row"
    ),
    "toolkit.solver.priority.identity": "toolkit.linalg.identity",
}


def _warn(old: str, new: str) -> None:
    warnings.warn(
        f"{old} moved to {new}; the old path works for one release",
        DeprecationWarning,
        stacklevel=3,
    )


def alias_moved_module(old: str) -> types.ModuleType:
    """Warn that module ``old`` moved and make its import give the new module.

    Called by a shim module: replaces ``sys.modules[old]`` by the new module, so that
    ``import old`` gives the new module object.

    Args:
        old: The shim's ``__spec__.name`` (its dotted path, also under ``python -m``), a
            key of :data:`MOVED_MODULES`.

    Returns:
        The new module.
    """
    new = MOVED_MODULES[old]
    _warn(old, new)
    module = sys.modules[old] = importlib.import_module(new)
    return module


def moved_names_getattr(module: str) -> Callable[[str], object]:
    """A module ``__getattr__`` (PEP 562) for the names that left ``module``.

    Args:
        module: The module's ``__name__``.

    Returns:
        A function that, for a moved name, warns and returns the object at its new path,
        and otherwise raises AttributeError.
    """
    prefix = module + "."
    moved = {old[len(prefix) :]: new for old, new in MOVED_NAMES.items() if old.startswith(prefix)}

    def moved_name(name: str) -> object:
        new = moved.get(name)
        if new is None:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        _warn(prefix + name, new)
        new_module, _, new_name = new.rpartition(".")
        return getattr(importlib.import_module(new_module), new_name)

    return moved_name
