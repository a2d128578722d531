"""How long a run will take, estimated before it starts, and the cap that refuses long ones.

A fixed-step RK4 run takes ⌈duration / dt⌉ steps; an adaptive one at least that many (dt is
its largest step). Each step costs about :data:`SECONDS_PER_STEP`; a run above
:data:`DEFAULT_MAX_STEPS` steps is refused before anything is built unless the caller
raises the cap (``run --max-steps N``), and never above the simulator's own
:data:`~toolkit.simulation.simulator.MAX_STEPS`.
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


def _duration_text(seconds: float) -> str:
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
        steps: ⌈duration / dt⌉ (``inf`` when it overflows); a lower bound when adaptive.
        seconds: ``steps × SECONDS_PER_STEP`` [s].
        adaptive: Whether the integrator is adaptive (``steps`` is then a lower bound).
    """

    steps: float
    seconds: float
    adaptive: bool

    def describe(self) -> str:
        """One phrase: ``"2000 steps, about 10 s"``."""
        count = f"{self.steps:.0f}" if self.steps < 1e15 else f"{self.steps:.3g}"
        least = "at least " if self.adaptive else ""
        return f"{least}{count} steps, about {least}{_duration_text(self.seconds)}"


def estimate(scenario: Scenario) -> StepEstimate:
    """Estimate the steps and the wall time of a run of ``scenario``."""
    ratio = scenario.trajectory["duration"] / scenario.sim["dt"]  # inf when it overflows
    steps = float(math.ceil(ratio - 1e-9)) if math.isfinite(ratio) else math.inf
    return StepEstimate(steps, steps * SECONDS_PER_STEP, scenario.sim["integrator"] == "adaptive")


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
        max_steps: The cap (default :data:`DEFAULT_MAX_STEPS`), at most ``MAX_STEPS``.

    Raises:
        InputError: ``max_steps`` is not a whole number in [1, MAX_STEPS].
        StepLimitError: The run would take more steps than the cap.
    """
    cap = check_cap(max_steps)
    found = estimate(scenario)
    if found.steps > cap:
        where = (
            f"{scenario.source}: [trajectory].duration = {scenario.trajectory['duration']!r} "
            f"with [sim].dt = {scenario.sim['dt']!r}"
        )
        if found.steps > MAX_STEPS:
            advice = f"the simulator takes at most {MAX_STEPS}: use a larger dt"
        else:
            advice = f"pass --max-steps {found.steps:.0f} to run it anyway, or use a larger dt"
        raise StepLimitError(
            f"{where} is {found.describe()} at {SECONDS_PER_STEP * 1e3:.0f} ms per step; "
            f"more than the cap of {cap} steps ({advice})",
            found.steps,
            found.seconds,
            cap,
        )
    return found


__all__ = [
    "DEFAULT_MAX_STEPS",
    "SECONDS_PER_STEP",
    "StepEstimate",
    "check_cap",
    "check_steps",
    "estimate",
]
