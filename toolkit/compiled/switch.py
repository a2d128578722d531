"""Which path a control step takes: the compiled kernels or the numpy reference.

:func:`kernels` is asked once per use; :func:`reference_path` switches the compiled path off
for a block (the benchmarks time both paths side by side with it, the tests compare them).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from types import ModuleType

#: Set to ``1`` to run every control step on the numpy reference path.
REFERENCE_VARIABLE = "TOOLKIT_REFERENCE_PATH"

#: The kernel module once imported (numba compiles or loads each kernel on first call).
_module: ModuleType | None = None
#: Depth of nested :func:`reference_path` blocks, and the environment's choice.
_reference_depth = 0
_reference_by_environment = os.environ.get(REFERENCE_VARIABLE, "") == "1"


def kernels() -> ModuleType | None:
    """The compiled kernels (:mod:`toolkit.compiled.numba_kernels`), or ``None`` for the reference.

    ``None`` inside :func:`reference_path` and when ``TOOLKIT_REFERENCE_PATH=1``.
    """
    global _module
    if _reference_depth or _reference_by_environment:
        return None
    if _module is None:
        from toolkit.compiled import numba_kernels as module

        _module = module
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
