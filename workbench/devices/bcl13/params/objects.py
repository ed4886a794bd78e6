"""Objects of the BCL-13 grasping experiments (002 §III-B, Fig. 10 and Fig. 11).

002 names the objects but gives one number only: the "700g Water bottle" (Fig. 11h), the
heaviest object held, with the fist command. Sizes, friction and compliance are stand-ins:

* ``MANGO`` (002 Fig. 10, the whole-hand and pinch grasps): ASSUMPTION, a medium mango
  (e.g. Ataulfo/Tommy Atkins, 200-300 g, about 10 x 7 x 7 cm) as an ellipsoid of 70 x 70 x
  100 mm (long axis z_O: across the palm when handed over), 250 g; a ripe fruit's skin is
  compliant: point-contact stiffness 3000 N/m (a 1 N fingertip load indents it 0.3 mm) and
  waxy-skin-on-silicone friction 0.6.
* ``WATER_BOTTLE`` (002 Fig. 11h): 700 g total (the paper's figure); ASSUMPTION a 0.7 l PET
  bottle of 65 mm diameter and 210 mm height (a 65 mm cylinder holds 0.70 l in 211 mm), rigid
  when full and closed; PET on silicone friction 0.6 (silicone rubber on smooth plastics:
  0.5-0.8).
"""

from __future__ import annotations

from workbench.physics.objects import ObjectSpec

__all__ = ["BCL13_OBJECTS", "MANGO", "WATER_BOTTLE"]

MANGO = ObjectSpec(
    name="mango",
    shape="ellipsoid",
    size=(0.070, 0.070, 0.100),  # [m] ASSUMPTION (module docstring); long axis z_O
    mass=0.250,  # [kg] ASSUMPTION
    friction=0.6,
    stiffness=3000.0,  # [N/m] ASSUMPTION: ripe fruit skin
    source="002 Fig. 10 (object named, no data); ASSUMPTION: size, mass, compliance",
)

WATER_BOTTLE = ObjectSpec(
    name="water_bottle",
    shape="cylinder",
    size=(0.065, 0.210),  # [m] ASSUMPTION: 0.7 l PET bottle
    mass=0.700,  # [kg] 002 §III-B, Fig. 11(h): "Up to 700g water bottle can be firmly grasped"
    friction=0.6,
    source="002 §III-B Fig. 11(h) (mass); ASSUMPTION: size, friction",
)

#: name -> object.
BCL13_OBJECTS = {o.name: o for o in (MANGO, WATER_BOTTLE)}
