r"""Words for figures and reports: what drives a run's null space, its control level, its unit.

Names from scenario files are data: :func:`plain_text` keeps matplotlib from reading a
``$…$`` in them as mathtext (a name ``$\undefinedmacro$`` would otherwise fail to draw).
"""

from __future__ import annotations

from toolkit.scenarios.schema import Scenario

#: The potential each secondary objective adds to the null space.
_SECONDARY_POTENTIALS = {
    "joint_limits": "P_J",
    "manipulability": "p = −w",
}
#: The obstacle potentials by their scenario name.
_OBSTACLE_POTENTIALS = {
    "thesis": "thesis potential P_o",
    "clearance": "clearance potential",
}


def potential_label(scenario: Scenario) -> str:
    """What drives the null space, e.g. ``"clearance potential + P_J + D"`` or ``"p = −w"``.

    For the hierarchical QP, which has no potentials for obstacles and joint limits, its
    levels in priority order (``"d ≥ d_s, joint bounds ≻ tip ≻ D"``).

    Obstacles first (the thesis's midpoint potential P_o (5.12) or the clearance potential),
    then the joint-limit potential P_J (5.13) and the manipulability potential p = −w (5.16);
    at acceleration level the dissipation D (5.14) acts unless ``minimum_norm`` is set.
    ``"none (minimum norm)"`` when nothing does (``minimum_norm``, or velocity level without a
    potential).
    """
    if scenario.control["solver"] == "hqp":
        return _hqp_label(scenario)
    if scenario.control.get("minimum_norm"):
        return "none (minimum norm)"
    parts = []
    if scenario.avoids:
        parts.append(_OBSTACLE_POTENTIALS[scenario.control["potential"]])
    parts += [_SECONDARY_POTENTIALS[s] for s in scenario.control["secondary"] if s != "obstacles"]
    if scenario.control["level"] == "acceleration":
        parts.append("D" if parts else "no potential, damping D only")
    return " + ".join(parts) if parts else "none (minimum norm)"


def _hqp_label(scenario: Scenario) -> str:
    """The hierarchical QP's levels, e.g. ``"d ≥ d_s, joint bounds ≻ tip ≻ D"``.

    Level 0 holds the constraints of ``secondary`` (clearance d ≥ d_s, joint bounds), the
    tip task follows, and below it the damping D (acceleration level) and p = −w.
    """
    control = scenario.control
    constraints = [
        label
        for key, label in (("obstacles", "d ≥ d_s"), ("joint_limits", "joint bounds"))
        if key in control["secondary"]
    ]
    lower = []
    if "manipulability" in control["secondary"]:
        lower.append("p = −w")
    if control["level"] == "acceleration":
        lower.append("D")
    levels = [", ".join(constraints)] if constraints else []
    levels.append("tip")
    if lower:
        levels.append(" + ".join(lower))
    return " ≻ ".join(levels)


def solver_label(scenario: Scenario) -> str:
    """The solver of the run, e.g. ``"null-space solver"`` or ``"hierarchical QP (daqp)"``."""
    solver = scenario.control["solver"]
    if solver == "hqp":
        return f"hierarchical QP ({scenario.control.get('qp', 'daqp')})"
    if solver == "chiaverini":
        return "Chiaverini null-space solver"
    return "null-space solver"


def control_label(scenario: Scenario) -> str:
    """``"velocity level"`` or ``"acceleration level"``, the solver's level (4.18 / 4.17)."""
    return f"{scenario.control['level']} level"


def time_unit(scenario: Scenario) -> str:
    """The scenario's time unit (``[trajectory].time_unit``: ``"min"`` by default)."""
    return str(scenario.trajectory.get("time_unit", "min"))


def plain_text(text: str) -> str:
    r"""``text`` as matplotlib shows it literally: every ``$`` escaped (no mathtext).

    Matplotlib parses text between unescaped dollar signs as mathtext; ``\$`` is a literal
    dollar sign, and outside mathtext a backslash is an ordinary character.
    """
    return text.replace("$", r"\$")
