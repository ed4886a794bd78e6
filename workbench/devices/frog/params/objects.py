"""The object sets of the FROG experiments (004 Tables I-II, §III-A, §III-C) as stand-ins.

004 names the objects but gives no dimensions except for the holding-force set. Every other
size and mass below is an ASSUMPTION: a typical retail item of that name reduced to a primitive,
kept inside FROG's 38-130 mm grasp range (004 §II-A). Grasp types per test object are the columns
that Table II fills in.
"""

from __future__ import annotations

from dataclasses import dataclass

from workbench.physics.objects import ObjectSpec

_TYPICAL = "ASSUMPTION: typical retail item of that name, reduced to a primitive"


@dataclass(frozen=True)
class GraspTrial:
    """An object and the grasp types tried on it (004 Tables I-II)."""

    obj: ObjectSpec
    grasp_types: tuple[str, ...]


def _o(name: str, shape: str, size_mm: tuple[float, ...], mass_g: float, **kw) -> ObjectSpec:
    """An ObjectSpec from millimetres and grams (printed units), converted to SI."""
    return ObjectSpec(
        name=name,
        shape=shape,
        size=tuple(s * 1e-3 for s in size_mm),
        mass=mass_g * 1e-3,
        source=kw.pop("source", _TYPICAL),
        **kw,
    )


# 004 Table I: the 8 training objects (grasped more than once when several grasp types occur).
TRAINING: tuple[GraspTrial, ...] = (
    GraspTrial(
        _o("baseball", "sphere", (74,), 145, source="regulation baseball, 73-75 mm, 145 g"),
        ("proximal", "distal", "both"),
    ),
    GraspTrial(_o("plastic_peach", "sphere", (68,), 40), ("proximal", "distal")),
    GraspTrial(_o("plastic_pear", "sphere", (64,), 40), ("proximal", "distal")),
    GraspTrial(_o("can_of_tuna", "cylinder", (85, 40), 170), ("distal",)),
    GraspTrial(_o("plastic_bottle", "cylinder", (65, 200), 30), ("distal", "both")),
    GraspTrial(_o("metal_tumbler", "cylinder", (75, 150), 250, friction=0.3), ("distal", "both")),
    GraspTrial(_o("spray_can", "cylinder", (52, 160), 200, friction=0.3), ("distal", "both")),
    GraspTrial(_o("aluminum_stand", "box", (40, 40, 150), 150, friction=0.3), ("proximal",)),
)

# 004 Table II: the 21 test objects with the grasp types tested on each.
TEST: tuple[GraspTrial, ...] = (
    GraspTrial(_o("bottle_of_bleach", "box", (100, 70, 250), 1000), ("both",)),
    GraspTrial(_o("computer_mouse", "box", (60, 110, 38), 90), ("distal",)),
    GraspTrial(_o("container_of_play_doh", "cylinder", (60, 70), 150), ("distal", "both")),
    GraspTrial(_o("container_of_wet_wipes", "cylinder", (80, 150), 300), ("distal", "both")),
    GraspTrial(
        _o(
            "foam_block",
            "box",
            (60, 60, 60),
            20,
            stiffness=2e3,
            source="ASSUMPTION: open-cell foam, ~2 N/mm surface stiffness",
        ),
        ("distal",),
    ),
    GraspTrial(_o("large_roll_of_tape", "cylinder", (110, 50), 250), ("distal",)),
    GraspTrial(_o("milk_frothing_pitcher", "cylinder", (75, 110), 300, friction=0.3), ("distal",)),
    GraspTrial(_o("mug", "cylinder", (82, 95), 350), ("distal",)),
    GraspTrial(_o("multimeter", "box", (90, 45, 180), 350), ("distal",)),
    GraspTrial(_o("plastic_apple", "sphere", (75,), 60), ("proximal", "distal")),
    GraspTrial(_o("plastic_orange", "sphere", (72,), 60), ("proximal", "distal")),
    GraspTrial(_o("plastic_toy_pig", "box", (60, 110, 60), 80), ("distal", "both")),
    GraspTrial(_o("plastic_wine_glass", "cylinder", (75, 180), 90), ("distal", "both")),
    GraspTrial(_o("small_can_of_wd40", "cylinder", (40, 110), 120, friction=0.3), ("distal",)),
    GraspTrial(_o("small_hand_clamp", "box", (40, 100, 60), 150), ("distal",)),
    GraspTrial(_o("small_roll_of_tape", "cylinder", (60, 25), 40), ("distal",)),
    GraspTrial(
        _o("softball", "sphere", (97,), 185, source="regulation softball, 97 mm, 185 g"),
        ("distal", "both"),
    ),
    GraspTrial(_o("spam_can", "box", (100, 60, 85), 340, friction=0.3), ("distal",)),
    GraspTrial(
        _o(
            "stacked_construction_blocks",
            "box",
            (64, 64, 57),
            60,
            source="ASSUMPTION: three 64 x 32 x 19 mm bricks stacked crosswise",
        ),
        ("proximal", "distal"),
    ),
    GraspTrial(_o("tape_measure", "box", (70, 40, 70), 200), ("proximal", "distal")),
    GraspTrial(_o("water_bottle", "cylinder", (65, 210), 500), ("distal",)),
)

# 004 §III-A: spheres, cylinders and triangular prisms with a diameter or side length of 40, 70
# and 100 mm; cylinders and prisms 100 mm tall. Material and masses are not given.
HOLDING: tuple[ObjectSpec, ...] = tuple(
    _o(
        f"{shape}_{size}mm",
        shape,
        (size,) if shape == "sphere" else (size, 100),
        100,
        source="004 §III-A sizes; ASSUMPTION: 100 g 3D-printed test piece, friction 0.5",
    )
    for shape in ("sphere", "cylinder", "prism")
    for size in (40, 70, 100)
)

# 004 §III-C, Fig. 7: fragile objects crushed by the hard mode and not by the soft mode.
# ASSUMPTION for each crush force: the total contact force the item survives, chosen between the
# soft-mode distal contact force (about 1.3 N per finger, 004 §III-A) and the hard-mode grasp force
# (70-83 N, 004 §II-E).
FRAGILE: tuple[ObjectSpec, ...] = (
    _o("paper_flower", "sphere", (80,), 5, crush_force=15.0, stiffness=1e3),
    _o("paper_ball", "sphere", (60,), 5, crush_force=15.0, stiffness=1.5e3),
    _o("potato_chip", "box", (60, 50, 3), 2, crush_force=10.0),
    _o("play_doh_ball", "sphere", (50,), 100, crush_force=20.0, stiffness=3e3),
)
