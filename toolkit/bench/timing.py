"""The one way the benchmarks time calls: interleaved, on a chosen clock, medians reported.

Calls that are compared are timed in turn, call by call, in the same loop
(:func:`interleaved`), so that a busy machine slows them alike and their ratio stays
comparable; each sample is one call, timed on its own. The clock is the wall clock
(:func:`time.perf_counter`) or the CPU time of the calling thread (:func:`time.thread_time`:
what other processes take of the core is not counted). Medians, not means: a call
pre-empted by another process is an outlier, not a cost.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Hashable, Mapping, Sequence
from typing import TypeVar

#: A call of a benchmark: its argument is the sample index k = 0, 1, … (to cycle states).
Call = Callable[[int], object]

_K = TypeVar("_K", bound=Hashable)

#: The wall clock [s].
WALL = time.perf_counter
#: The CPU time of the calling thread [s].
THREAD_CPU = time.thread_time


def interleaved(
    calls: Mapping[_K, Call],
    repeat: int,
    clock: Callable[[], float] = WALL,
    warmup: int = 0,
) -> dict[_K, list[float]]:
    """Seconds per call of every call, timed in turn on the same sample index.

    Sample k calls each of ``calls`` with k, in the mapping's order, each timed apart.

    Args:
        calls: The calls to compare, by name.
        repeat: Number of samples of each.
        clock: :data:`WALL` or :data:`THREAD_CPU`.
        warmup: Untimed rounds first (k = 0 … warmup − 1), for caches and lazy imports.

    Returns:
        For each name, ``repeat`` durations [s] (the clock's unit).
    """
    for k in range(warmup):
        for call in calls.values():
            call(k)
    times: dict[_K, list[float]] = {name: [] for name in calls}
    for k in range(repeat):
        for name, call in calls.items():
            start = clock()
            call(k)
            times[name].append(clock() - start)
    return times


def median_us(times: Sequence[float]) -> float:
    """The median of durations in seconds, in microseconds [µs]."""
    return 1e6 * statistics.median(times)


def median_call_us(
    call: Call, repeat: int, clock: Callable[[], float] = THREAD_CPU, warmup: int = 20
) -> float:
    """The median time of one call [µs], after ``min(warmup, repeat)`` untimed calls.

    Args:
        call: Called with k = 0, 1, … (the warm-up calls too).
        repeat: Timed calls.
        clock: :data:`THREAD_CPU` (default) or :data:`WALL`.
        warmup: Untimed calls first, at most ``repeat``.

    Returns:
        The median [µs].
    """
    return median_us(interleaved({"call": call}, repeat, clock, warmup=min(warmup, repeat))["call"])
