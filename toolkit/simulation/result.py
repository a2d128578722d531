"""The record of a simulation: time series and a status, saved whole or not at all (.npz)."""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from toolkit.errors import InputError, ToolkitError
from toolkit.io_utils import write_bytes_atomic

#: Status codes of a run.
STATUS_CODES = ("completed", "blow_up", "barrier_crossed", "joint_limit", "collision", "failed")


@dataclass(frozen=True)
class SimulationStatus:
    """How a run ended.

    Attributes:
        code: One of :data:`STATUS_CODES`.
        reason: What happened, in words (empty when completed).
        time: When [time unit] (the end time when completed).
        where: What was involved (a joint, a link and an obstacle), or empty.
    """

    code: str
    reason: str = ""
    time: float = 0.0
    where: str = ""

    @property
    def completed(self) -> bool:
        """Whether the run reached its duration."""
        return self.code == "completed"

    def __str__(self) -> str:
        if self.completed:
            return f"completed at t = {self.time:.6g}"
        return f"{self.code} at t = {self.time:.6g}: {self.reason}"


class ResultFileError(ToolkitError):
    """A result file that cannot be read back."""


_ARRAYS = (
    "t",
    "q",
    "qd",
    "tip",
    "tip_desired",
    "tracking_error",
    "manipulability",
    "min_distance_by_obstacle",
)


@dataclass(frozen=True)
class SimulationResult:
    """Time series of a run, sampled at ``t``.

    Attributes:
        t: (T,) sample times [time unit].
        q: (T, n) joint positions [rad].
        qd: (T, n) joint velocities [rad per time unit].
        tip: (T, 2) tip position [m].
        tip_desired: (T, 2) desired tip position [m].
        tracking_error: (T,) ‖r_d − r‖ [m].
        manipulability: (T,) w [m²].
        min_distance_by_obstacle: (T, O) smallest true link distance to each obstacle [m].
        obstacle_names: The obstacles, in column order.
        potentials: Potential values per name, each (T,).
        status: How the run ended.
        steps: Accepted integration steps.
        rejected_steps: Steps rejected and retried smaller.
        wall_time_s: Wall-clock time of the run [s].
        metadata: Free-form JSON-serialisable description of the run.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tip: np.ndarray
    tip_desired: np.ndarray
    tracking_error: np.ndarray
    manipulability: np.ndarray
    min_distance_by_obstacle: np.ndarray
    obstacle_names: tuple[str, ...]
    potentials: dict[str, np.ndarray]
    status: SimulationStatus
    steps: int = 0
    rejected_steps: int = 0
    wall_time_s: float = 0.0
    metadata: dict[str, object] = field(default_factory=dict)

    def save(self, path: str | Path) -> Path:
        """Write the result to ``path`` (.npz), whole or not at all."""
        arrays = {name: np.asarray(getattr(self, name)) for name in _ARRAYS}
        for name, values in self.potentials.items():
            arrays[f"potential__{name}"] = np.asarray(values)
        header = {
            "obstacle_names": list(self.obstacle_names),
            "status": {
                "code": self.status.code,
                "reason": self.status.reason,
                "time": self.status.time,
                "where": self.status.where,
            },
            "steps": self.steps,
            "rejected_steps": self.rejected_steps,
            "wall_time_s": self.wall_time_s,
            "metadata": self.metadata,
        }
        arrays["header_json"] = np.array(json.dumps(header))
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)  # type: ignore[arg-type]
        return write_bytes_atomic(Path(path), buffer.getvalue())

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Read a result written by :meth:`save`.

        Raises:
            ResultFileError: When the file is missing, not an .npz, or incomplete.
        """
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                header = json.loads(str(data["header_json"]))
                arrays = {name: np.array(data[name]) for name in _ARRAYS}
                potentials = {
                    key.removeprefix("potential__"): np.array(data[key])
                    for key in data.files
                    if key.startswith("potential__")
                }
        except (OSError, KeyError, ValueError, json.JSONDecodeError) as error:
            raise ResultFileError(f"{path}: not a simulation result ({error})") from None
        status = header["status"]
        if status.get("code") not in STATUS_CODES:
            raise InputError(f"{path}: unknown status {status.get('code')!r}")
        return cls(
            **arrays,
            obstacle_names=tuple(header["obstacle_names"]),
            potentials=potentials,
            status=SimulationStatus(**status),
            steps=int(header["steps"]),
            rejected_steps=int(header["rejected_steps"]),
            wall_time_s=float(header["wall_time_s"]),
            metadata=dict(header["metadata"]),
        )
