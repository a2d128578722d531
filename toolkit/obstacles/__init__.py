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
from toolkit.obstacles.spec import parse_obstacle, parse_obstacles

__all__ = [
    "PRISM_HEIGHT",
    "Circle",
    "Obstacle",
    "Polygon",
    "Rectangle",
    "circle",
    "parse_obstacle",
    "parse_obstacles",
    "polygon",
    "rectangle",
]
