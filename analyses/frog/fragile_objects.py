"""FROG fragile-object grasps: soft vs hard mode against crush thresholds (004 §III-C, Fig. 7).

Thin script: the rig is ``workbench.devices.frog.rigs.pull_tester.lift_test``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.core.sweep import TrialSpec
from workbench.devices.frog.params.objects import FRAGILE
from workbench.devices.frog.rigs.pull_tester import LIFT_DROP_THRESHOLD, LIFT_HOLD_TIME, lift_trial

NAME = "frog-fragile-objects"
TITLE = "FROG: fragile objects, soft vs hard grasp peak force against crush thresholds"
REPRODUCES = "004 §III-C, Fig. 7"
DESCRIPTION = "Paper flower, paper ball, chip, Play-Doh: peak contact force vs crush, lift."
ORDER = 40

SOURCE = "004 §III-C, Fig. 7"
TRIALS_FULL = 3


def run(run: Run) -> None:
    trials = 1 if run.quick else TRIALS_FULL
    run.record_params(
        "rig", {"hold_time_s": LIFT_HOLD_TIME, "drop_threshold_m": LIFT_DROP_THRESHOLD}
    )
    specs = [
        TrialSpec(f"{o.name}/{mode}/{k}", {"object": o.name, "mode": mode, "trial": k})
        for o in FRAGILE
        for mode in ("soft", "hard")
        for k in range(trials)
    ]
    outcome = run.sweep("fragile", lift_trial, specs)
    rows = [
        {"object": r.spec["object"], "mode": r.spec["mode"], "trial": r.spec["trial"], **r.result}
        for r in outcome.records
    ]
    table = pd.DataFrame(rows)
    run.table(table, "fragile_trials", "Peak total contact force, crush verdict, lift, per trial.")
    summary = (
        table.groupby(["object", "mode"])
        .agg(
            peak_mean_N=("peak_contact_force_N", "mean"),
            peak_max_N=("peak_contact_force_N", "max"),
            crush_force_N=("crush_force_N", "first"),
            lifted_fraction=("lifted", "mean"),
            max_drop_m=("drop_m", "max"),
        )
        .reset_index()
    )
    summary["crushed"] = summary["peak_max_N"] > summary["crush_force_N"]
    run.table(summary, "fragile_summary", "Per object and mode.")
    run.note(
        "Crush thresholds are ASSUMPTIONS (workbench.devices.frog.params.objects.FRAGILE: between "
        "the "
        "soft-mode ~1.3 N per finger and the hard-mode 70-83 N of 004 §II-E); the paper reports "
        "outcomes (crushed / undamaged / lifted), not forces. The objects are grasped at the "
        f"distal-pad height in a locked fixture (the table), then released; lifted = moved less "
        f"than {LIFT_DROP_THRESHOLD * 1e3:g} mm in {LIFT_HOLD_TIME:g} s and still touched."
    )
    for o in FRAGILE:
        soft = summary[(summary["object"] == o.name) & (summary["mode"] == "soft")].iloc[0]
        hard = summary[(summary["object"] == o.name) & (summary["mode"] == "hard")].iloc[0]
        run.compare(
            quantity=f"{o.name}: peak total contact force, soft (undamaged)",
            measured=float(soft["peak_max_N"]),
            paper=float(o.crush_force),
            unit="N",
            kind="at_most",
            role="held_out",
            source=SOURCE,
            note="Paper: undamaged by the soft grasp; paper value = the assumed crush force.",
        )
        run.compare(
            quantity=f"{o.name}: peak total contact force, hard (crushed)",
            measured=float(hard["peak_mean_N"]),
            paper=float(o.crush_force),
            unit="N",
            kind="at_least",
            role="held_out",
            source=SOURCE,
            note="Paper: crushed / squished / fractured by the hard grasp.",
        )
        lifted = float(soft["lifted_fraction"])
        note = "Paper: lifted without damage by the soft grasp."
        if lifted < 1.0:
            soft_rows = table[(table["object"] == o.name) & (table["mode"] == "soft")]
            normal = float(np.mean([sum(f) for f in soft_rows["distal_force_N"]]))
            note += (
                f" The model drops it (drop up to {soft['max_drop_m'] * 1e3:.0f} mm): "
                f"{o.mass * 1e3:g} g (ASSUMPTION) held only by friction at ~"
                f"{normal:.1f} N of total soft-mode normal force on a sphere centred at the "
                "pad height (no form closure): friction 0.375 x that is below the weight. The "
                "real dough deforms around the fingers (more contact, form closure), which the "
                "rigid-sphere "
                "stand-in lacks."
            )
        run.compare(
            quantity=f"{o.name}: lifted by the soft grasp (fraction of trials)",
            measured=lifted,
            paper=1.0,
            unit="",
            kind="at_least",
            role="held_out",
            source=SOURCE,
            note=note,
        )

    fig, ax = plt.subplots(figsize=(7, 3.6))
    names = [o.name for o in FRAGILE]
    xs = np.arange(len(names))
    for k, (mode, color) in enumerate((("soft", "tab:blue"), ("hard", "tab:red"))):
        sel = summary[summary["mode"] == mode].set_index("object").reindex(names)
        ax.bar(xs + (k - 0.5) * 0.35, sel["peak_max_N"], 0.35, color=color, label=f"{mode} peak")
    crush = [o.crush_force for o in FRAGILE]
    ax.hlines(crush, xs - 0.4, xs + 0.4, colors="k", linestyles="--", label="crush threshold")
    ax.set_xticks(xs, names, fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("peak total contact force [N]")
    ax.legend(fontsize=7)
    run.figure(
        fig,
        "fragile_peaks",
        "004 Fig. 7: peak total contact force per object, soft (blue) and hard (red), against "
        "the assumed crush threshold (dashed).",
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
