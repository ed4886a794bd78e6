"""FROG grasp modes on the digital twin (004 §II-C, §II-E, Fig. 4b): f_nc(p), hard vs soft.

Thin script: the physics is in ``workbench.devices.frog.diagram`` and
``workbench.devices.frog.rigs.closing``, the figures and tables in
``workbench.devices.frog.figures`` and ``workbench.devices.frog.tables``.
"""

from __future__ import annotations

import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.frog import figures, tables
from workbench.devices.frog.diagram import FrogConfig
from workbench.devices.frog.grasp_force import frog_grasp_force_bounds
from workbench.devices.frog.params.flexure import FROG_FLEXURE_STIFFNESS_SCALE
from workbench.devices.frog.rigs.closing import (
    DEFAULT_OBJECT,
    GraspRun,
    NoContactTable,
    measure_no_contact_table,
    run_grasp,
)

NAME = "frog-grasp-modes"
TITLE = "FROG digital twin: no-contact closing, hard and soft grasps"
REPRODUCES = "004 §II-C grasp modes, §II-E / Fig. 4b (f_nc <= 30% of f_max), §II-E grasp force"
DESCRIPTION = "Measure f_nc(p) on the model, grasp a 70 mm sphere hard and soft, record Meshcat."
ORDER = 20

#: [s] grasp duration: the 5 s closing of 004 §II-B plus 1 s for the tension to settle.
GRASP_DURATION = 6.0


def run(run: Run) -> None:
    config = FrogConfig()
    run.record_params(
        "frog_config",
        {
            "time_step": config.time_step,
            "cable_stiffness": config.cable_stiffness,
            "flexure_stiffness_scale": FROG_FLEXURE_STIFFNESS_SCALE,
            "object": DEFAULT_OBJECT.name,
        },
    )
    table = measure_no_contact_table(config)
    hard = run_grasp(
        "hard",
        DEFAULT_OBJECT,
        duration=GRASP_DURATION,
        config=config,
        record_html=run.attachment_path("hard_grasp.html", "Meshcat recording of the hard grasp"),
    )
    soft = run_grasp(
        "soft",
        DEFAULT_OBJECT,
        duration=GRASP_DURATION,
        config=config,
        table=table,
        record_html=run.attachment_path("soft_grasp.html", "Meshcat recording of the soft grasp"),
    )
    planar = frog_grasp_force_bounds(config.params)
    hard_total = float(hard.distal_force[-1].sum())
    flexure_correction = float(hard.flexure_torque[0::2].sum()) / config.params.l3
    corrected = planar.max_force + flexure_correction

    run.compare(
        quantity="no-contact closing: peak tension f_nc (Fig. 4b)",
        measured=float(table.tension.max()),
        paper=3.0,
        unit="N",
        tolerance=0.1,
        kind="at_most",
        role="calibrated",
        source="004 §II-E (30% of the 10 N tension)",
        note=f"The flexure stiffness scale ({FROG_FLEXURE_STIFFNESS_SCALE}) is fitted to "
        "this value, so agreement is by construction.",
    )
    run.compare(
        quantity="hard grasp, 70 mm sphere: total distal contact force",
        measured=hard_total,
        paper=(70.0, 83.0),
        unit="N",
        kind="range",
        tolerance=1.0,
        role="held_out",
        source="004 §II-E (planar model, zero flexure stiffness)",
        note=f"The calibrated flexures take {-flexure_correction:.1f} N of the planar "
        f"{planar.max_force:.1f} N (moment balance of 004 eq. 1 with the measured "
        f"flexure torque gives {corrected:.1f} N); 004 §II-E expects the flexure "
        "stiffness to lower the force in practice.",
    )
    run.compare(
        quantity="hard grasp: cable tension at the motor",
        measured=float(hard.tension[-1, 0]),
        paper=10.0,
        unit="N",
        tolerance=0.05,
        source="004 §II-C (f_max = 10 N)",
    )
    run.compare(
        quantity="soft grasp: per-finger distal contact force",
        measured=float(soft.distal_force[-1].mean()),
        paper=1.3,
        unit="N",
        tolerance=0.4,
        role="held_out",
        source="004 §III-A (distal grasps, soft mode)",
        note="The paper infers 1.3 N from holding forces with mu = 0.3 and used "
        "eps = 0.6 N on a worn cable (004 §III-A); the model uses eps = 0.1 N.",
    )
    run.metric("planar_max_force_N", planar.max_force)
    run.metric("planar_corrected_for_flexure_N", corrected)
    run.metric("hard_vs_corrected_planar_rel", (hard_total - corrected) / corrected)
    run.metric("soft_final_tension_N", float(soft.tension[-1, 0]))
    run.metric("no_contact_max_proximal_angle_rad", table.max_joint_angle)

    _figures_and_tables(run, config, table, hard, soft)


def _figures_and_tables(
    run: Run, config: FrogConfig, table: NoContactTable, hard: GraspRun, soft: GraspRun
) -> None:
    """Tension against cable position (Fig. 4b), the grasps over time, the final forces."""
    run.figure(
        figures.tension_vs_position_figure(
            table, hard, config.offset, config.epsilon, config.f_max
        ),
        "tension_vs_position",
        "Tension against cable position: the no-contact closing that defines f_nc(p) "
        "(004 Fig. 4b, green), the two grasp-mode limits and a hard grasp.",
    )
    run.figure(
        figures.grasp_time_series_figure(hard, soft),
        "grasp_time_series",
        "Hard and soft grasps of the 70 mm sphere over time.",
    )
    run.table(
        tables.final_contact_table((hard, soft)),
        "final_contact_forces",
        "Per-finger forces at the end.",
    )
    run.table(
        pd.DataFrame({"cable_position_m": table.position, "f_nc_N": table.tension}),
        "f_nc_table",
        "The measured no-contact tension table f_nc(p).",
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
