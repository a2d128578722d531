"""Compare Pinocchio and the Euler–Lagrange reference with the values the thesis prints.

Velocity convention: Tables 3.1–3.4 give the joint velocity as "1 deg/min", but the
printed c of eq. (3.77) is what q̇ = 1 rad per time unit in every joint gives (1 deg per
unit would scale c by (π/180)² ≈ 3·10⁻⁴). We evaluate c at q̇ = 1 rad per time unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from toolkit.description.presets import preset
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.dynamics.euler_lagrange import EulerLagrangeReference
from toolkit.kinematics.configuration import Configuration
from toolkit.model.loader import load
from toolkit.validation.thesis_values import PRINTED, PrintedValue

#: Joint velocity used for every printed c [rad per time unit].
THESIS_JOINT_VELOCITY = 1.0


@dataclass(frozen=True)
class Comparison:
    """One printed matrix or vector beside what the toolkit computes.

    Attributes:
        equation: Equation number in the thesis.
        arm: Preset name.
        quantity: ``"M"`` or ``"c"``.
        printed: The printed values.
        pinocchio: Pinocchio's (CRBA, or RNEA with zero acceleration).
        reference: The trace-based Euler–Lagrange reference's.
        max_abs_diff: Largest |computed − printed| over both implementations.
        tolerance: Per entry, half a unit in the last printed digit.
        reproduced: Every entry of both within its tolerance.
        implementations_diff: Largest |Pinocchio − reference|.
    """

    equation: str
    arm: str
    quantity: str
    printed: np.ndarray
    pinocchio: np.ndarray
    reference: np.ndarray
    max_abs_diff: float
    tolerance: np.ndarray
    reproduced: bool
    implementations_diff: float

    def as_dict(self) -> dict[str, object]:
        """JSON-ready record with the keys the command line documents."""
        return {
            "equation": self.equation,
            "arm": self.arm,
            "quantity": self.quantity,
            "printed": self.printed.tolist(),
            "pinocchio": self.pinocchio.tolist(),
            "reference": self.reference.tolist(),
            "max_abs_diff": self.max_abs_diff,
            "reproduced": self.reproduced,
            "implementations_diff": self.implementations_diff,
        }


def _half_unit(text: str) -> float:
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


def compare(entry: PrintedValue) -> Comparison:
    """Evaluate one printed value at its table's configuration."""
    spec = preset(entry.arm)
    model = load(arm_urdf_string(spec))
    q = spec.q0_array
    qd = np.full(model.dof, THESIS_JOINT_VELOCITY)
    state = Configuration(model, q, qd)
    reference = EulerLagrangeReference(model.chain)
    if entry.quantity == "M":
        ours, theirs = state.mass_matrix, reference.mass_matrix(q)
    else:
        ours, theirs = state.nonlinear_effects[None, :], reference.nonlinear_effects(q, qd)[None, :]
    printed = np.array([[float(v) for v in row] for row in entry.rows])
    # Half a unit in the last digit, widened by a relative 1e-9 so that a value lying
    # exactly on a rounding boundary (0.01125 printed as 0.0113) counts as rounded.
    tolerance = np.array([[_half_unit(v) for v in row] for row in entry.rows])
    tolerance = tolerance * (1.0 + 1e-9) + 1e-12
    differences = np.maximum(np.abs(ours - printed), np.abs(theirs - printed))
    return Comparison(
        equation=entry.equation,
        arm=entry.arm,
        quantity=entry.quantity,
        printed=printed,
        pinocchio=np.array(ours),
        reference=np.array(theirs),
        max_abs_diff=float(differences.max()),
        tolerance=tolerance,
        reproduced=bool(np.all(differences <= tolerance)),
        implementations_diff=float(np.abs(ours - theirs).max()),
    )


def compare_all() -> list[Comparison]:
    """Every printed value of chapter 3, in equation order."""
    return [compare(entry) for entry in PRINTED]


def format_table(rows: list[Comparison]) -> str:
    """A plain-text table: one line per equation, then the worst entry of each."""
    header = (
        f"{'eq.':<6}{'arm':<6}{'qty':<5}{'max |computed-printed|':>24}{'|pin-ref|':>12}  verdict"
    )
    lines = [header, "-" * len(header)]
    for row in rows:
        verdict = "reproduced" if row.reproduced else "NOT reproduced"
        lines.append(
            f"{row.equation:<6}{row.arm:<6}{row.quantity:<5}{row.max_abs_diff:>24.3e}"
            f"{row.implementations_diff:>12.1e}  {verdict}"
        )
    lines.append("")
    lines.append("Worst entry of each (printed / Pinocchio / reference):")
    for row in rows:
        diff = np.abs(row.pinocchio - row.printed)
        index = np.unravel_index(int(np.argmax(diff)), diff.shape)
        where = f"[{index[1] + 1}]" if row.quantity == "c" else f"[{index[0] + 1},{index[1] + 1}]"
        lines.append(
            f"  ({row.equation}) {row.quantity}{where}: {row.printed[index]:.4f} / "
            f"{row.pinocchio[index]:.6f} / {row.reference[index]:.6f}"
        )
    lines.append("")
    lines.append(
        "c is evaluated at q̇ = 1 rad per time unit in every joint (the tables say 1 deg/min; "
        f"that would scale c by {math.radians(1.0) ** 2:.2e})."
    )
    return "\n".join(lines)
