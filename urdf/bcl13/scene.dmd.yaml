# BCL-13 alone (002): the palm welded 0.4 m above the world origin, hanging wrist up and fingers
# down (P = world turned 180 deg about y: z_P = -z_W, x_P = -x_W), as when mounted on the arm of
# 002 §III-B. The actuation input is zero (no pressure, and no elastic return: that is part of
# the actuation, see README.md), so the hand rests straight at q = 0, where gravity exerts no
# torque on any joint. See README.md.
directives:
- add_model:
    name: bcl13
    file: package://workbench_models/bcl13/bcl13.urdf
- add_weld:
    parent: world
    child: bcl13::palm
    X_PC:
      translation: [0, 0, 0.4]
      rotation: !Rpy { deg: [0, 180, 0] }
