"""Run a scenario and write its outputs into a folder, whole or not at all."""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from toolkit.io_utils import write_bytes_atomic, write_text_atomic
from toolkit.scenarios.build import RunSetup, build, with_overrides
from toolkit.scenarios.figures import arm_figure, timeseries_figure
from toolkit.scenarios.metrics import compute_metrics, verdict
from toolkit.scenarios.registry import load_scenario
from toolkit.scenarios.schema import ScenarioError
from toolkit.simulation.result import SimulationResult
from toolkit.viewer.export import export_animation


@dataclass(frozen=True)
class RunOutcome:
    """A finished run: its setup, record, metrics, verdict and output folder."""

    setup: RunSetup
    result: SimulationResult
    metrics: dict[str, Any]
    reproduced: bool
    why: str
    folder: Path


#: A folder holding one of these is a run's output, which a new run may replace.
_RUN_FILES = ("metrics.json", "result.npz")


def _check_output_folder(folder: Path) -> Path:
    """The resolved output folder, refused before any simulation when it cannot be used."""
    folder = folder.resolve()
    if folder.exists() and not folder.is_dir():
        raise ScenarioError(f"output folder {folder} exists and is not a folder")
    if (
        folder.is_dir()
        and any(folder.iterdir())
        and not any((folder / name).exists() for name in _RUN_FILES)
    ):
        raise ScenarioError(
            f"output folder {folder} holds files that are not a run's; choose another --out"
        )
    parent = folder.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ScenarioError(f"cannot create the output folder {folder}: {parent} is a file")
    return folder


def _replace_folder(staging: Path, folder: Path) -> None:
    """Move ``staging`` to ``folder``, replacing an older one only once the new is whole."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    old = None
    if folder.exists():
        old = folder.with_name(f".{folder.name}.old")
        if old.exists():
            shutil.rmtree(old)
        folder.rename(old)
    staging.rename(folder)
    if old is not None:
        shutil.rmtree(old)


def run_scenario(
    name_or_file: str | Path,
    out: Path | None = None,
    potential: str | None = None,
    no_avoid: bool = False,
    progress: Callable[[float], None] | None = None,
    extra_outputs: Callable[[RunSetup, SimulationResult, Path], None] | None = None,
) -> RunOutcome:
    """Simulate a scenario and write its outputs into ``out`` (default ``out/NAME``).

    Outputs: ``metrics.json``, ``result.npz``, ``arm.png``, ``timeseries.png``,
    ``animation.html`` (the run in meshcat, self-contained) and whatever
    ``extra_outputs`` adds. They are written into a staging folder beside ``out`` and moved
    into place together, so ``out`` holds a whole run or the previous one, never a part.
    """
    scenario = with_overrides(load_scenario(name_or_file), potential, no_avoid)
    folder = _check_output_folder(Path(out) if out is not None else Path("out") / scenario.name)
    setup = build(scenario)
    result = setup.simulator.run(
        setup.q0, setup.qd0, progress=progress, metadata={"scenario": scenario.name}
    )
    metrics = compute_metrics(setup, result)
    reproduced, why = verdict(setup, metrics)
    metrics["reproduced"] = reproduced
    metrics["verdict"] = why
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    try:
        result.save(staging / "result.npz")
        write_text_atomic(staging / "metrics.json", json.dumps(metrics, indent=2) + "\n")
        write_bytes_atomic(staging / "arm.png", arm_figure(setup, result))
        write_bytes_atomic(staging / "timeseries.png", timeseries_figure(setup, result))
        export_animation(
            setup.model,
            result,
            staging / "animation.html",
            setup.obstacles,
            title=f"{scenario.name} ({metrics['potential']})",
        )
        if extra_outputs is not None:
            extra_outputs(setup, result, staging)
        _replace_folder(staging, folder)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return RunOutcome(setup, result, metrics, reproduced, why, folder)
