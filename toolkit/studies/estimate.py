"""What a sweep will cost, estimated before it runs, and the cap that refuses huge ones.

Each variant's steps and CPU time come from :func:`toolkit.scenarios.budget.estimate` (the
same estimate ``run`` gives before it starts: steps, and the cost of a step with that many
obstacle–link pairs); a sweep adds those of the variants it has still to run and divides
the wall time among its workers. A sweep above
:data:`DEFAULT_MAX_TOTAL_STEPS` steps in all is refused before anything runs, unless the
caller raises the cap (``sweep --max-total-steps N``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from toolkit.scenarios.budget import DEFAULT_MAX_STEPS, duration_text, estimate
from toolkit.scenarios.schema import Scenario
from toolkit.studies.spec import SweepError
from toolkit.studies.variants import Variant

#: Steps a sweep may take in all unless asked for more: 20 runs at ``run``'s own cap,
#: about 14 h of CPU at :data:`~toolkit.scenarios.budget.SECONDS_PER_STEP` each.
DEFAULT_MAX_TOTAL_STEPS = 20 * DEFAULT_MAX_STEPS


@dataclass(frozen=True)
class SweepEstimate:
    """The cost of the variants a sweep has still to run, estimated before it starts.

    Attributes:
        variants: Every variant of the sweep.
        to_run: Variants without a result yet (the ones this call runs).
        steps: Their steps in all (lower bounds for adaptive integrators).
        cpu_s: The variants' estimated CPU time, added up [s].
        workers: Worker processes the wall time is shared among.
    """

    variants: int
    to_run: int
    steps: float
    cpu_s: float
    workers: int

    @property
    def wall_s(self) -> float:
        """The estimated wall time [s] on :attr:`workers` workers."""
        return self.cpu_s / max(self.workers, 1)

    def describe(self) -> str:
        """One line: ``"40 variants, 12 to run: 2.4e+04 steps, about 2 min of CPU (…)"``."""
        return (
            f"{self.variants} variants, {self.to_run} to run: {self.steps:.3g} steps, about "
            f"{duration_text(self.cpu_s)} of CPU ({duration_text(self.wall_s)} on {self.workers} "
            "worker(s))"
        )


def estimate_sweep(
    variants: Sequence[Variant], todo: Mapping[str, Scenario], workers: int
) -> SweepEstimate:
    """The estimate of running ``todo`` (identity → scenario) of ``variants``."""
    each = [estimate(scenario) for scenario in todo.values()]
    steps = sum(e.steps for e in each)
    return SweepEstimate(len(variants), len(todo), steps, sum(e.seconds for e in each), workers)


def check_total(plan: SweepEstimate, max_total_steps: int | None = None) -> None:
    """Refuse a sweep whose variants to run exceed the cap on steps in all.

    Raises:
        SweepError: ``max_total_steps`` is not a whole number >= 1, or the sweep exceeds it.
    """
    if max_total_steps is not None and (
        isinstance(max_total_steps, bool)
        or not isinstance(max_total_steps, int)
        or max_total_steps < 1
    ):
        raise SweepError(f"--max-total-steps must be a whole number >= 1, got {max_total_steps!r}")
    cap = DEFAULT_MAX_TOTAL_STEPS if max_total_steps is None else max_total_steps
    if plan.steps > cap:
        raise SweepError(
            f"the sweep is {plan.describe()}; more than the cap of {cap} steps in all "
            f"(pass --max-total-steps {plan.steps:.0f} to run it anyway, or sweep fewer or "
            "coarser variants); nothing was run"
        )


__all__ = ["DEFAULT_MAX_TOTAL_STEPS", "SweepEstimate", "check_total", "estimate_sweep"]
