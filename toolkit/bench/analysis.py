"""Batched closed-form kinematics beside a Python loop over :meth:`Configuration.update`.

The job: tip position, tip Jacobian, Yoshikawa's w and σ_min of N = 10⁵ random
configurations (the inputs of a workspace map). Batched:
:func:`~toolkit.analysis.batch.batch_kinematics` on the whole (N, n) array. Loop: per
state ``Configuration.update(q)`` (Pinocchio forward kinematics and joint Jacobians), then
``tip_position``, ``tip_jacobian``, ``manipulability`` and σ_min (numpy's SVD of the 2 × n
J, as :func:`~toolkit.analysis.measures.min_singular_value` does); and the same loop
without σ_min (tip, J and w: what :class:`Configuration` caches), the cheaper comparison.

The loop is timed on its first ``loop_states`` states and scaled to N (its cost per state
does not depend on N); the two are timed in turn in the same rounds
(:func:`~toolkit.bench.timing.interleaved`) on the CPU clock of the calling thread, with
BLAS held to one thread: all the work of both runs in that thread, the batch gets no more
cores than the loop, and what other processes take of the core is not counted. The
medians over the rounds are reported with their ratio. Run
``python -m toolkit bench --analysis [--arms …] [--json]``; nothing here is timed in the
tests.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from toolkit.analysis.batch import PlanarChainGeometry, batch_kinematics
from toolkit.bench.evaluation import arm_model
from toolkit.bench.timing import THREAD_CPU, interleaved
from toolkit.errors import InputError
from toolkit.kinematics.configuration import Configuration

#: Arms timed by default: the smallest and largest presets and a hyper-redundant arm.
DEFAULT_ARMS = ("arm3", "arm7", "planar20")
#: Configurations of the job.
STATES = 100_000


@dataclass(frozen=True)
class AnalysisBenchRow:
    """One arm: the batched job and the loop, medians over the rounds [s].

    Attributes:
        arm: Preset or ``planar<n>``.
        dof: n.
        states: N.
        loop_states: States the loop was timed on (scaled to N).
        batch_s: The batch over all N states [s of CPU time].
        loop_s: The loop, scaled to N states [s of CPU time].
        ratio: loop_s / batch_s.
        loop_without_sigma_s: The loop without σ_min, scaled to N [s of CPU time].
        ratio_without_sigma: loop_without_sigma_s / batch_s.
        rounds: Timed rounds.
    """

    arm: str
    dof: int
    states: int
    loop_states: int
    batch_s: float
    loop_s: float
    ratio: float
    loop_without_sigma_s: float
    ratio_without_sigma: float
    rounds: int

    def as_dict(self) -> dict[str, object]:
        """JSON-ready."""
        return asdict(self)


def bench_arm(
    arm: str, states: int = STATES, loop_states: int = 2_000, rounds: int = 3, seed: int = 0
) -> AnalysisBenchRow:
    """Time the batch over ``states`` configurations and the loop over ``loop_states``.

    Raises:
        InputError: An unknown arm, or counts that are not positive.
    """
    if states < 1 or rounds < 1 or not 1 <= loop_states <= states:
        raise InputError("need states ≥ 1, rounds ≥ 1 and 1 ≤ loop_states ≤ states")
    model = arm_model(arm)
    rng = np.random.default_rng(seed)
    Q = np.array([model.random_configuration(rng) for _ in range(states)])
    geometry = PlanarChainGeometry.from_model(model)
    state = Configuration(model, Q[0])
    sink = np.empty((loop_states, 4))
    svd = np.linalg.svd

    def batch(_: int) -> object:
        return batch_kinematics(geometry, Q)

    def loop(_: int) -> object:
        for k in range(loop_states):
            state.update(Q[k])
            tip = state.tip_position
            J = state.tip_jacobian
            sink[k] = (tip[0], J[0, 0], state.manipulability, svd(J, compute_uv=False)[-1])
        return sink

    def loop_without_sigma(_: int) -> object:
        for k in range(loop_states):
            state.update(Q[k])
            tip = state.tip_position
            J = state.tip_jacobian
            sink[k, :3] = (tip[0], J[0, 0], state.manipulability)
        return sink

    with threadpool_limits(1):
        calls = {"batch": batch, "loop": loop, "loop without σ_min": loop_without_sigma}
        times = interleaved(calls, rounds, THREAD_CPU, warmup=1)
    batch_s = float(np.median(times["batch"]))
    loop_s = float(np.median(times["loop"])) * states / loop_states
    without_s = float(np.median(times["loop without σ_min"])) * states / loop_states
    return AnalysisBenchRow(
        arm=arm,
        dof=model.dof,
        states=states,
        loop_states=loop_states,
        batch_s=batch_s,
        loop_s=loop_s,
        ratio=loop_s / batch_s,
        loop_without_sigma_s=without_s,
        ratio_without_sigma=without_s / batch_s,
        rounds=rounds,
    )


def bench_analysis(
    arms: Sequence[str] = DEFAULT_ARMS, states: int = STATES, rounds: int = 3
) -> list[AnalysisBenchRow]:
    """:func:`bench_arm` for every arm."""
    return [bench_arm(arm, states, min(2_000, states), rounds) for arm in arms]


def print_bench(arms: Sequence[str], as_json: bool, rounds: int = 3) -> int:
    """Run :func:`bench_analysis` and print its table (or JSON)."""
    rows = bench_analysis(arms, rounds=rounds)
    if as_json:
        print(json.dumps([r.as_dict() for r in rows], indent=2))
        return 0
    print(
        f"{'arm':<10}{'n':>4}{'N':>9}{'batch [s]':>11}{'loop [s]':>10}"
        f"{'(timed on)':>12}{'loop/batch':>12}{'without σ_min':>15}"
    )
    for r in rows:
        print(
            f"{r.arm:<10}{r.dof:>4}{r.states:>9}{r.batch_s:>11.3f}{r.loop_s:>10.2f}"
            f"{r.loop_states:>12}{r.ratio:>12.1f}{r.ratio_without_sigma:>15.1f}"
        )
    print(
        f"\nmedians of {rows[0].rounds if rows else 0} interleaved rounds (CPU time of the thread, "
        "one BLAS thread); the loop is timed on its first states and scaled to N"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(print_bench(DEFAULT_ARMS, as_json=False))
