"""Which path a control step takes: the compiled kernels or the numpy reference.

:func:`kernels` is asked once per use; :func:`reference_path` switches the compiled path off
for a block (the benchmarks time both paths side by side with it, the tests compare them).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from types import ModuleType

#: Set to ``1`` to run every control step on the numpy reference path.
REFERENCE_VARIABLE = "TOOLKIT_REFERENCE_PATH"

#: The kernel module once imported.
_module: ModuleType | None = None
#: Whether the import was tried and failed (the extension is not built).
_missing = False
#: Depth of nested :func:`reference_path` blocks, and the environment's choice.
_reference_depth = 0
_reference_by_environment = os.environ.get(REFERENCE_VARIABLE, "") == "1"


def kernels() -> ModuleType | None:
    """The C kernels (``toolkit.compiled._step_kernels``), or ``None`` for the reference path.

    ``None`` inside :func:`reference_path`, when ``TOOLKIT_REFERENCE_PATH=1``, and when the
    extension was not built (one warning says so: ``pip install -e .`` builds it).
    """
    global _module, _missing
    if _reference_depth or _reference_by_environment or _missing:
        return None
    if _module is None:
        try:
            from toolkit.compiled import _step_kernels
        except ImportError as error:
            warnings.warn(
                f"the control step's compiled kernels are not built ({error}); the numpy "
                "reference path runs instead (pip install -e . builds them)",
                RuntimeWarning,
                stacklevel=2,
            )
            _missing = True
            return None
        _module = _step_kernels
    return _module


@contextmanager
def reference_path() -> Iterator[None]:
    """Run the block on the numpy reference path (nestable; not thread-local)."""
    global _reference_depth
    _reference_depth += 1
    try:
        yield
    finally:
        _reference_depth -= 1
