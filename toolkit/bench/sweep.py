"""The sweep engine's overhead per variant and its speed-up: ``bench --sweep``, ``sweep --bench``.

A fixed sweep (Fig. 5.5's arm, eight gains k_o, a coarser step than the shipped file: 250
steps a variant) is run three ways:

1. one by one in this process (:func:`~toolkit.studies.evaluate.run_variant` called in a
   loop): the reference time of the variants themselves;
2. on an embedded cluster of one worker process;
3. on an embedded cluster of two worker processes.

The engine's overhead per variant is (wall time of the sweep on one worker − the variants'
own run time measured inside the worker) / variants, given as a fraction of the mean run
time of a variant. The speed-up is the wall time on one worker over that on two. Cluster
start-up (worker processes importing the toolkit) is timed apart and not counted: it is paid
once per sweep, not per variant. Wall-clock numbers: they vary with the machine's load.
"""

from __future__ import annotations

import importlib
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from toolkit.studies.engine import open_client, run_sweep
from toolkit.studies.evaluate import run_variant
from toolkit.studies.spec import SweepSpec, parse_sweep
from toolkit.studies.table import Journal
from toolkit.studies.variants import resolve

#: The benchmark's sweep (a shipped scenario, a coarser step, eight gains).
BENCH_SWEEP = """
name = "bench"
scenario = "fig5_5"
[set]
"sim.dt" = 0.004
[[axis]]
key = "control.k_o"
logspace = [0, 3, 8]
"""


@dataclass(frozen=True)
class BenchResult:
    """What the benchmark measured (times in s)."""

    variants: int
    serial_s: float
    run_mean_s: float
    startup_1_s: float
    wall_1_s: float
    inside_1_s: float
    startup_2_s: float
    wall_2_s: float
    cpu_1_s: float
    cpu_2_s: float

    @property
    def overhead_per_variant_s(self) -> float:
        """Engine time per variant beyond the variant's own run, on one worker [s]."""
        return (self.wall_1_s - self.inside_1_s) / self.variants

    @property
    def overhead_fraction(self) -> float:
        """:attr:`overhead_per_variant_s` over the mean run time of a variant."""
        return self.overhead_per_variant_s / (self.inside_1_s / self.variants)

    @property
    def speedup(self) -> float:
        """Wall time on one worker over that on two."""
        return self.wall_1_s / self.wall_2_s

    @property
    def cores_used_1(self) -> float:
        """CPU time the variants got over the sweep's wall time, on one worker [cores]."""
        return self.cpu_1_s / self.wall_1_s

    @property
    def cores_used_2(self) -> float:
        """The same on two workers: 2 on an idle two-core machine, less on a busy one."""
        return self.cpu_2_s / self.wall_2_s

    def as_dict(self) -> dict[str, float]:
        """The measurements and the derived numbers."""
        return asdict(self) | {
            "overhead_per_variant_s": self.overhead_per_variant_s,
            "overhead_fraction": self.overhead_fraction,
            "speedup": self.speedup,
            "cores_used_1": self.cores_used_1,
            "cores_used_2": self.cores_used_2,
        }


def _on_cluster(spec: SweepSpec, workers: int) -> tuple[float, float, float, float]:
    """(start-up, sweep wall time, Σ run times and Σ CPU times inside the workers) [s]."""
    start = time.perf_counter()
    with open_client(None, workers) as client:
        client.run(importlib.import_module, "toolkit.studies.evaluate")  # warm every worker
        ready = time.perf_counter()
        with tempfile.TemporaryDirectory() as folder:
            run_sweep(spec, Path(folder), client=client)
            wall = time.perf_counter() - ready
            records = Journal(Path(folder)).records().values()
            inside = sum(r["elapsed_s"] for r in records)
            cpu = sum(r["cpu_s"] for r in records)
    return ready - start, wall, inside, cpu


def run_bench(spec: SweepSpec | None = None) -> BenchResult:
    """Run the benchmark: the variants one by one, then on one worker, then on two."""
    spec = spec or parse_sweep(BENCH_SWEEP, "bench.toml")
    variants = [v for v in resolve(spec) if v.scenario is not None]
    start = time.perf_counter()
    runs = [run_variant(v.scenario, v.identity) for v in variants if v.scenario is not None]
    serial = time.perf_counter() - start
    startup_1, wall_1, inside_1, cpu_1 = _on_cluster(spec, 1)
    startup_2, wall_2, _, cpu_2 = _on_cluster(spec, 2)
    return BenchResult(
        variants=len(variants),
        serial_s=serial,
        run_mean_s=sum(r["elapsed_s"] for r in runs) / len(runs),
        startup_1_s=startup_1,
        wall_1_s=wall_1,
        inside_1_s=inside_1,
        startup_2_s=startup_2,
        wall_2_s=wall_2,
        cpu_1_s=cpu_1,
        cpu_2_s=cpu_2,
    )


def format_bench(result: BenchResult) -> str:
    """The benchmark's numbers, one per line."""
    return "\n".join(
        [
            f"variants: {result.variants} (Fig. 5.5's arm, k_o over three decades)",
            f"one by one in this process: {result.serial_s:.2f} s "
            f"({result.run_mean_s:.3f} s per variant)",
            f"1 worker: {result.wall_1_s:.2f} s (start-up {result.startup_1_s:.2f} s apart); "
            f"the variants' own time inside it {result.inside_1_s:.2f} s",
            f"engine overhead per variant: {1000 * result.overhead_per_variant_s:.1f} ms "
            f"= {100 * result.overhead_fraction:.2f} % of a variant's run time",
            f"2 workers: {result.wall_2_s:.2f} s (start-up {result.startup_2_s:.2f} s apart); "
            f"speed-up from 1 to 2 workers: {result.speedup:.2f}×",
            f"cores the variants got: {result.cores_used_1:.2f} on 1 worker, "
            f"{result.cores_used_2:.2f} on 2 (CPU time / wall time; below 1 and 2 on a busy "
            "machine)",
        ]
    )
