"""The arms of the thesis, as data (Tables 3.1–3.4, 5.1, 5.3 and section 5.3.1).

Angles are given in degrees in the tables and stored here in radians.
"""

from __future__ import annotations

import math

from toolkit.description.arm_spec import ArmSpec, planar_arm
from toolkit.errors import InputError

_DEG = math.pi / 180.0

ARM3 = planar_arm(
    "arm3",
    link_lengths=(1.3, 0.9, 0.7),
    link_masses=(20.0, 20.0, 8.0),
    # The thesis gives no joint limits for the 3-link arm; ±180° is a full turn.
    q_max=180.0 * _DEG,
    q0=tuple(v * _DEG for v in (50.0, 20.0, -110.0)),
    source="Table 3.1; case 5.2 b",
)

ARM4 = planar_arm(
    "arm4",
    link_lengths=(0.50, 0.45, 0.35, 0.25),
    link_masses=(30.0, 25.0, 20.0, 10.0),
    q_max=tuple(v * _DEG for v in (180.0, 120.0, 120.0, 150.0)),
    q0=tuple(v * _DEG for v in (10.0, 25.0, 50.0, -55.0)),
    source="Tables 3.2 and 5.1",
)

ARM6 = planar_arm(
    "arm6",
    link_lengths=(1.0, 0.70, 0.60, 0.25, 0.20, 0.15),
    link_masses=(10.0, 7.0, 6.0, 2.5, 2.0, 1.5),
    q_max=200.0 * _DEG,
    q0=tuple(v * _DEG for v in (75.0, -10.0, -60.0, -5.0, -45.0, 5.0)),
    source="Tables 3.3 and 5.3",
)

ARM7 = planar_arm(
    "arm7",
    link_lengths=(0.45, 0.45, 0.5, 0.25, 0.25, 0.25, 0.25),
    link_masses=(4.5, 4.5, 5.0, 2.5, 2.5, 2.5, 2.5),
    # The thesis gives no joint limits for the 7-link arm; ±180° is a full turn.
    q_max=180.0 * _DEG,
    q0=tuple(v * _DEG for v in (170.0, 0.0, -160.0, -10.0, 0.0, -20.0, 30.0)),
    source="Table 3.4; case 5.2 d",
)

ARM3S = planar_arm(
    "arm3s",
    link_lengths=(0.6, 0.85, 0.2),
    # The thesis gives no masses for the singularity study (it runs at velocity level,
    # where masses play no part). We choose a uniform 10 kg/m, so m_i = 10 l_i.
    link_masses=(6.0, 8.5, 2.0),
    # The initial posture has θ1 = 180°, so the limits must lie beyond it: ±200°.
    q_max=200.0 * _DEG,
    q0=tuple(v * _DEG for v in (180.0, -175.0, 0.0)),
    source="Section 5.3.1 (masses chosen: 10 kg/m)",
)

#: The thesis's arms by name: ``arm3``, ``arm3s``, ``arm4``, ``arm6``, ``arm7``.
PRESETS: dict[str, ArmSpec] = {arm.name: arm for arm in (ARM3, ARM3S, ARM4, ARM6, ARM7)}


def preset(name: str) -> ArmSpec:
    """Return the thesis arm called ``name``.

    Raises:
        InputError: When no preset has that name.
    """
    try:
        return PRESETS[name]
    except KeyError:
        raise InputError(
            f"unknown preset '{name}'; valid presets: {', '.join(sorted(PRESETS))}"
        ) from None
