# Five-FFA soft hand alone (000): the palm welded 0.3 m above the world origin, palm up
# (P = world turned -90 deg about y: x_P = +z_W, the palm normal up; z_P = -x_W, the fingers
# horizontal). The actuation input is zero (no pressure and no elastic return: URDF has no joint
# springs, the elastic torque is part of the actuation input, see README.md), so gravity (-x_P)
# presses every limp finger, thumb included, against its lower joint limit q = 0 (straight).
directives:
- add_model:
    name: ffa_hand
    file: package://workbench_models/ffa_hand/ffa_hand.urdf
- add_weld:
    parent: world
    child: ffa_hand::palm
    X_PC:
      translation: [0, 0, 0.3]
      rotation: !Rpy { deg: [0, -90, 0] }
