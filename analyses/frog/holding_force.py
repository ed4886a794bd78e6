"""FROG holding force on the virtual tension tester (004 §III-A, Fig. 6b) and the quasi-static
regrasp check (004 §III-A).

Thin script: the rig is ``workbench.devices.frog.rigs.pull_tester``, the tables and figures
``workbench.devices.frog.tables`` and ``workbench.devices.frog.figures``. Full: 9 objects x 2
modes x 5 seeded trials at 10 mm/s, a pull-speed convergence study at 1-20 mm/s, the
4-measurement regrasp protocol. ``--quick``: the 40/70 mm objects of the paper's comparisons
(soft mode on the two cylinders only), 1 trial at 20 mm/s, convergence 20 vs 40 mm/s, 2 regrasp
measurements.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.core.sweep import TrialSpec
from workbench.devices.frog import figures, tables
from workbench.devices.frog.params.objects import HOLDING
from workbench.devices.frog.rigs.pull_tester import (
    FORCE_LIMIT,
    LATERAL_OFFSET,
    PULL_SPEED,
    YAW_OFFSET,
    holding_trial,
    regrasp_trial,
)

NAME = "frog-holding-force"
TITLE = "FROG: holding force (virtual Instron pull-out) and quasi-static regrasps"
REPRODUCES = "004 §III-A, Fig. 6b"
DESCRIPTION = "Pull spheres/cylinders/prisms out of hard and soft grasps; regrasp trend."
ORDER = 30

SOURCE = "004 §III-A, Fig. 6b"
SPEED_FULL = 10e-3  # [m/s] justified by the convergence study below
SPEED_QUICK = 20e-3  # [m/s]
CONVERGENCE_SPEEDS_FULL = (1e-3, 2.5e-3, 5e-3, 10e-3, 20e-3)
CONVERGENCE_SPEEDS_QUICK = (20e-3, 40e-3)
CONVERGENCE_OBJECT = "cylinder_70mm"
QUICK_OBJECTS = ("cylinder_40mm", "sphere_70mm", "cylinder_70mm", "prism_70mm")
QUICK_SOFT_OBJECTS = ("cylinder_40mm", "cylinder_70mm")
REGRASP_MEASUREMENTS_QUICK = 2  # the first measurement and one after a 300 s hold
TRIALS_FULL = 5  # 004 §III-A: 5 trials per object and mode
REGRASP_BOUND = 0.10  # [-] ASSUMPTION: a 10 % change over 23 min would be "discernible"
# Paper values read from 004 §III-A text (hard mode), [N].
PAPER_HARD = {"sphere_70mm": 250.0, "cylinder_70mm": 65.0, "prism_70mm": 30.0}
PAPER_OBSERVED_40 = {"cylinder_40mm": 18.0, "prism_40mm": 17.0}
PAPER_PREDICTED_40 = (21.0, 25.0)  # [N] 004 §III-A (from §II-E with mu_grasp = 0.3)
ROLE = "held_out"  # predicted with the calibrated flexure (calibrated on Fig. 4b only)


def _specs(quick: bool) -> list[TrialSpec]:
    names = QUICK_OBJECTS if quick else tuple(o.name for o in HOLDING)
    speed = SPEED_QUICK if quick else SPEED_FULL
    trials = 1 if quick else TRIALS_FULL
    return [
        TrialSpec(
            f"{name}/{mode}/{k}",
            {"object": name, "mode": mode, "speed": speed, "placement_seed": k},
        )
        for name in names
        for mode in ("hard", "soft")
        for k in range(trials)
        if not (quick and mode == "soft" and name not in QUICK_SOFT_OBJECTS)
    ]


def run(run: Run) -> None:
    quick = run.quick
    speed = SPEED_QUICK if quick else SPEED_FULL
    run.record_params(
        "rig",
        {
            "pull_speed_m_s": speed,
            "paper_pull_speed_m_s": PULL_SPEED,
            "force_limit_N": FORCE_LIMIT,
            "lateral_offset_m": LATERAL_OFFSET,
            "yaw_offset_rad": YAW_OFFSET,
        },
    )
    convergence = _speed_convergence(run, speed)

    # --- the holding-force trials (004 Fig. 6b)
    outcome = run.sweep("holding", holding_trial, _specs(quick))
    trials, curves = tables.holding_tables(outcome.records)
    run.table(trials, "holding_trials", "One row per pull trial (peak, grasp type, contacts).")
    run.table(curves, "holding_curves", "Holding force vs extension, every 0.5 mm.")
    peaks = tables.peak_table(trials, {**PAPER_OBSERVED_40, **PAPER_HARD})
    run.table(peaks, "peak_holding_force", "Mean/std peak holding force per object and mode.")
    run.note(
        "Known model gap: the 40 mm sphere, lowered to 2 mm above the palm, is hardly touched "
        "(peak ~0 N): the fingers close to their joint limits over it and, since the model has "
        "no finger-finger contact and no bellows (which set FROG's 38 mm minimum grasp, 004 "
        "§II-A), they cross near the axis instead of caging it. The paper's form closure on the "
        "small sphere is therefore not reproduced."
    )

    _hard_mode_claims(run, peaks)
    _soft_mode_claim(run, trials)
    regrasp = _regrasp(run, speed)
    _figures(run, trials, curves, peaks, convergence, regrasp, speed)


def _speed_convergence(run: Run, speed: float) -> pd.DataFrame:
    """Quasi-static pull speed: the 70 mm cylinder's hard peak against the pull speed."""
    conv_speeds = CONVERGENCE_SPEEDS_QUICK if run.quick else CONVERGENCE_SPEEDS_FULL
    conv = run.sweep(
        "speed-convergence",
        holding_trial,
        [
            TrialSpec(
                f"{CONVERGENCE_OBJECT}/hard/{v * 1e3:g}mm_s",
                {"object": CONVERGENCE_OBJECT, "mode": "hard", "speed": v, "placement_seed": 0},
            )
            for v in conv_speeds
        ],
    )
    conv_table = tables.convergence_table(conv.records)
    at_speed = conv_table.loc[np.isclose(conv_table["speed_m_s"], speed), "peak_change_vs_slowest"]
    change = float(abs(at_speed.iloc[0])) if len(at_speed) else float("nan")
    run.metric("speed_convergence_peak_change", change)
    run.metric(
        "speed_convergence_max_change", float(conv_table["peak_change_vs_slowest"].abs().max())
    )
    run.table(conv_table, "speed_convergence", "70 mm cylinder, hard: peak vs pull speed.")
    run.note(
        f"Pull speed: the paper pulls at 1 mm/s (004 §III-A); the workbench pulls at "
        f"{speed * 1e3:g} mm/s. The 70 mm cylinder's hard-mode peak changes by "
        f"{100 * change:.2f} % between {conv_speeds[0] * 1e3:g} mm/s and {speed * 1e3:g} mm/s "
        f"(table speed_convergence): quasi-static. The flexures' fast Maxwell branches (tau <= "
        f"1.2 s) see the finger motion during a pull, the slow one (100 s) does not change the "
        f"peak, which occurs at the start of the pull."
    )
    return conv_table


def _hard_mode_claims(run: Run, peaks: pd.DataFrame) -> None:
    """The hard-mode peaks beside 004 §III-A: 70 mm sphere, cylinder, prism; 40 mm objects."""

    def peak(name: str) -> float:
        return tables.peak_of(peaks, name, "hard")

    s70 = peak("sphere_70mm")
    run.compare(
        quantity="peak holding force, 70 mm sphere, hard",
        measured=s70,
        paper=250.0,
        unit="N",
        kind="at_least",
        role=ROLE,
        source=SOURCE,
        note=f"The model holds {s70:.0f} N, {250 - s70:.0f} N below the paper's > 250 N: in the "
        "model the distal links curl to ~0.45 rad and do not wrap over the sphere top, so it is a "
        "friction grasp on the proximal links; when pulled, the sphere pushes the fingers open "
        "against the tension-limited (back-drivable) spool. The real form closure (fingers "
        "wrapping the top, friction in the cable and Bowden tube holding the motor, 004 §III-A) "
        "is missing: no cable friction, rigid links, no bellows.",
    )
    c70 = peak("cylinder_70mm")
    run.compare(
        quantity="peak holding force, 70 mm cylinder, hard",
        measured=c70,
        paper=65.0,
        unit="N",
        tolerance=10.0,
        role=ROLE,
        source=SOURCE,
        note=f"Tolerance 10 N (~15 %, ours). Deviation {c70 - 65:+.1f} N. The peak is at the pull "
        "start: closing, the proximal links (pivoting below the contact) drag the cylinder down, "
        "so friction is already saturated against the pull; the force then falls as the links "
        "lose contact.",
    )
    p70 = peak("prism_70mm")
    run.compare(
        quantity="peak holding force, 70 mm triangular prism, hard",
        measured=p70,
        paper=30.0,
        unit="N",
        tolerance=10.0,
        role=ROLE,
        source=SOURCE,
        note=f"Tolerance 10 N (ours). Deviation {p70 - 30:+.1f} N. The paper's prism corners "
        "press the bellows and cable, lowering the tension; the model has neither (no "
        "cable-object contact), so its prism is held like a 3-point friction grasp.",
    )
    for name in ("cylinder_40mm", "prism_40mm"):
        value = peak(name)
        if np.isnan(value):
            continue
        shape = name.split("_")[0]
        run.compare(
            quantity=f"peak holding force, 40 mm {shape}, hard (observed)",
            measured=value,
            paper=PAPER_OBSERVED_40[name],
            unit="N",
            tolerance=5.0,
            role=ROLE,
            source="004 §III-A (observed)",
            note=f"Tolerance 5 N (ours). Deviation {value - PAPER_OBSERVED_40[name]:+.1f} N.",
        )
        run.compare(
            quantity=f"peak holding force, 40 mm {shape}, hard (paper prediction)",
            measured=value,
            paper=PAPER_PREDICTED_40,
            unit="N",
            kind="range",
            tolerance=2.0,
            role=ROLE,
            source="004 §III-A (predicted, mu_grasp = 0.3)",
            note="The paper's 21-25 N is mu_grasp x the §II-E planar force (70-83 N); the model "
            "includes the flexure torque and its own contact friction (finger 0.3 with object "
            "0.5, combined 0.375).",
        )


