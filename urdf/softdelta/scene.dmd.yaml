# SoftDelta alone: base welded 0.95 m above the frame bottom (SoftDeltaGeometry.base_height).
# Without build_softdelta_diagram there are no forearm constraints, payload or actuation: the arms
# swing down on their damped joints and the platform slides down its damped prismatic chain onto
# its lower stop. See urdf/softdelta/README.md.
directives:
- add_model:
    name: softdelta
    file: package://workbench_models/softdelta/softdelta.urdf
- add_weld:
    parent: world
    child: softdelta::base
    X_PC:
      translation: [0, 0, 0.95]
