"""What ``demo`` runs: every scenario as printed first, then the project's variants.

Run kinds (the folder ``runs/NAME-KIND``):

- ``printed``: the thesis's own gains, level and solution (``as_printed``),
  for every shipped scenario and every variant file (``data/variants/``);
- ``thesis``: the shipped ``[control]`` with the thesis's midpoint potential (5.12), for the
  scenarios with avoidance;
- ``none``: the shipped ``[control]`` of a scenario without avoidance, when it differs from
  the printed one;
- ``clearance``: the shipped ``[control]`` with the clearance potential on true distances;
- ``hqp``: the hierarchical-QP variant ``data/hqp/NAME.toml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources

from toolkit.scenarios.as_printed import as_printed, changes
from toolkit.scenarios.hqp_variants import LABEL as HQP
from toolkit.scenarios.hqp_variants import hqp_variant, variant_names
from toolkit.scenarios.registry import load_scenario, shipped_names
from toolkit.scenarios.schema import Scenario

#: The variant files' folder inside ``toolkit/scenarios/data``.
VARIANTS = "variants"
PRINTED = "printed"
#: Why the clearance and HQP runs differ from the printed one (the thesis has neither).
CLEARANCE_WHY = (
    "the clearance potential on true whole-link distances (coal) instead of the thesis's "
    "superquadric (5.15) at the link midpoints (5.12)"
)
HQP_WHY = (
    "a strict hierarchy (hierarchical QP): clearance and joint limits as constraints above "
    "the tip, which a lower level can never trade away"
)


@dataclass(frozen=True)
class PlannedRun:
    """One run of the demo.

    Attributes:
        name: The scenario's name (a variant file's own name).
        kind: ``printed``, ``thesis``, ``none``, ``clearance`` or ``hqp``.
        source: What :func:`~toolkit.scenarios.registry.load_scenario` takes.
        base: The shipped scenario this run belongs to (``variant_of`` of a variant file).
    """

    name: str
    kind: str
    source: str
    base: str

    @property
    def folder(self) -> str:
        """The run's folder, relative to the demo's output folder."""
        return f"runs/{self.name}-{self.kind}"

    def scenario(self) -> Scenario:
        """The checked scenario this run simulates."""
        loaded = load_scenario(self.source)
        if self.kind == PRINTED:
            return as_printed(loaded)
        if self.kind in ("thesis", "clearance"):
            from toolkit.scenarios.build import with_overrides  # loads Pinocchio: when used

            return with_overrides(loaded, self.kind)
        return loaded

    def changes(self) -> list[str]:
        """What this run changes with respect to its base scenario as printed."""
        return changes(as_printed(load_scenario(self.base)), self.scenario())

    def rationale(self) -> str:
        """Why the run differs from the printed one ("" for the printed run itself)."""
        if self.kind == PRINTED:
            return load_scenario(self.source).rationale if self.name != self.base else ""
        if self.kind == "clearance":
            return CLEARANCE_WHY
        if self.kind == HQP:
            return HQP_WHY
        return load_scenario(self.source).rationale


def variant_files() -> list[str]:
    """Names of the files in ``data/variants/`` (``variants/NAME`` loads one)."""
    folder = resources.files("toolkit.scenarios").joinpath("data").joinpath(VARIANTS)
    return sorted(
        p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")
    )


def same_as(run: PlannedRun, plan: list[PlannedRun]) -> PlannedRun | None:
    """An earlier printed run of the plan that simulates exactly what ``run`` does."""
    mine = run.scenario()
    for other in plan:
        if other.kind != PRINTED or other.name == run.name:
            continue
        theirs = other.scenario()
        if theirs.arm == mine.arm and theirs.trajectory == mine.trajectory:
            if not changes(theirs, mine) and theirs.sim == mine.sim:
                return other
    return None


def demo_plan() -> tuple[list[PlannedRun], dict[str, PlannedRun]]:
    """The runs of ``demo``, printed ones first, and the variant runs left out as duplicates.

    Returns:
        The runs, and for each variant file whose printed run would be the same as an earlier
        run, that run (``fig5_6b_caption`` is 5.6(a): the caption names the same obstacle).
    """
    names = shipped_names()
    plan = [PlannedRun(name, PRINTED, name, name) for name in names]
    duplicates: dict[str, PlannedRun] = {}
    for variant in variant_files():
        source = f"{VARIANTS}/{variant}"
        run = PlannedRun(variant, PRINTED, source, load_scenario(source).variant_of)
        twin = same_as(run, plan)
        if twin is None:
            plan.append(run)
        else:
            duplicates[variant] = twin
    hqp = set(variant_names())
    for name in names:
        scenario = load_scenario(name)
        if scenario.avoids:
            plan += [PlannedRun(name, kind, name, name) for kind in ("thesis", "clearance")]
            if name in hqp:
                plan.append(PlannedRun(name, HQP, hqp_variant(name), name))
        elif changes(as_printed(scenario), scenario):
            plan.append(PlannedRun(name, "none", name, name))
    return plan, duplicates


def plan() -> list[PlannedRun]:
    """The demo's runs: every scenario as printed first, then the variants (:func:`demo_plan`)."""
    return demo_plan()[0]
