# SoftGripper alone: mount face welded 0.3 m above the ground, fingers open. Without
# build_softgripper_diagram the PD "springs" and the spool motor have no desired state, so they
# are off: the fingers hang on the tendon (spool at 0: taut at the open pose). See README.md.
directives:
- add_model:
    name: softgripper
    file: package://workbench_models/softgripper/softgripper.urdf
- add_weld:
    parent: world
    child: softgripper::palm
    X_PC:
      translation: [0, 0, 0.3]