def _soft_mode_claim(run: Run, trials: pd.DataFrame) -> None:
    """Soft mode: per-finger distal contact force on distal grasps (004 §III-A: ~1.3 N)."""
    distal_only, any_distal, objects_used = tables.soft_distal_forces(trials)
    per_finger = distal_only if distal_only else any_distal
    measured = float(np.mean(per_finger)) if per_finger else float("nan")
    run.metric("soft_distal_only_fingers", len(distal_only))
    run.metric("soft_distal_objects", objects_used)
    run.compare(
        quantity="soft mode, contact force per finger on distal grasps",
        measured=measured,
        paper=1.3,
        unit="N",
        tolerance=0.5,
        role=ROLE,
        source="004 §III-A",
        note=f"Measured directly: mean normal force of the fingers touching with the distal link "
        f"only, at the pull start ({len(distal_only)} fingers; objects "
        f"{', '.join(sorted(objects_used)) or 'none: all distal contacts used'}). The paper infers "
        f"it from holding forces with mu_grasp = 0.3. Tolerance 0.5 N (ours). The model's "
        "soft-mode margin c + eps = 0.4 N of tension is all that presses the fingers once the "
        "flexures are deformed, so contacts low on the finger (proximal) take most of it.",
    )


def _regrasp(run: Run, speed: float) -> pd.DataFrame:
    """The quasi-static regrasp check (004 §III-A), shortened exactly (see the note)."""
    regrasp = run.sweep(
        "regrasp", regrasp_trial, [TrialSpec("cylinder_40mm/soft", {"speed": speed})]
    )
    rr = regrasp.records[0].result
    reg = tables.regrasp_table(rr)
    run.table(reg, "regrasp", "Mean holding force of each 120 s measurement (shortened).")
    run.compare(
        quantity="regrasp check: |slope| x 23 min / mean holding force (40 mm cylinder, soft)",
        measured=abs(rr["relative_change"]),
        paper=REGRASP_BOUND,
        unit="",
        kind="at_most",
        role=ROLE,
        source="004 §III-A ('no discernible relationship between time and holding force')",
        note=f"Bound {REGRASP_BOUND:.0%} is ours (a change that would be discernible). Measured "
        f"holding forces {', '.join(f'{v:.2f}' for v in rr['holding_force_N'])} N. The model's "
        "slowest Maxwell branch (ASSUMPTION: tau 100 s, 15 % of the instantaneous stiffness) "
        "relaxes during each 300 s hold while the soft-mode tension f_nc(p) + c + eps (measured "
        "in a 5 s closing) stays, so the net closing torque on the object grows by ~k_5 q; the "
        "first measurement, taken right after a grasp, is lower. The paper sees no trend, which "
        "suggests a weaker slow branch than assumed or that the worn-cable friction (eps = 0.6 N "
        "needed) masks it.",
    )
    run.note(
        "Regrasp shortening (004 §III-A: 4 x 120 s measurements, each followed by a regrasp held "
        "300 s, 23 min): in a hold nothing moves except the Maxwell dashpots, whose linear ODE is "
        "solved exactly (workbench.devices.frog.rigs.pull_tester.regrasp_test); only closings, 2 s "
        "settles and pulls are simulated."
    )
    return reg


def _figures(
    run: Run,
    trials: pd.DataFrame,
    curves: pd.DataFrame,
    peaks: pd.DataFrame,
    convergence: pd.DataFrame,
    regrasp: pd.DataFrame,
    speed: float,
) -> None:
    """004 Fig. 6b curves, the peaks beside the paper's, the quasi-static checks."""
    objects = list(dict.fromkeys(trials["object"]))
    run.figure(
        figures.holding_curves_figure(curves, objects),
        "holding_force_curves",
        "004 Fig. 6b: mean holding force vs extension (std shaded) per object, hard (red) and "
        f"soft (blue), pulled at {speed * 1e3:g} mm/s; scales vary across panels.",
    )
    paper = [PAPER_HARD.get(o, PAPER_OBSERVED_40.get(o, np.nan)) for o in objects]
    run.figure(
        figures.peak_holding_figure(peaks, objects, paper),
        "peak_holding_force",
        "Peak holding force per object and mode (mean, std bars) beside the paper's values "
        "(stars: > 250 N for the 70 mm sphere is the test limit).",
    )
    run.figure(
        figures.quasi_static_figure(convergence, regrasp),
        "quasi_static",
        "Left: peak holding force vs pull speed (quasi-static check). Right: mean holding force "
        "of the four measurements of the 004 §III-A regrasp protocol.",
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
