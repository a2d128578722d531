"""A scenario as the thesis prints it, and what another run of it changes.

Every shipped scenario file keeps the thesis's values in ``[printed]`` (with where each one
comes from in ``[printed.source]``); its ``[control]`` holds the values the project chose
where the printed ones cannot do what the text says (``rationale`` says why). The report runs
the printed values first (:func:`as_printed`), then the project's variants, each labelled with
:func:`changes` — computed, never written by hand.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from toolkit.scenarios.schema import Scenario, ScenarioError

#: The feedback and potential gains a control law uses, by what it uses them for.
_TIP_GAINS = {"acceleration": ("c1", "c2"), "velocity": ("gain",)}
_HQP = ("d_s", "d_watch", "gamma", "k1", "k2", "qd_max_deg", "tau_max", "qp")


def as_printed(scenario: Scenario) -> Scenario:
    """The scenario with the thesis's own control (``[printed]``), and its obstacles.

    A scenario without ``[printed]`` is its own as-printed run (the thesis gives nothing that
    it changes). ``[printed].without_obstacles`` drops the obstacles (Fig. 5.4: "no obstacle
    in its path"). ``[sim].dt_as_printed`` is the step of this run when the printed gains
    need a finer one than the shipped control (they diverge at its step).
    """
    sim = scenario.sim
    if sim.get("dt_as_printed") is not None:  # the printed gains need a finer step
        sim = {**sim, "dt": sim["dt_as_printed"], "dt_as_printed": None}
    if scenario.printed_control is None:
        return replace(scenario, sim=sim)
    obstacles = () if scenario.printed_without_obstacles else scenario.obstacles
    return replace(
        scenario,
        control=dict(scenario.printed_control),
        sim=sim,
        obstacles=obstacles,
        expect=scenario.printed_expect or scenario.expect,
        expect_hits=() if scenario.printed_without_obstacles else scenario.expect_hits,
    )


def used_keys(control: dict[str, Any]) -> tuple[str, ...]:
    """The ``[control]`` keys the run's control law reads (the others have no effect)."""
    keys = ["level", "solver", "secondary", "minimum_norm"]
    keys += _TIP_GAINS[control["level"]]
    secondary = control["secondary"]
    if control["solver"] == "hqp":
        return (*keys, "k_d", *(k for k in _HQP if k in control))
    if "obstacles" in secondary:
        keys.append("potential")
        keys += ["k_o"] if control["potential"] == "thesis" else ["eta", "d0"]
    if "joint_limits" in secondary:
        keys.append("k_j")
    if "manipulability" in secondary:
        keys.append("k_m")
    if control["level"] == "acceleration" and not control["minimum_norm"]:
        keys.append("k_d")
    return tuple(keys)


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_value(v) for v in value) + "]" if value else "none"
    return str(value)


def _obstacle_changes(printed: Scenario, variant: Scenario) -> list[str]:
    """Obstacles added, removed, switched on or off, or moved, by name."""
    before = {o.name: o for o in printed.obstacles}
    after = {o.name: o for o in variant.obstacles}

    def listed(names: list[str], table: dict[str, Any]) -> str:
        return ", ".join(f"{n}{'' if table[n].active else ' (passive)'}" for n in names)

    items = []
    added = [n for n in after if n not in before]
    removed = [n for n in before if n not in after]
    if added:
        items.append(f"obstacles added: {listed(added, after)}")
    if removed:
        items.append(f"obstacles removed: {listed(removed, before)}")
    for name in (n for n in before if n in after):
        a, b = before[name], after[name]
        if a.active != b.active:
            items.append(
                f"{name} {'active' if a.active else 'passive'} → "
                f"{'active' if b.active else 'passive'}"
            )
        if replace(a, active=b.active) != b:
            items.append(
                f"{name} centre {_value(a.center)} size {_value(a.size)} → "
                f"centre {_value(b.center)} size {_value(b.size)} [m]"
            )
    return items


def _null_space(control: dict[str, Any]) -> str:
    """What the null-space term is: nothing (minimum norm), potentials, or free dynamics."""
    if control["minimum_norm"] or (control["level"] == "velocity" and not control["secondary"]):
        return "none (minimum norm)"
    if control["level"] == "velocity":
        return "potentials"
    return (
        "potentials with damped free dynamics" if control["secondary"] else "damped free dynamics"
    )


def _tip(control: dict[str, Any]) -> str:
    return ", ".join(f"{k} {_value(control[k])}" for k in _TIP_GAINS[control["level"]])


def changes(printed: Scenario, variant: Scenario) -> list[str]:
    """What ``variant`` changes with respect to ``printed``, one item per key, in words.

    Compares the control keys the variant's law reads (:func:`used_keys`; a key the printed
    law does not read is given with its value alone), the level, solver and null space, the
    integrator and its step, and the obstacles (names, activity, geometry). An empty list:
    the same run. The arm and the line must be the same.

    Raises:
        ScenarioError: ``variant`` has another arm or line.
    """
    if printed.arm != variant.arm or printed.trajectory != variant.trajectory:
        raise ScenarioError(
            f"{variant.name}: a variant of {printed.name} must keep its arm and line"
        )
    a, b = printed.control, variant.control
    items = []
    skip = {"level", "minimum_norm", "secondary"}
    if a["level"] != b["level"]:
        items.append(f"level {a['level']} ({_tip(a)}) → {b['level']} ({_tip(b)})")
        skip |= {"c1", "c2", "gain"}
    if a["solver"] != b["solver"]:
        hqp = b if b["solver"] == "hqp" else a
        detail = ", ".join(f"{k} {_value(hqp[k])}" for k in _HQP if k in hqp and k != "qp")
        items.append(f"solver {a['solver']} → {b['solver']} ({detail})")
        skip |= {"solver", *_HQP}
    elif (
        _null_space(a) != _null_space(b)
        and a["secondary"] == b["secondary"]
        and a["level"] == b["level"]
    ):
        items.append(f"null space {_null_space(a)} → {_null_space(b)}")
    if a["secondary"] != b["secondary"]:
        items.append(f"second task {_value(a['secondary'])} → {_value(b['secondary'])}")
    before = set(used_keys(a))
    for key in used_keys(b):
        if key in skip:
            continue
        if key not in before:
            items.append(f"{key} {_value(b[key])}")
        elif a.get(key) != b.get(key):
            items.append(f"{key} {_value(a.get(key, '—'))} → {_value(b.get(key, '—'))}")
    items += [
        f"{key} {_value(printed.sim[key])} → {_value(variant.sim[key])}"
        for key in ("integrator", "dt")
        if printed.sim[key] != variant.sim[key]
    ]
    return items + _obstacle_changes(printed, variant)
