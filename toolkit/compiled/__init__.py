"""The compiled control step: the fused C++ step, and C kernels behind the Python interfaces.

The fused step (:mod:`toolkit.compiled.fused`, the extension ``_fused_step`` on Pinocchio's
and coal's own C++) evaluates the thesis's controller in one call; which controllers it
covers is decided by :mod:`toolkit.simulation.fused_plan`. Everything else runs the C
kernels below and numpy.

The kernels (the extension ``toolkit.compiled._step_kernels``, source
``toolkit/compiled/step_kernels.c``, signatures in ``_step_kernels.pyi``) fuse the per-step
arithmetic that the numpy reference does in many small array operations: the planar point
Jacobians and midpoints, the thesis's obstacle potential, the clearance gradient, the
manipulability gradient, the joint-limit barrier and the two-level priority solve. The
objects that use them (:class:`~toolkit.kinematics.Configuration`, the potentials, the
collision scene, :class:`~toolkit.solver.PrioritySolver`) keep their numpy code as the
reference path, which the tests hold the compiled one to (1e-10,
``tests/compiled/test_kernels.py``).

Whether the compiled path is used is decided per call by :func:`kernels`: it returns the
kernel module, or ``None`` inside :func:`reference_path` or when the environment variable
``TOOLKIT_REFERENCE_PATH`` is ``1``. The extension is imported on the first call that asks
for the kernels (it loads in about a millisecond). It is built by ``pip install`` (so by
``make setup``) with the platform's C compiler against numpy's headers (``setup.py``). An
extension built from older source (one that lacks a kernel of :data:`~switch.KERNELS` or
has another :data:`~switch.ABI`) is not used: one warning says so and the numpy path runs.

A kernel refuses an array in the other byte order (TypeError) instead of reading it: every
array is normalised where it enters the library (:mod:`toolkit.arrays`).
"""

from toolkit.compiled.switch import REFERENCE_VARIABLE, kernels, reference_path

__all__ = ["REFERENCE_VARIABLE", "kernels", "reference_path"]
