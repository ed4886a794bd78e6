# Haptic hand alone (003): palm welded 0.2 m above the world origin, z up, every finger at the
# experiment pose q = (0, 120, -30) deg of 003 §IV. Without a motor position loop the actuation
# input is zero: the fingers sag slowly under gravity against the reflected rotor inertia and the
# joint damping. See README.md.
directives:
- add_model:
    name: haptic_hand
    file: package://workbench_models/haptic_hand/haptic_hand.urdf
    default_joint_positions:
      finger0_joint2: [2.0943951023931953]
      finger0_joint3: [-0.5235987755982988]
      finger1_joint2: [2.0943951023931953]
      finger1_joint3: [-0.5235987755982988]
      finger2_joint2: [2.0943951023931953]
      finger2_joint3: [-0.5235987755982988]
- add_weld:
    parent: world
    child: haptic_hand::palm
    X_PC:
      translation: [0, 0, 0.2]
