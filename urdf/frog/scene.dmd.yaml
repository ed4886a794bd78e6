# FROG on its palm, welded to the world; fingers open, resting on their backstops.
# Without build_frog_diagram the flexure PD actuators are disarmed (no desired state) and the
# fingers only rest under gravity on the backstops; see urdf/frog/README.md.
directives:
- add_model:
    name: frog
    file: package://workbench_models/frog/frog.urdf
- add_weld:
    parent: world
    child: frog::palm
