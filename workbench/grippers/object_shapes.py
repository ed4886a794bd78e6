"""Drake shapes and unit inertias of the test objects (``workbench.params.objects.ObjectSpec``).

One function for every device that puts an object in its scene (FROG's rigs, BCL-13's grasps).
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, Convex, Cylinder, Ellipsoid, Shape, Sphere
from pydrake.multibody.tree import UnitInertia

from workbench.grippers.object_meshes import prism_path, prism_unit_inertia
from workbench.params.objects import ObjectSpec

__all__ = ["object_shape"]


def object_shape(obj: ObjectSpec) -> tuple[Shape, UnitInertia]:
    """Drake shape and unit inertia about the centroid (frame O, z up) of ``obj``."""
    if obj.shape == "sphere":
        r = obj.size[0] / 2
        return Sphere(r), UnitInertia.SolidSphere(r)
    if obj.shape == "cylinder":
        r, h = obj.size[0] / 2, obj.size[1]
        return Cylinder(r, h), UnitInertia.SolidCylinder(r, h, [0, 0, 1])
    if obj.shape == "ellipsoid":
        a, b, c = (s / 2 for s in obj.size)
        return Ellipsoid(a, b, c), UnitInertia.SolidEllipsoid(a, b, c)
    if obj.shape == "prism":
        a, h = obj.size
        return Convex(prism_path(), np.array([a, a, h])), UnitInertia(*prism_unit_inertia(a, h))
    return Box(*obj.size), UnitInertia.SolidBox(*obj.size)
