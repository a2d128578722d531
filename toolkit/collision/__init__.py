"""True link–obstacle distances with coal: link capsules, the scene, the distance record."""

from toolkit.collision.link_capsules import DEFAULT_LINK_RADIUS, LinkCapsule, link_capsules
from toolkit.collision.scene import CollisionScene, DistanceError, LinkObstacleDistances, NearPairs

__all__ = [
    "DEFAULT_LINK_RADIUS",
    "CollisionScene",
    "DistanceError",
    "LinkCapsule",
    "LinkObstacleDistances",
    "NearPairs",
    "link_capsules",
]
