"""Manipulability studies of a planar arm: measures, ellipses, polytopes and maps.

- :mod:`~toolkit.analysis.measures`: w, 1/κ, σ_min, singular values, w_d, Asada's ellipse;
- :mod:`~toolkit.analysis.ellipses`: velocity, force and acceleration ellipses, and drawing;
- :mod:`~toolkit.analysis.hessian`: ∂J/∂q and ∂w/∂q in closed form;
- :mod:`~toolkit.analysis.manipulability`: the largest w, overall and at a tip point.
"""

from toolkit.analysis.batch import (
    BatchKinematics,
    PlanarChainGeometry,
    batch_kinematics,
    planar_forward,
    planar_singular_values,
)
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
    "BatchKinematics",
    "Ellipse",
    "InertiaEllipse",
    "ManipulabilityMaximum",
    "ManipulabilityMeasures",
    "PlanarChainGeometry",
    "acceleration_ellipse",
    "asada_inertia_ellipse",
    "batch_kinematics",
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
    "planar_forward",
    "planar_section",
    "planar_singular_values",
    "singular_values",
    "task_jacobian",
    "velocity_ellipse",
    "yoshikawa",
]
