"""Loading planar URDFs: the parse, the normalisation, the serial chain, the plane and the model."""

from toolkit.model.capture import native_stderr
from toolkit.model.chain import KinematicChain, build_chain
from toolkit.model.dialects import (
    DIALECTS,
    DialectWarning,
    InertialWarning,
    MissingGeometryWarning,
    ParserMessageWarning,
    UrdfWarning,
)
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel
from toolkit.model.plane import Plane, find_plane, in_plane_basis
from toolkit.model.urdf_tree import MAX_LINKS, UrdfTree, parse_urdf

__all__ = [
    "DIALECTS",
    "MAX_LINKS",
    "DialectWarning",
    "InertialWarning",
    "KinematicChain",
    "MissingGeometryWarning",
    "ParserMessageWarning",
    "PlanarModel",
    "Plane",
    "UrdfTree",
    "UrdfWarning",
    "build_chain",
    "find_plane",
    "in_plane_basis",
    "load",
    "native_stderr",
    "parse_urdf",
]
