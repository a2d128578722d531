"""Obstacles in the arm's plane."""

from toolkit.obstacles.shapes import (
    PRISM_HEIGHT,
    Circle,
    Obstacle,
    Polygon,
    Rectangle,
    circle,
    polygon,
    rectangle,
)

__all__ = [
    "PRISM_HEIGHT",
    "Circle",
    "Obstacle",
    "Polygon",
    "Rectangle",
    "circle",
    "polygon",
    "rectangle",
]
