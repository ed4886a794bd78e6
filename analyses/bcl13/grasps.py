"""BCL-13: the mango and the 700 g water bottle handed to the hand and held (002 §III-B,
Fig. 10, Fig. 11h).

Thin script: ``workbench.devices.bcl13.rigs.grasp`` (hand-over, gesture, let go, hold) on the full
pipeline. The paper reports 100 % mango grasps in the best tracking region and a 700 g bottle
"firmly grasped" by the fist command.
"""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.bcl13.params.objects import MANGO, WATER_BOTTLE
from workbench.devices.bcl13.rigs.grasp import SLIP_LIMIT, run_grasp

NAME = "bcl13-grasps"
TITLE = "BCL-13: handed-over mango and 700 g water bottle, grasped by gesture and held"
REPRODUCES = "002 §III-B Fig. 10 (mango, 100 %) and Fig. 11(h) (700 g bottle held by the fist)"
DESCRIPTION = "Hand-over, grasp gesture, let go; held = the object stays within 10 mm."
ORDER = 83


def run(run: Run) -> None:
    cases = [("mango", MANGO, "mango"), ("water bottle", WATER_BOTTLE, "fist")]
    if not run.quick:
        cases.append(("mango", MANGO, "fist"))
        for d in (0.03, 0.04, 0.05):  # [m] 700 g cylinders thinner than the bottle
            thin = dataclasses.replace(
                WATER_BOTTLE, name=f"cylinder_{d * 1e3:.0f}mm", size=(d, 0.21)
            )
            cases.append((f"700 g cylinder {d * 1e3:.0f} mm", thin, "fist"))
    seeds = [run.seed] if run.quick else [run.seed + k for k in range(3)]
    rows = []
    traces = []
    for label, obj, gesture in cases:
        for seed in seeds:
            result = run_grasp(obj, gesture, seed=seed)
            f = result.hand_force_palm
            rows.append(
                {
                    "object": label,
                    "gesture": gesture,
                    "mass_kg": obj.mass,
                    "seed": seed,
                    "held": result.held,
                    "slip_m": result.slip,
                    "hand_force_x_N": f[0],
                    "hand_force_y_N": f[1],
                    "hand_force_z_N": f[2],
                    "weight_N": result.weight,
                }
            )
            if seed == seeds[0]:
                traces.append((label, gesture, result))
    table = pd.DataFrame(rows)
    run.table(table, "grasps", "Per case and seed: held, slip and the hand's net force on the "
              "object just before it is let go (palm frame P).")  # fmt: skip
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4))
    for label, gesture, result in traces:
        log = result.log
        assert log.object_position is not None
        t = log.time - result.release_time
        sink = log.object_position[:, 2] - np.interp(result.release_time, log.time,
                                                     log.object_position[:, 2])  # fmt: skip
        keep = (t > -1.0) & (t < 0.6)
        ax1.plot(t[keep], 1e3 * sink[keep], label=f"{label} ({gesture})")
    ax1.axvline(0.0, color="k", lw=0.8)
    ax1.axhline(-1e3 * SLIP_LIMIT, color="r", ls=":", lw=0.8, label="held limit")
    ax1.set_xlabel("time after the object is let go [s]")
    ax1.set_ylabel("object height change [mm]")
    ax1.set_ylim(-300, 20)
    ax1.legend(fontsize=7)
    first = table[table.seed == seeds[0]]
    x = np.arange(len(first))
    for k, (axis, color) in enumerate((("x", "tab:red"), ("y", "tab:green"), ("z", "tab:blue"))):
        ax2.bar(x + (k - 1) * 0.25, first[f"hand_force_{axis}_N"], width=0.25, color=color,
                label=f"{axis}_P")  # fmt: skip
    ax2.set_xticks(x, [f"{o}\n({g})" for o, g in zip(first.object, first.gesture, strict=True)],
                   fontsize=6)  # fmt: skip
    ax2.set_ylabel("hand's net force on the object before release [N]")
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.legend(fontsize=7)
    run.figure(fig, "grasps",
               "Left: the object's height after the operator lets go. Right: the unbalanced "
               "force the hand exerts on it just before (x_P palm normal, z_P toward the "
               "fingers): a grasp that holds needs it near zero.")  # fmt: skip
    plt.close(fig)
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
    summary = table.groupby(["object", "gesture"], sort=False).agg(
        held=("held", "mean"), slip_m=("slip_m", "median"), force_z_N=("hand_force_z_N", "median")
    )
    lines = [
        f"{o} ({g}): held {100 * r.held:.0f} %, median slip {1e3 * r.slip_m:.0f} mm, net push "
        f"along the fingers {r.force_z_N:+.1f} N"
        for (o, g), r in summary.iterrows()
    ]
    run.note(
        "Per case: " + "; ".join(lines) + ". A grasp holds when the hand's net force on the "
        "object before release is near zero; a residual push along the fingers (z_P < 0: toward "
        "the wrist) is not opposed by this model's flat palm and lateral thumb, and the object "
        "slides out along the palm when let go."
    )


if __name__ == "__main__":
    main(NAME)
