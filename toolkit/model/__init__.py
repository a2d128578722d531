"""Loading planar URDFs: the parse, the serial chain, the plane and the Pinocchio model."""

from toolkit.model.chain import KinematicChain, build_chain
from toolkit.model.loader import MissingGeometryWarning, load
from toolkit.model.planar_model import PlanarModel
from toolkit.model.plane import Plane, find_plane, in_plane_basis
from toolkit.model.urdf_tree import UrdfTree, parse_urdf

__all__ = [
    "KinematicChain",
    "MissingGeometryWarning",
    "PlanarModel",
    "Plane",
    "UrdfTree",
    "build_chain",
    "find_plane",
    "in_plane_basis",
    "load",
    "parse_urdf",
]
