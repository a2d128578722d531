"""How long a run will take, estimated before it starts, and the cap that refuses long ones.

A fixed-step RK4 run records ``samples`` intervals of ⌈duration / (samples · dt)⌉ steps each,
so it takes ⌈duration / dt⌉ steps, and at least ``samples``; an adaptive one at least that
many (dt is its largest step). Each step costs about :data:`SECONDS_PER_STEP`, plus
:data:`SECONDS_PER_PAIR` for every obstacle-link pair beyond :data:`PAIRS_IN_STEP`. A run
whose cost exceeds that of :data:`DEFAULT_MAX_STEPS` plain steps is refused before anything
is built unless the caller raises the cap (``run --max-steps N``), and never above the
simulator's own :data:`~toolkit.simulation.simulator.MAX_STEPS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from toolkit.errors import InputError, StepLimitError
from toolkit.scenarios.schema import Scenario
from toolkit.simulation.simulator import MAX_STEPS

#: Steps a run may take unless asked for more: 50× the longest shipped scenario (10⁴ steps),
#: about 40 min at :data:`SECONDS_PER_STEP`.
DEFAULT_MAX_STEPS = 500_000

#: Wall time of one RK4 step [s] (four controller evaluations, the step's checks and its
#: record). Measured with ``run … --quiet`` (``wall_time_s / steps`` of ``metrics.json``) on
#: the shipped scenarios on a shared 2-core machine: 3.4 ms (fig5_2, fig5_14b), 4.3 ms
#: (fig5_5), 7.5 ms (fig5_12, 7 links, clearance); rounded to 5 ms. An estimate, not a promise.
SECONDS_PER_STEP = 5e-3

#: Obstacle-link pairs whose distances :data:`SECONDS_PER_STEP` already includes (the
#: shipped scenarios have at most 3 obstacles and 7 links).
PAIRS_IN_STEP = 24

#: Wall time of one obstacle-link pair in one step beyond :data:`PAIRS_IN_STEP` [s]: the
#: distance and its gradient at four RK4 stages. Measured on the 3-link fig5_5 with 3 to 103
#: circles on the same shared machine: 0.03 ms (thesis potential) to 0.1 ms (clearance);
#: the larger is used.
SECONDS_PER_PAIR = 1e-4


def duration_text(seconds: float) -> str:
    """A duration as one short phrase: ``"forever"``, ``"2.5 min"``, ``"0.3 s"``."""
    if not math.isfinite(seconds):
        return "forever"
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.2g} {unit}"
    return f"{seconds:.2g} s"


@dataclass(frozen=True)
class StepEstimate:
    """The steps a run will take and its wall time, estimated before it starts.

    Attributes:
        steps: Integration steps (``inf`` when it overflows); a lower bound when adaptive.
        seconds: ``steps`` × the cost of one step [s].
        adaptive: Whether the integrator is adaptive (``steps`` is then a lower bound).
        pairs: Obstacle-link pairs whose distances every step computes.
    """

    steps: float
    seconds: float
    adaptive: bool
    pairs: int = 0

    @property
    def work(self) -> float:
        """The cost in plain steps (``seconds / SECONDS_PER_STEP``): what the cap bounds."""
        return self.seconds / SECONDS_PER_STEP

    def describe(self) -> str:
        """One phrase: ``"2000 steps, about 10 s"``."""
        count = f"{self.steps:.0f}" if self.steps < 1e15 else f"{self.steps:.3g}"
        least = "at least " if self.adaptive else ""
        pairs = f" with {self.pairs} obstacle-link pairs" if self.pairs > PAIRS_IN_STEP else ""
        return f"{least}{count} steps{pairs}, about {least}{duration_text(self.seconds)}"


def seconds_per_step(pairs: int = 0) -> float:
    """The estimated wall time of one step with ``pairs`` obstacle-link pairs [s]."""
    return SECONDS_PER_STEP + SECONDS_PER_PAIR * max(0, pairs - PAIRS_IN_STEP)


def _links(scenario: Scenario) -> int:
    """Moving links of the arm: one per entry of ``[arm].q0_deg`` (the build checks it)."""
    return len(scenario.arm.get("q0_deg", ())) or 1


def estimate(scenario: Scenario) -> StepEstimate:
    """Estimate the steps and the wall time of a run of ``scenario``.

    The steps are those the simulator takes: ``samples`` intervals, each of
    ⌈duration / (samples · dt)⌉ steps (at least one).
    """
    duration, dt = scenario.trajectory["duration"], scenario.sim["dt"]
    samples = int(scenario.sim.get("samples", 1))
    ratio = duration / samples / dt  # inf when it overflows
    if math.isfinite(ratio):
        steps = float(samples * max(1, math.ceil(ratio - 1e-9)))
    else:
        steps = math.inf
    pairs = len(scenario.obstacles) * _links(scenario)
    return StepEstimate(
        steps,
        steps * seconds_per_step(pairs),
        scenario.sim["integrator"] == "adaptive",
        pairs,
    )


def check_cap(max_steps: int | None = None) -> int:
    """The step cap in force: ``max_steps``, checked, or :data:`DEFAULT_MAX_STEPS`.

    Raises:
        InputError: ``max_steps`` is not a whole number in [1, MAX_STEPS].
    """
    if max_steps is not None and (
        isinstance(max_steps, bool) or not isinstance(max_steps, int) or not 1 <= max_steps
    ):
        raise InputError(f"--max-steps must be a whole number >= 1, got {max_steps!r}")
    if max_steps is not None and max_steps > MAX_STEPS:
        raise InputError(f"--max-steps must be at most {MAX_STEPS} (the simulator's limit)")
    return DEFAULT_MAX_STEPS if max_steps is None else max_steps


def check_steps(scenario: Scenario, max_steps: int | None = None) -> StepEstimate:
    """The estimate of a run, refused when it exceeds the cap.

    Args:
        scenario: The checked scenario.
        max_steps: The cap (default :data:`DEFAULT_MAX_STEPS`), at most ``MAX_STEPS``; it
            bounds the cost in plain steps (:attr:`StepEstimate.work`), so many obstacles
            count as more steps.

    Raises:
        InputError: ``max_steps`` is not a whole number in [1, MAX_STEPS].
        StepLimitError: The run would take more steps (or cost more) than the cap.
    """
    cap = check_cap(max_steps)
    found = estimate(scenario)
    work = found.work
    if found.steps > MAX_STEPS or work > cap:
        samples = scenario.sim.get("samples")
        where = (
            f"{scenario.source}: [trajectory].duration = {scenario.trajectory['duration']!r} "
            f"with [sim].dt = {scenario.sim['dt']!r}"
        )
        if samples is not None and samples == found.steps:  # one step per sample
            where += f", [sim].samples = {samples}"
        if found.pairs > PAIRS_IN_STEP:
            where += f", {len(scenario.obstacles)} obstacles"
        if found.steps > MAX_STEPS:
            advice = f"the simulator takes at most {MAX_STEPS}: use a larger dt"
        elif math.ceil(work) > MAX_STEPS:
            advice = "use a larger dt, fewer samples or fewer obstacles"
        else:
            advice = (
                f"pass --max-steps {math.ceil(work)} to run it anyway, or use a larger dt"
                + (", fewer samples" if samples == found.steps else "")
                + (" or fewer obstacles" if found.pairs > PAIRS_IN_STEP else "")
            )
        per_step = seconds_per_step(found.pairs)
        raise StepLimitError(
            f"{where} is {found.describe()} at {per_step * 1e3:.2g} ms per step; "
            f"more than the cap of {cap} steps ({advice})",
            found.steps,
            found.seconds,
            cap,
        )
    return found


__all__ = [
    "DEFAULT_MAX_STEPS",
    "PAIRS_IN_STEP",
    "SECONDS_PER_PAIR",
    "SECONDS_PER_STEP",
    "StepEstimate",
    "check_cap",
    "check_steps",
    "duration_text",
    "estimate",
    "seconds_per_step",
]
