"""Dynamics references: the thesis's trace-based Euler–Lagrange formulation."""

from toolkit.dynamics.euler_lagrange import (
    EulerLagrangeReference,
    dh_transform,
    pseudo_inertia,
    q_matrix,
)

__all__ = ["EulerLagrangeReference", "dh_transform", "pseudo_inertia", "q_matrix"]
