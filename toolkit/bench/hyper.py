r"""The cost of one control step of a hyper-redundant chain, n = 10, 20, 50, 100, at each level.

A control step is one evaluation of the controller of a shipped hyper-redundant scenario
(:mod:`toolkit.scenarios.worlds`): the tip task first and the clearance potential (with the
joint-limit potential, and the dissipation at acceleration level) in its null space, solved
by the exact priority solver, in the world's walls (the horn has 2(n − 1) of them) with the
scene's broad phase. Every (n, level) is timed interleaved with the others in one run, on
states near the start (a seeded perturbation of q₀ and q̇), on the CPU clock of the thread.
The growth exponent from n = 10 to n = 100 is

.. math:: k = \frac{\log(t_{100} / t_{10})}{\log 10}

and the bar is k ≤ 1.5 (a step whose cost grows no faster than n^1.5).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from toolkit.bench.timing import THREAD_CPU, interleaved, median_us
from toolkit.scenarios.build import RunSetup, build
from toolkit.scenarios.schema import parse_mapping
from toolkit.simulation.threads import single_threaded_blas

#: The chain sizes and levels of the benchmark.
SIZES = (10, 20, 50, 100)
LEVELS = ("velocity", "acceleration")
#: The growth bar: the cost of a step from n = 10 to n = 100 grows at most as n^BAR.
BAR = 1.5
#: Distinct states each row cycles through.
STATES = 16


@dataclass(frozen=True)
class HyperRecord:
    """The median cost of one control step [µs] of one world, size and level."""

    world: str
    n: int
    level: str
    obstacles: int
    step_us: float


def _setup(world: str, n: int, level: str) -> RunSetup:
    """The run setup of a world scenario with the clearance potential at ``level``."""
    data: dict[str, Any] = {
        "name": f"{world}{n}_{level}",
        "world": {"kind": world, "n": n},
        "trajectory": {"duration": 1.0, "time_unit": "s"},
        "control": {
            "level": level,
            "secondary": ["obstacles", "joint_limits"],
            "potential": "clearance",
        },
    }
    return build(parse_mapping(data, data["name"]))


def bench_hyper(
    repeat: int = 30, world: str = "horn", sizes: Sequence[int] = SIZES
) -> list[HyperRecord]:
    """Time one control step per size and level, all interleaved in one run.

    Args:
        repeat: Timed steps per row.
        world: The world (one of :data:`toolkit.scenarios.worlds.WORLDS`).
        sizes: The chain sizes.

    Returns:
        One record per (n, level).
    """
    rng = np.random.default_rng(0)
    calls: dict[tuple[int, str], Any] = {}
    meta: dict[tuple[int, str], int] = {}
    for n in sizes:
        for level in LEVELS:
            setup = _setup(world, n, level)
            q = setup.q0 + rng.normal(0.0, 0.2 / n, (STATES, n))
            qd = rng.normal(0.0, 0.05, (STATES, n))
            controller = setup.controller
            rates = None if level == "velocity" else qd

            def call(k: int, c: Any = controller, q: Any = q, qd: Any = rates) -> object:
                i = k % STATES
                return c.evaluate(0.3, q[i]) if qd is None else c.evaluate(0.3, q[i], qd[i])

            calls[(n, level)] = call
            meta[(n, level)] = len(setup.obstacles)
    with single_threaded_blas():
        times = interleaved(calls, repeat, THREAD_CPU, warmup=2)
    return [
        HyperRecord(world, n, level, meta[(n, level)], median_us(times[(n, level)]))
        for (n, level) in calls
    ]


def growth_exponents(records: Sequence[HyperRecord]) -> dict[str, float]:
    """K = log(t_largest / t_smallest) / log(n_largest / n_smallest), per level."""
    exponents = {}
    for level in LEVELS:
        rows = sorted((r for r in records if r.level == level), key=lambda r: r.n)
        if len(rows) >= 2:
            first, last = rows[0], rows[-1]
            exponents[level] = math.log(last.step_us / first.step_us) / math.log(last.n / first.n)
    return exponents


def format_hyper(records: Sequence[HyperRecord]) -> str:
    """The table, the ratios to the smallest n and the growth exponents against the bar."""
    lines = [f"{'world':<12}{'n':>5}{'walls':>7}  {'level':<14}{'step [µs]':>12}{'ratio':>9}"]
    smallest = {r.level: r for r in sorted(records, key=lambda r: -r.n)}
    for r in sorted(records, key=lambda r: (r.level, r.n)):
        ratio = r.step_us / smallest[r.level].step_us
        lines.append(
            f"{r.world:<12}{r.n:>5}{r.obstacles:>7}  {r.level:<14}{r.step_us:>12.0f}{ratio:>9.2f}"
        )
    for level, k in growth_exponents(records).items():
        verdict = "within" if k <= BAR else "ABOVE"
        lines.append(f"growth {level:<13} k = {k:.2f}  ({verdict} the bar n^{BAR})")
    return "\n".join(lines)
