"""Which path a control step takes: the compiled kernels or the numpy reference.

:func:`kernels` is asked once per use; :func:`reference_path` switches the compiled path off
for a block (the benchmarks time both paths side by side with it, the tests compare them).
"""

from __future__ import annotations

import importlib
import os
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from types import ModuleType

#: Set to ``1`` to run every control step on the numpy reference path.
REFERENCE_VARIABLE = "TOOLKIT_REFERENCE_PATH"

#: The extension's import name.
MODULE = "toolkit.compiled._step_kernels"

#: Every kernel the package calls (the functions of ``_step_kernels.pyi``; the tests check
#: both lists against each other and against every ``kernels.<name>`` the package reads).
KERNELS: tuple[str, ...] = (
    "checked_copy",
    "planar_state",
    "points_jacobians",
    "thesis_contours",
    "thesis_gradient",
    "distance_gradients",
    "pair_checks",
    "obstacle_pairs",
    "self_pairs",
    "two_level_exact",
    "clearance_curvatures",
    "tracking_acceleration",
    "revolute_manipulability",
    "joint_limit_gradient",
)

#: The constants the package reads from the extension (the statuses of ``two_level_exact``).
CONSTANTS: tuple[str, ...] = ("SOLVED", "NOT_CLOSED_FORM", "NOT_FINITE", "DAMPED")

#: The interface version the package is written for: ``ABI`` of ``step_kernels.c``, raised
#: whenever a kernel is added or changes what it takes or returns. A build without it is
#: older than the number.
ABI = 4

#: How to build the extension, for messages.
REBUILD = (
    "pip install -e . (make setup runs it) or python setup.py build_ext --inplace in a checkout; "
    "an installed sdist: pip install --force-reinstall with a C compiler and Python's headers"
)

#: The kernel module once imported.
_module: ModuleType | None = None
#: Whether the import was tried and failed (the extension is not built, or is out of date).
_missing = False
#: Depth of nested :func:`reference_path` blocks, and the environment's choice.
_reference_depth = 0
_reference_by_environment = os.environ.get(REFERENCE_VARIABLE, "") == "1"


def out_of_date(module: ModuleType) -> str | None:
    """What an imported extension lacks that the package uses, or None when it has it all.

    Args:
        module: The imported extension (or a stand-in for it).

    Returns:
        ``"no checked_copy, two_level_exact; ABI 1, expected 2"`` and the like: the kernels
        and constants of :data:`KERNELS` and :data:`CONSTANTS` it does not have, and its
        ``ABI`` where it is not :data:`ABI` (a build without one counts as ABI 1).
    """
    missing = [name for name in (*KERNELS, *CONSTANTS) if not hasattr(module, name)]
    found = getattr(module, "ABI", 1)
    parts = [f"no {', '.join(missing)}"] if missing else []
    if found != ABI:
        parts.append(f"ABI {found}, expected {ABI}")
    return "; ".join(parts) or None


def kernels() -> ModuleType | None:
    """The C kernels (``toolkit.compiled._step_kernels``), or ``None`` for the reference path.

    ``None`` inside :func:`reference_path`, when ``TOOLKIT_REFERENCE_PATH=1``, when the
    extension was not built, and when it was built from older source (it lacks a kernel the
    package calls, or has another :data:`ABI`): one ``RuntimeWarning`` per process says
    which, and how to rebuild it, and the numpy path runs.
    """
    global _module, _missing
    if _reference_depth or _reference_by_environment or _missing:
        return None
    if _module is None:
        try:
            module = importlib.import_module(MODULE)
        except ImportError as error:
            warnings.warn(
                f"the control step's compiled kernels are not built ({error}); the numpy "
                f"reference path runs instead (build them: {REBUILD})",
                RuntimeWarning,
                stacklevel=2,
            )
            _missing = True
            return None
        problem = out_of_date(module)
        if problem is not None:
            warnings.warn(
                f"the control step's compiled kernels "
                f"({getattr(module, '__file__', None) or MODULE}) were built from older "
                f"source ({problem}); the numpy reference path runs instead (rebuild them: "
                f"{REBUILD})",
                RuntimeWarning,
                stacklevel=2,
            )
            _missing = True
            return None
        _module = module
    return _module


def reference_active() -> bool:
    """Whether the reference path is on (inside :func:`reference_path`, or by the environment)."""
    return bool(_reference_depth or _reference_by_environment)


@contextmanager
def reference_path() -> Iterator[None]:
    """Run the block on the numpy reference path (nestable; not thread-local)."""
    global _reference_depth
    _reference_depth += 1
    try:
        yield
    finally:
        _reference_depth -= 1
