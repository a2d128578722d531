"""The compiled control step: one fused C++ step behind one boundary.

The fused step (:mod:`toolkit.compiled.fused`, the extension ``_fused_step``, source
``fused_step.cpp`` and the headers of ``fused/``, on Pinocchio's and coal's own C++)
evaluates the thesis's controller in one call; which controllers it covers is decided by
:mod:`toolkit.simulation.fused_plan`, and
:class:`~toolkit.simulation.controller.TaskPriorityController` is the one place that calls
it. Everything else, and every state the closed form does not
take, runs the Python implementation: Pinocchio's and coal's Python bindings and numpy, the
one general implementation of every quantity, which the tests hold the fused step to
(1e-10, ``tests/paths/test_reference.py``).

:func:`reference_path` switches the fused step off for a block, and the environment
variable ``TOOLKIT_REFERENCE_PATH=1`` for a process (:mod:`toolkit.compiled.switch`). The
extension is built by ``pip install`` (so by ``make setup``) with a C++17 compiler against
the pin wheel's headers (``setup.py``); without it, or with one built from other source or
against another Pinocchio, one warning says so and the Python implementation runs.
"""

from toolkit.compiled.switch import REFERENCE_VARIABLE, reference_path

__all__ = ["REFERENCE_VARIABLE", "reference_path"]
