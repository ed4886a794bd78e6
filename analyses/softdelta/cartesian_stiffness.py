"""SoftDelta Cartesian stiffness maps, soft and stiff presets, and the inverse preset design
(001 §III-B eqs. 1-4, §IV-B grid).

Thin script: the physics is in ``workbench.devices.softdelta.stiffness`` and
``workbench.devices.softdelta.grasp_stiffness``, the figure in ``...softdelta.figures``.
"""

from __future__ import annotations

import numpy as np

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.softdelta.figures import plot_stiffness_maps
from workbench.devices.softdelta.grasp_stiffness import preset_stiffness_maps
from workbench.devices.softdelta.params.delta import GRASP_Q
from workbench.devices.softdelta.params.qbmove import QbMoveParams, stiffness_at_rest
from workbench.devices.softdelta.stiffness import PAYLOAD_MASS, design_presets

NAME = "softdelta-cartesian-stiffness"
TITLE = "SoftDelta: Cartesian stiffness over the 9 x 9 grid, soft and stiff presets"
REPRODUCES = "001 §III-B eqs. 1-4 (K_C with the load term), §IV-B grid, Fig. 4d stiffness range"
DESCRIPTION = "K_C maps at the grasp pose for the soft and a stiff preset; preset design."
ORDER = 41

#: [rad] the two presets mapped: 0 = soft (001 §IV-A), 0.9 = near the 83.5 N m/rad saturation.
PRESETS = {"soft": 0.0, "stiff": 0.9}
#: [N/m] design example: the softest presets with every eigenvalue of K_C in these bounds.
DESIGN_MIN_STIFFNESS = 100.0
DESIGN_MAX_STIFFNESS = 1e5


def run(run: Run) -> None:
    vp = QbMoveParams()
    run.record_params(
        "stiffness_maps",
        {"presets_rad": PRESETS, "payload_kg": PAYLOAD_MASS, "grasp_q_rad": GRASP_Q},
    )
    study = preset_stiffness_maps(PRESETS, vp)
    grid, p0, maps = study.grid, study.p0, study.maps
    run.table(study.table, "stiffness_maps", "K_C over the 9 x 9 grid (10 mm) at the grasp pose.")
    run.figure(
        plot_stiffness_maps(study.table, PRESETS),
        "stiffness_maps",
        "K_C (001 eq. 4, load term included) over the grid: horizontal eigenvalues and K_zz, "
        "soft preset (top) and stiff preset (bottom); payload 0.78 kg.",
    )

    centre = len(grid) // 2
    for name in PRESETS:
        smap, sigma = maps[name]
        run.metric(f"{name}: K_xx at the grasp pose [N/m]", float(smap.K[centre, 0, 0]))
        run.metric(f"{name}: K_zz at the grasp pose [N/m]", float(smap.K[centre, 2, 2]))
        run.metric(
            f"{name}: loaded joint stiffness at the grasp pose [N m/rad]", float(sigma[centre, 0])
        )
        spread = smap.eigenvalues[:, 0].max() / smap.eigenvalues[:, 0].min()
        run.metric(f"{name}: max/min of the smallest eigenvalue over the grid [-]", float(spread))
    run.compare(
        quantity="qbmove minimum joint stiffness (soft preset, unloaded)",
        measured=float(stiffness_at_rest(0.0, vp)),
        paper=0.5,
        unit="N m/rad",
        kind="reference",
        source="001 Fig. 4d (datasheet stiffness range 0.5-83.5 N m/rad)",
        note="001 eq. 1 with the printed k in N mm gives 0.0333 N m/rad unloaded; under the "
        "payload the sinh spring stiffens (see the loaded joint stiffness metric). The units "
        "decision is in workbench.devices.softdelta.params.qbmove.",
    )
    run.compare(
        quantity="qbmove maximum joint stiffness (preset saturation)",
        measured=float(stiffness_at_rest(vp.max_preset, vp)),
        paper=83.5,
        unit="N m/rad",
        tolerance=0.1,
        role="calibrated",
        source="001 Fig. 4d",
        note="max_preset is defined as the preset reaching the datasheet maximum.",
    )

    design = design_presets(p0, eigenvalue_bounds=(DESIGN_MIN_STIFFNESS, DESIGN_MAX_STIFFNESS))
    achieved = np.asarray(design.stiffness.eigenvalues)
    run.metric(
        "design: presets of the softest robot with K_C >= 100 N/m [rad]", design.presets.tolist()
    )
    run.metric("design: achieved eigenvalues of K_C [N/m]", achieved.tolist())
    run.note(
        "Inverse design (MathematicalProgram, LMIs: K_C is affine in the joint stiffnesses, "
        f"001 eq. 4): the softest presets with every eigenvalue of K_C >= "
        f"{DESIGN_MIN_STIFFNESS:g} N/m at the grasp pose under the payload are "
        f"{np.round(design.presets, 4).tolist()} rad; achieved eigenvalues "
        f"{np.round(achieved, 1).tolist()} N/m ({design.solver})."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
