"""How a run's numbers read in the report's tables: lengths in mm, status, verdict, method."""

from __future__ import annotations

import math
from typing import Any


def mm(value: float | None) -> str:
    """A length [m] in mm to 0.1 mm; "—" for none or a non-finite one."""
    return "—" if value is None or not math.isfinite(value) else f"{1000 * value:.1f}"


def mm_small(value: float | None) -> str:
    """A small length [m] in mm to two significant digits; "—" for none or a non-finite one."""
    return "—" if value is None or not math.isfinite(value) else f"{1000 * value:.2g}"


def manipulability_course(m: dict[str, Any]) -> str:
    """How w went, in words: where it started, its lowest value (if below the start), its end.

    Values are compared as printed (3 decimals), so the text never says w fell to the value
    it started at.
    """
    start, lowest, final = (
        f"{m['manipulability_curve']['0']:.3f}",
        f"{m['manipulability_min']:.3f}",
        f"{m['manipulability_final']:.3f}",
    )
    if lowest == start:
        return f"w starts at {start} m², its lowest value, and ends at {final} m²"
    return f"w starts at {start} m², falls to {lowest} m² at its lowest and ends at {final} m²"


def status_text(m: dict[str, Any], unit: str) -> str:
    """The run's status; for a run that stopped: when, and why (the simulator's reason)."""
    if m["status"] == "completed":
        return "completed"
    reason = str(m.get("reason") or "").replace("|", "\\|")
    return f"{m['status']} at t = {m['stopped_at']:.3g} {unit}" + (f": {reason}" if reason else "")


def claim_text(m: dict[str, Any]) -> str:
    """Whether the thesis's claim holds in a run (its metrics), or why not."""
    return "**holds**" if m["reproduced"] else f"no: {m['verdict']}"


def method_text(m: dict[str, Any]) -> str:
    """The run's level and solver: "acceleration, null-space (5.10)" and so on."""
    solver = (
        "hierarchical QP"
        if m["solver"] == "hqp"
        else "null-space (5.10)"
        if m["level"] == "acceleration"
        else "null-space (4.18)"
    )
    return f"{m['level']}, {solver}"
