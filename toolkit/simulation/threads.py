"""BLAS on one thread while a control loop runs.

The matrices of one evaluation are small (n × n with n up to a few hundred): a threaded
BLAS spends more on waking and synchronising its threads than on the arithmetic, and on a
busy machine far more (at n = 60, 278 ms per evaluation with OpenBLAS's default threads
against 4.7 ms on one thread, before the evaluation avoided n × n SVDs). Limits apply
through threadpoolctl, only for the duration of the ``with`` block, and touch no
environment variable (OPENBLAS_CORETYPE and the like stay as the machine sets them).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from threadpoolctl import threadpool_limits


@contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Limit BLAS to one thread inside the block (restored afterwards)."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield
