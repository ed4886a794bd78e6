"""FROG fragile-object grasps: soft vs hard mode against crush thresholds (004 §III-C, Fig. 7).

Thin script: the rig is ``workbench.devices.frog.rigs.pull_tester.lift_test``, the tables and
figure ``workbench.devices.frog.tables`` and ``workbench.devices.frog.figures``.
"""

from __future__ import annotations

import numpy as np

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.core.sweep import TrialSpec
from workbench.devices.frog import figures, tables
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
    table, summary = tables.fragile_tables(outcome.records)
    run.table(table, "fragile_trials", "Peak total contact force, crush verdict, lift, per trial.")
    run.table(summary, "fragile_summary", "Per object and mode.")
    run.note(
        "Crush thresholds are ASSUMPTIONS (workbench.devices.frog.params.objects.FRAGILE: between "
        "the soft-mode ~1.3 N per finger and the hard-mode 70-83 N of 004 §II-E); the paper "
        "reports outcomes (crushed / undamaged / lifted), not forces. The objects are grasped at "
        "the distal-pad height in a locked fixture (the table), then released; lifted = moved "
        f"less than {LIFT_DROP_THRESHOLD * 1e3:g} mm in {LIFT_HOLD_TIME:g} s and still touched."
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
                "rigid-sphere stand-in lacks."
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

    run.figure(
        figures.fragile_peaks_figure(
            summary, [o.name for o in FRAGILE], [o.crush_force for o in FRAGILE]
        ),
        "fragile_peaks",
        "004 Fig. 7: peak total contact force per object, soft (blue) and hard (red), against "
        "the assumed crush threshold (dashed).",
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
