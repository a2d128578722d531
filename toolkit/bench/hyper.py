r"""The cost of one control step of a hyper-redundant chain, n = 10, 20, 50, 100, at each level.

A control step is one evaluation of the controller of a shipped hyper-redundant scenario
(:mod:`toolkit.scenarios.worlds`): the tip task first and the clearance potential (with the
joint-limit potential, and the dissipation at acceleration level) in its null space, solved
by the exact priority solver, in the world's walls (the horn has 2(n − 1) of them) with the
scene's broad phase and self-contact (link pairs) on, as in the shipped scenarios. The
hierarchical QP's step (clearance and the joint bounds as constraints above the tip task,
with the watch distance d_watch of the scenario) is timed beside it at the velocity level.
Both are the fused step where it answers (the HQP's where no constraint row binds, which
is every state near the start). Every row is timed interleaved with the others in one run, on states
near the start (a seeded perturbation of q₀ and q̇), on the CPU clock of the thread.

Each row also gives its kernel: the time spent inside Pinocchio's and coal's own functions
(forward kinematics, Jacobians, placements, ``computeDistances``, the dynamics), measured
in a second pass over the same states with every function of the ``pinocchio`` and ``coal``
modules timed where it is called, by the controller's ``solve`` (the Python implementation:
the fused step of ``evaluate`` calls the same algorithms in C++, where they cannot be timed
from here). And the pairs evaluated: how many link–obstacle and link–link pairs the broad
phase handed to coal (the median over the states).

The growth exponent from n = 10 to n = 100 is

.. math:: k = \frac{\log(t_{100} / t_{10})}{\log 10}

and the bar is k ≤ 1.5 (a step whose cost grows no faster than n^1.5).
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from toolkit.bench.timing import THREAD_CPU, interleaved, median_us
from toolkit.scenarios.build import RunSetup, build
from toolkit.scenarios.schema import parse_mapping
from toolkit.simulation.threads import single_threaded_blas

#: The chain sizes and levels of the benchmark.
SIZES = (10, 20, 50, 100)
LEVELS = ("velocity", "acceleration")
#: The solvers: the priority solver at both levels, the hierarchical QP at the velocity one.
SOLVERS = ("priority", "hqp")
#: The growth bar: the cost of a step from n = 10 to n = 100 grows at most as n^BAR.
BAR = 1.5
#: Distinct states each row cycles through.
STATES = 16
#: The targets at the largest n, velocity level: the priority solver's evaluation within this
#: multiple of its kernel, and the hierarchical QP's step within this multiple of the
#: priority solver's.
KERNEL_TARGET = 2.0
HQP_TARGET = 5.0


@dataclass(frozen=True)
class HyperRecord:
    """The median cost of one control step [µs] of one world, size, level and solver.

    Attributes:
        world: The world.
        n: Links.
        level: "velocity" or "acceleration".
        obstacles: The world's walls.
        step_us: The evaluation [µs].
        solver: "priority" or "hqp".
        kernel_us: Its Pinocchio and coal calls [µs].
        obstacle_pairs: Link–obstacle pairs given to coal.
        self_pairs: Link–link pairs given to coal.
    """

    world: str
    n: int
    level: str
    obstacles: int
    step_us: float
    solver: str = "priority"
    kernel_us: float = math.nan
    obstacle_pairs: int = 0
    self_pairs: int = 0


def _setup(world: str, n: int, level: str, solver: str = "priority") -> RunSetup:
    """The run setup of a world scenario with the clearance potential (or the HQP)."""
    control: dict[str, Any] = {"level": level, "secondary": ["obstacles", "joint_limits"]}
    if solver == "hqp":
        control["solver"] = "hqp"
    else:
        control["potential"] = "clearance"
    data: dict[str, Any] = {
        "name": f"{world}{n}_{level}_{solver}",
        "world": {"kind": world, "n": n},
        "trajectory": {"duration": 1.0, "time_unit": "s"},
        "control": control,
    }
    return build(parse_mapping(data, data["name"]))


def _kernel_functions() -> list[tuple[Any, str, Callable[..., Any]]]:
    """(module, name, function) of every function of pinocchio and coal (not the classes)."""
    kind = type(pin.forwardKinematics)
    found: list[tuple[Any, str, Callable[..., Any]]] = []
    for module in (pin, coal):
        for name in dir(module):
            value = getattr(module, name, None)
            if value is not None and type(value) is kind:
                found.append((module, name, value))
    return found


@contextmanager
def _timed_kernels(spent: list[float]) -> Iterator[None]:
    """Every pinocchio and coal function timed on the thread's CPU clock into ``spent[0]``.

    The modules' attributes are replaced for the block (the toolkit calls them through
    the modules, ``pin.computeDistances(...)``) and restored after it.
    """
    functions = _kernel_functions()

    def timed(function: Callable[..., Any]) -> Callable[..., Any]:
        def call(*args: Any, **kwargs: Any) -> Any:
            start = time.thread_time()
            try:
                return function(*args, **kwargs)
            finally:
                spent[0] += time.thread_time() - start

        return call

    try:
        for module, name, function in functions:
            setattr(module, name, timed(function))
        yield
    finally:
        for module, name, function in functions:
            setattr(module, name, function)


def bench_hyper(
    repeat: int = 30,
    world: str = "horn",
    sizes: Sequence[int] = SIZES,
    solvers: Sequence[str] = SOLVERS,
) -> list[HyperRecord]:
    """Time one control step per size, level and solver, all interleaved in one run.

    Args:
        repeat: Timed steps per row.
        world: The world (one of :data:`toolkit.scenarios.worlds.WORLDS`).
        sizes: The chain sizes.
        solvers: "priority" (both levels) and "hqp" (velocity level).

    Returns:
        One record per (n, level, solver).
    """
    rng = np.random.default_rng(0)
    calls: dict[tuple[int, str, str], Callable[[int], object]] = {}
    solves: dict[tuple[int, str, str], Callable[[int], object]] = {}
    setups: dict[tuple[int, str, str], RunSetup] = {}
    for n in sizes:
        q = rng.normal(0.0, 0.2 / n, (STATES, n))
        qd = rng.normal(0.0, 0.05, (STATES, n))
        for solver in solvers:
            for level in LEVELS if solver == "priority" else ("velocity",):
                setup = _setup(world, n, level, solver)
                states = setup.q0 + q
                controller = setup.controller
                rates = None if level == "velocity" else qd

                def call(k: int, c: Any = controller, q: Any = states, qd: Any = rates) -> object:
                    i = k % STATES
                    return c.evaluate(0.3, q[i]) if qd is None else c.evaluate(0.3, q[i], qd[i])

                def solved(k: int, c: Any = controller, q: Any = states, qd: Any = rates) -> object:
                    i = k % STATES
                    return c.solve(0.3, q[i]) if qd is None else c.solve(0.3, q[i], qd[i])

                calls[(n, level, solver)] = call
                solves[(n, level, solver)] = solved
                setups[(n, level, solver)] = setup
    with single_threaded_blas():
        times = interleaved(calls, repeat, THREAD_CPU, warmup=2)
        kernels, pairs = _kernels(solves, setups, repeat)
    return [
        HyperRecord(
            world,
            n,
            level,
            len(setups[(n, level, solver)].obstacles),
            median_us(times[(n, level, solver)]),
            solver,
            kernels[(n, level, solver)],
            *pairs[(n, level, solver)],
        )
        for (n, level, solver) in calls
    ]


def _kernels(
    calls: dict[tuple[int, str, str], Callable[[int], object]],
    setups: dict[tuple[int, str, str], RunSetup],
    repeat: int,
) -> tuple[dict[tuple[int, str, str], float], dict[tuple[int, str, str], tuple[int, int]]]:
    """The median kernel [µs] and the median pairs given to coal, per row (second pass).

    ``calls`` are the rows' ``solve`` at the same states: the Python implementation, which
    makes its Pinocchio and coal calls through their Python functions, so that they can
    be timed; the fused step makes the same algorithms' calls in C++, on the pairs its own
    exact skip leaves (fewer than the broad phase hands to coal: a self pair whose bounding
    circles are d₀ apart is not asked for). Interleaved as the first pass is (sample k of
    every row, then k + 1).
    """
    inside: dict[tuple[int, str, str], list[float]] = {key: [] for key in calls}
    counts: dict[tuple[int, str, str], list[tuple[int, int]]] = {key: [] for key in calls}
    spent = [0.0]
    with _timed_kernels(spent):
        for k in range(repeat):
            for key, call in calls.items():
                spent[0] = 0.0
                call(k)
                inside[key].append(spent[0])
                counts[key].append(setups[key].scene.last_pairs)
    kernels = {key: median_us(values) for key, values in inside.items()}
    pairs = {
        key: (
            int(statistics.median(c[0] for c in values)),
            int(statistics.median(c[1] for c in values)),
        )
        for key, values in counts.items()
    }
    return kernels, pairs


def growth_exponents(records: Sequence[HyperRecord]) -> dict[str, float]:
    """K = log(t_largest / t_smallest) / log(n_largest / n_smallest), per level (priority)."""
    exponents = {}
    for level in LEVELS:
        rows = sorted(
            (r for r in records if r.level == level and r.solver == "priority"), key=lambda r: r.n
        )
        if len(rows) >= 2:
            first, last = rows[0], rows[-1]
            exponents[level] = math.log(last.step_us / first.step_us) / math.log(last.n / first.n)
    return exponents


def targets(records: Sequence[HyperRecord]) -> dict[str, float]:
    """At the largest n, velocity level: evaluation / kernel (priority), HQP / priority."""
    if not records:
        return {}
    largest = max(r.n for r in records)
    rows = {(r.level, r.solver): r for r in records if r.n == largest}
    found = {}
    priority = rows.get(("velocity", "priority"))
    if priority is not None and priority.kernel_us > 0.0:
        found["evaluation / kernel"] = priority.step_us / priority.kernel_us
    hqp = rows.get(("velocity", "hqp"))
    if priority is not None and hqp is not None:
        found["hqp / priority"] = hqp.step_us / priority.step_us
    return found


def format_hyper(records: Sequence[HyperRecord]) -> str:
    """The table, the ratios to the smallest n, the growth exponents and the targets."""
    lines = [
        f"{'world':<12}{'n':>5}{'walls':>7}  {'level':<14}{'solver':<10}{'step [µs]':>12}"
        f"{'kernel [µs]':>13}{'step/kernel':>13}{'pairs':>8}{'self':>7}{'ratio':>9}"
    ]
    smallest: dict[tuple[str, str], HyperRecord] = {}
    for r in sorted(records, key=lambda r: -r.n):
        smallest[(r.level, r.solver)] = r
    for r in sorted(records, key=lambda r: (r.solver != "priority", r.level, r.n)):
        ratio = r.step_us / smallest[(r.level, r.solver)].step_us
        share = r.step_us / r.kernel_us if r.kernel_us > 0.0 else math.nan
        lines.append(
            f"{r.world:<12}{r.n:>5}{r.obstacles:>7}  {r.level:<14}{r.solver:<10}"
            f"{r.step_us:>12.0f}{r.kernel_us:>13.0f}{share:>13.2f}{r.obstacle_pairs:>8}"
            f"{r.self_pairs:>7}{ratio:>9.2f}"
        )
    for level, k in growth_exponents(records).items():
        verdict = "within" if k <= BAR else "ABOVE"
        lines.append(f"growth {level:<13} k = {k:.2f}  ({verdict} the bar n^{BAR})")
    bars = {"evaluation / kernel": KERNEL_TARGET, "hqp / priority": HQP_TARGET}
    for name, value in targets(records).items():
        verdict = "within" if value <= bars[name] else "ABOVE"
        lines.append(f"target {name:<19} {value:.2f}  ({verdict} the bar {bars[name]:g})")
    return "\n".join(lines)
