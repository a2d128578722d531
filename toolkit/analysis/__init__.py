"""Manipulability studies of a planar arm: measures, ellipses, polytopes and maps.

- :mod:`~toolkit.analysis.measures`: w, 1/κ, σ_min, singular values, w_d, Asada's ellipse;
- :mod:`~toolkit.analysis.ellipses`: velocity, force and acceleration ellipses, and drawing;
- :mod:`~toolkit.analysis.hessian`: ∂J/∂q and ∂w/∂q in closed form;
- :mod:`~toolkit.analysis.manipulability`: the largest w, overall and at a tip point.
"""

from toolkit.analysis.ellipses import (
    Ellipse,
    acceleration_ellipse,
    draw_ellipse,
    force_ellipse,
    planar_section,
    velocity_ellipse,
)
from toolkit.analysis.hessian import kinematic_hessian, manipulability_jacobian
from toolkit.analysis.manipulability import (
    ManipulabilityMaximum,
    maximum_manipulability,
    maximum_manipulability_at,
)
from toolkit.analysis.measures import (
    InertiaEllipse,
    ManipulabilityMeasures,
    asada_inertia_ellipse,
    dynamic_manipulability,
    frame_id,
    inverse_condition_number,
    manipulability_measures,
    min_singular_value,
    singular_values,
    task_jacobian,
    yoshikawa,
)

__all__ = [
    "Ellipse",
    "InertiaEllipse",
    "ManipulabilityMaximum",
    "ManipulabilityMeasures",
    "acceleration_ellipse",
    "asada_inertia_ellipse",
    "draw_ellipse",
    "dynamic_manipulability",
    "force_ellipse",
    "frame_id",
    "inverse_condition_number",
    "kinematic_hessian",
    "manipulability_jacobian",
    "manipulability_measures",
    "maximum_manipulability",
    "maximum_manipulability_at",
    "min_singular_value",
    "planar_section",
    "singular_values",
    "task_jacobian",
    "velocity_ellipse",
    "yoshikawa",
]
