"""BCL-13: the mango and the 700 g water bottle handed to the hand and held (002 §III-B,
Fig. 10, Fig. 11h).

Thin script: ``workbench.devices.bcl13.rigs.grasp`` (hand-over, gesture, let go, hold) on the full
pipeline; figures and tables in ``workbench.devices.bcl13.figures`` and ``.tables``. The paper
reports 100 % mango grasps in the best tracking region and a 700 g bottle "firmly grasped" by the
fist command.
"""

from __future__ import annotations

import dataclasses

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.bcl13 import figures, tables
from workbench.devices.bcl13.params.objects import MANGO, WATER_BOTTLE
from workbench.devices.bcl13.rigs.grasp import run_grasp
from workbench.physics.objects import ObjectSpec

NAME = "bcl13-grasps"
TITLE = "BCL-13: handed-over mango and 700 g water bottle, grasped by gesture and held"
REPRODUCES = "002 §III-B Fig. 10 (mango, 100 %) and Fig. 11(h) (700 g bottle held by the fist)"
DESCRIPTION = "Hand-over, grasp gesture, let go; held = the object stays within 10 mm."
ORDER = 83


def _cases(quick: bool) -> list[tuple[str, ObjectSpec, str]]:
    """(label, object, gesture): the paper's two grasps; in full runs also the mango in a fist
    and 700 g cylinders thinner than the bottle."""
    cases = [("mango", MANGO, "mango"), ("water bottle", WATER_BOTTLE, "fist")]
    if not quick:
        cases.append(("mango", MANGO, "fist"))
        for d in (0.03, 0.04, 0.05):  # [m] 700 g cylinders thinner than the bottle
            thin = dataclasses.replace(
                WATER_BOTTLE, name=f"cylinder_{d * 1e3:.0f}mm", size=(d, 0.21)
            )
            cases.append((f"700 g cylinder {d * 1e3:.0f} mm", thin, "fist"))
    return cases


def run(run: Run) -> None:
    seeds = [run.seed] if run.quick else [run.seed + k for k in range(3)]
    results = [
        (label, obj, gesture, seed, run_grasp(obj, gesture, seed=seed))
        for label, obj, gesture in _cases(run.quick)
        for seed in seeds
    ]
    table = tables.grasps_table(results)
    run.table(table, "grasps", "Per case and seed: held, slip and the hand's net force on the "
              "object just before it is let go (palm frame P).")  # fmt: skip
    traces = [(label, gesture, r) for label, _, gesture, seed, r in results if seed == seeds[0]]
    run.figure(figures.grasps_figure(traces, table[table.seed == seeds[0]]), "grasps",
               "Left: the object's height after the operator lets go. Right: the unbalanced "
               "force the hand exerts on it just before (x_P palm normal, z_P toward the "
               "fingers): a grasp that holds needs it near zero.")  # fmt: skip
    mango = table[(table.object == "mango") & (table.gesture == "mango")]
    bottle = table[(table.object == "water bottle")]
    for quantity, rows_, source in (
        ("mango grasp success (whole-hand wrap)", mango,
         "002 §III-B Fig. 10: 'success rate of mango grasping was 100%'"),
        ("700 g water bottle held by the fist", bottle,
         "002 §III-B Fig. 11(h): 'Up to 700g water bottle can be firmly grasped'"),
    ):  # fmt: skip
        run.compare(
            quantity=quantity,
            measured=100 * float(rows_.held.mean()),
            paper=100.0,
            unit="%",
            kind="approx",
            tolerance=0.0,
            role="reproduced",
            source=source,
        )
    run.note(
        "Per case: " + "; ".join(tables.grasp_summary_lines(table)) + ". A grasp holds when the "
        "hand's net force on the object before release is near zero; a residual push along the "
        "fingers (z_P < 0: toward the wrist) is not opposed by this model's flat palm and lateral "
        "thumb, and the object slides out along the palm when let go."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
