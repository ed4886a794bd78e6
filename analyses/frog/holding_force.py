"""FROG holding force on the virtual tension tester (004 §III-A, Fig. 6b) and the quasi-static
regrasp check (004 §III-A).

Thin script: the rig is ``workbench.devices.frog.rigs.pull_tester``. Full: 9 objects x 2 modes x 5
seeded trials at 10 mm/s, a pull-speed convergence study at 1-20 mm/s, the 4-measurement regrasp
protocol. ``--quick``: the 40/70 mm objects of the paper's comparisons (soft mode on the two
cylinders only), 1 trial at 20 mm/s, convergence 20 vs 40 mm/s, 2 regrasp measurements.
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

    # --- quasi-static pull speed: convergence of the 70 mm cylinder hard peak
    conv_speeds = CONVERGENCE_SPEEDS_QUICK if quick else CONVERGENCE_SPEEDS_FULL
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
    conv_rows = sorted(
        ({"speed_m_s": r.spec["speed"], **_scalars(r.result)} for r in conv.records),
        key=lambda row: row["speed_m_s"],
    )
    conv_table = pd.DataFrame(conv_rows)
    ref = conv_table["peak_force_N"].iloc[0]
    conv_table["peak_change_vs_slowest"] = conv_table["peak_force_N"] / ref - 1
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

    # --- the holding-force trials (004 Fig. 6b)
    outcome = run.sweep("holding", holding_trial, _specs(quick))
    rows, curves = [], []
    for r in outcome.records:
        rows.append({"object": r.spec["object"], "mode": r.spec["mode"], **_scalars(r.result)})
        for x, f in zip(r.result["curve_extension_m"], r.result["curve_force_N"], strict=True):
            curves.append(
                {
                    "object": r.spec["object"],
                    "mode": r.spec["mode"],
                    "trial": r.spec["placement_seed"],
                    "extension_m": x,
                    "force_N": f,
                }
            )
    trials = pd.DataFrame(rows)
    curves_df = pd.DataFrame(curves)
    run.table(trials, "holding_trials", "One row per pull trial (peak, grasp type, contacts).")
    run.table(curves_df, "holding_curves", "Holding force vs extension, every 0.5 mm.")
    peaks = (
        trials.groupby(["object", "mode"])["peak_force_N"]
        .agg(["mean", "std", "count"])
        .reset_index()
    )
    limits = trials.groupby(["object", "mode"])["limit_reached"].any().reset_index()
    peaks = peaks.merge(limits, on=["object", "mode"])
    peaks["paper_N"] = [
        PAPER_HARD.get(o, PAPER_OBSERVED_40.get(o)) if m == "hard" else np.nan
        for o, m in zip(peaks["object"], peaks["mode"], strict=True)
    ]
    run.table(peaks, "peak_holding_force", "Mean/std peak holding force per object and mode.")
    run.note(
        "Known model gap: the 40 mm sphere, lowered to 2 mm above the palm, is hardly touched "
        "(peak ~0 N): the fingers close to their joint limits over it and, since the model has "
        "no finger-finger contact and no bellows (which set FROG's 38 mm minimum grasp, 004 "
        "§II-A), they cross near the axis instead of caging it. The paper's form closure on the "
        "small sphere is therefore not reproduced."
    )

    def peak(name: str, mode: str = "hard") -> float:
        sel = peaks[(peaks["object"] == name) & (peaks["mode"] == mode)]
        return float(sel["mean"].iloc[0]) if len(sel) else float("nan")

    role = "held_out"  # predicted with the calibrated flexure (calibrated on Fig. 4b only)
    s70 = peak("sphere_70mm")
    run.compare(
        quantity="peak holding force, 70 mm sphere, hard",
        measured=s70,
        paper=250.0,
        unit="N",
        kind="at_least",
        role=role,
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
        role=role,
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
        role=role,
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
            role=role,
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
            role=role,
            source="004 §III-A (predicted, mu_grasp = 0.3)",
            note="The paper's 21-25 N is mu_grasp x the §II-E planar force (70-83 N); the model "
            "includes the flexure torque and its own contact friction (finger 0.3 with object "
            "0.5, combined 0.375).",
        )

    # soft mode: per-finger distal contact force on distal grasps (004 §III-A: ~1.3 N)
    soft = trials[trials["mode"] == "soft"]
    distal_only, any_distal, objects_used = [], [], set()
    for name, forces, touch_d, touch_p in zip(
        soft["object"],
        soft["distal_force_N"],
        soft["touching_distal"],
        soft["touching_proximal"],
        strict=True,
    ):
        for f, d, p in zip(forces, touch_d, touch_p, strict=True):
            if d:
                any_distal.append(f)
            if d and not p:
                distal_only.append(f)
                objects_used.add(name)
    per_finger = distal_only if distal_only else any_distal
    measured = float(np.mean(per_finger)) if per_finger else float("nan")
    run.metric("soft_distal_only_fingers", len(distal_only))
    run.metric("soft_distal_objects", sorted(objects_used))
    run.compare(
        quantity="soft mode, contact force per finger on distal grasps",
        measured=measured,
        paper=1.3,
        unit="N",
        tolerance=0.5,
        role=role,
        source="004 §III-A",
        note=f"Measured directly: mean normal force of the fingers touching with the distal link "
        f"only, at the pull start ({len(distal_only)} fingers; objects "
        f"{', '.join(sorted(objects_used)) or 'none: all distal contacts used'}). The paper infers "
        f"it from holding forces with mu_grasp = 0.3. Tolerance 0.5 N (ours). The model's "
        "soft-mode margin c + eps = 0.4 N of tension is all that presses the fingers once the "
        "flexures are deformed, so contacts low on the finger (proximal) take most of it.",
    )

    # --- the quasi-static regrasp check (004 §III-A)
    regrasp = run.sweep(
        "regrasp", regrasp_trial, [TrialSpec("cylinder_40mm/soft", {"speed": speed})]
    )
    rr = regrasp.records[0].result
    reg = pd.DataFrame(
        {
            "protocol_time_s": rr["protocol_time_s"],
            "holding_force_N": rr["holding_force_N"],
            "peak_force_N": rr["peak_force_N"],
            "slow_branch_state_rad": rr["slow_branch_state_rad"],
        }
    )
    run.table(reg, "regrasp", "Mean holding force of each 120 s measurement (shortened).")
    run.compare(
        quantity="regrasp check: |slope| x 23 min / mean holding force (40 mm cylinder, soft)",
        measured=abs(rr["relative_change"]),
        paper=REGRASP_BOUND,
        unit="",
        kind="at_most",
        role=role,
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

    # --- figures
    objects = list(dict.fromkeys(trials["object"]))
    cols = 3
    nrows = int(np.ceil(len(objects) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(10, 2.8 * nrows), squeeze=False)
    for ax, name in zip(axes.ravel(), objects, strict=False):
        for mode, color in (("hard", "tab:red"), ("soft", "tab:blue")):
            sel = curves_df[(curves_df["object"] == name) & (curves_df["mode"] == mode)]
            if sel.empty:
                continue
            stats = sel.groupby("extension_m")["force_N"].agg(["mean", "std"]).reset_index()
            x = stats["extension_m"] * 1e3
            ax.plot(x, stats["mean"], color=color, label=mode)
            ax.fill_between(
                x,
                stats["mean"] - stats["std"].fillna(0),
                stats["mean"] + stats["std"].fillna(0),
                color=color,
                alpha=0.25,
            )
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("extension [mm]")
        ax.set_ylabel("holding force [N]")
        ax.legend(fontsize=7)
    for ax in axes.ravel()[len(objects) :]:
        ax.axis("off")
    fig.tight_layout()
    run.figure(
        fig,
        "holding_force_curves",
        "004 Fig. 6b: mean holding force vs extension (std shaded) per object, hard (red) and "
        f"soft (blue), pulled at {speed * 1e3:g} mm/s; scales vary across panels.",
    )

    fig, ax = plt.subplots(figsize=(9, 3.6))
    xs = np.arange(len(objects))
    for k, (mode, color) in enumerate((("hard", "tab:red"), ("soft", "tab:blue"))):
        sel = peaks[peaks["mode"] == mode].set_index("object").reindex(objects)
        ax.bar(xs + (k - 0.5) * 0.35, sel["mean"], 0.35, yerr=sel["std"], color=color, label=mode)
    paper = [PAPER_HARD.get(o, PAPER_OBSERVED_40.get(o, np.nan)) for o in objects]
    ax.plot(xs - 0.175, paper, "k*", ms=10, label="paper (hard)")
    ax.set_xticks(xs, objects, rotation=30, fontsize=7)
    ax.set_ylabel("peak holding force [N]")
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    run.figure(
        fig,
        "peak_holding_force",
        "Peak holding force per object and mode (mean, std bars) beside the paper's values "
        "(stars: > 250 N for the 70 mm sphere is the test limit).",
    )

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    axes[0].semilogx(conv_table["speed_m_s"] * 1e3, conv_table["peak_force_N"], "o-")
    axes[0].set_xlabel("pull speed [mm/s]")
    axes[0].set_ylabel("peak holding force [N]")
    axes[0].set_title("70 mm cylinder, hard", fontsize=9)
    axes[1].plot(reg["protocol_time_s"] / 60, reg["holding_force_N"], "o-")
    axes[1].set_xlabel("protocol time [min]")
    axes[1].set_ylabel("mean holding force [N]")
    axes[1].set_title("40 mm cylinder, soft: regrasps", fontsize=9)
    axes[1].set_ylim(bottom=0)
    run.figure(
        fig,
        "quasi_static",
        "Left: peak holding force vs pull speed (quasi-static check). Right: mean holding force "
        "of the four measurements of the 004 §III-A regrasp protocol.",
    )


def _scalars(result: dict) -> dict:
    """The JSON result without the curve (one table row)."""
    return {k: v for k, v in result.items() if not k.startswith("curve_")}


if __name__ == "__main__":
    raise SystemExit(main(NAME))
