"""Fabric finger and hand characterisation: bending angle (Fig. 8A), single-FFA pull force
(Fig. 8B) and the hand's pull forces (Fig. 8C-D) (000 §Characterization, §Performance).

Thin script: the bending rig is ``workbench.devices.ffa_hand.rigs.bending`` (``bending_rig`` + the
Drake check
``drake_settle``), the single-FFA pull ``workbench.devices.ffa_hand.rigs.finger_pull.pull_trial``,
the hand pull
``workbench.devices.ffa_hand.rigs.hand_pull.hand_pull_trial`` (geometry and grip ASSUMPTIONs in its
module
docstring), both through the resumable sweep runner. Roles: the bending law is calibrated on the
0, 75 and 120 kPa angles and ``pull_friction`` on the single-FFA 6.05 N at 120 kPa (agreement
there is no evidence); the 30/60/90 kPa angles and pull forces, the pull curve's shape and every
hand force are predictions.

``--quick``: the same comparisons on a lighter workload: the single-FFA pulls at 60 and
120 kPa only (default rig, 0.5 ms step), the hand pulls on coarse settings (1 ms step, 16 mm/s,
0.5 s inflation instead of 0.5 ms, 8 mm/s, 1 s), which shift the hand forces (measured: +4 %
horizontal 50 mm, +19 % vertical 50 mm; a note says so); the bending rig is identical.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.core.sweep import TrialSpec
from workbench.devices.ffa_hand import figures
from workbench.devices.ffa_hand.rigs.bending import PAPER_BENDING_ANGLE, bending_rig, drake_settle
from workbench.devices.ffa_hand.rigs.finger_pull import (
    PAPER_MAX_FORCE,
    PAPER_PRESSURES,
    fit_exponential,
    pull_trial,
)
from workbench.devices.ffa_hand.rigs.hand_pull import PAPER_HAND_FORCE, hand_pull_trial

NAME = "ffa-characterisation"
TITLE = "Fabric finger and hand: bending angle, single-FFA pull force and hand pull forces"
REPRODUCES = (
    "000 §Characterization of Anthropomorphic Soft Robotic Hand and §Performance Evaluation: "
    "Fig. 8A (bending angle), Fig. 8B (single-FFA pull force), Fig. 8C-D (hand pull, Fig. 3G/H)"
)
DESCRIPTION = "FFA bending angle and pull force vs pressure (0-120 kPa); hand pulls at 120 kPa."
ORDER = 81

_DEG = math.pi / 180.0
#: [Pa] the bending rig's pressures: 000's 30 kPa grid plus the printed 75 kPa maximum.
BENDING_PRESSURES = (0.0, 30e3, 60e3, 75e3, 90e3, 120e3)
#: --quick single-FFA pressures: the two the comparisons need (the 0 kPa test, which never
#: touches, runs its full 150 mm travel: ~20 s for a known zero).
QUICK_PULL_PRESSURES = (60e3, 120e3)
#: coarse hand-pull settings of --quick (module docstring).
QUICK_HAND = {"time_step": 1e-3, "speed": 16e-3, "inflate_time": 0.5}
#: [deg] stated tolerance at 75 kPa, where 000 prints no spread: the 0 kPa spread.
TOL_75_DEG = 3.95

SOURCE_BENDING = (
    "000 §Performance (Fig. 8A): 112.33 +- 3.95 deg at 0 kPa, 166.39 deg at 75 kPa (maximum), "
    "157.76 +- 8.86 deg at 120 kPa"
)
SOURCE_PULL = (
    "000 §Performance (Fig. 8B): 'The maximum grip force is 6.05 +- 0.63 N at ... 120 kPa'"
)
SOURCE_EXP = (
    "000 §Performance (Fig. 8B): 'The vertical resistive grip force of FFA increases "
    "exponentially against the air pressure'"
)
SOURCE_HAND = {
    ("horizontal", 0.050): "000 §Performance (Fig. 8C): 6.2 +- 0.38 N, 50 mm, 120 kPa",
    ("horizontal", 0.075): "000 §Performance (Fig. 8C): 7.1 +- 0.58 N, 75 mm, 120 kPa",
    ("vertical", 0.050): "000 §Performance (Fig. 8D): 26.53 +- 0.87 N, 50 mm, 120 kPa",
}


def _bending(run: Run) -> None:
    rig = bending_rig(pressures=BENDING_PRESSURES, samples=3, seed=run.seed)
    settle = drake_settle(pressures=BENDING_PRESSURES)
    table = pd.DataFrame(
        {
            "pressure_kPa": rig.pressures / 1e3,
            "model_deg": rig.model / _DEG,
            "drake_deg": settle.tip_angle / _DEG,
            "rig_mean_deg": rig.mean / _DEG,
            "rig_std_deg": rig.std / _DEG,
            "paper_mean_deg": rig.paper_mean / _DEG,
            "paper_std_deg": rig.paper_std / _DEG,
            "role": [
                "calibrated" if float(p) in PAPER_BENDING_ANGLE else "prediction"
                for p in rig.pressures
            ],
        }
    )
    run.table(table, "fig8a_bending", "Bending angle per pressure: the static model, the Drake "
              "chain settled under the same torques, the virtual rig's 3 noisy readings (mean, "
              "std) and the printed values (NaN where 000 prints none).")  # fmt: skip
    for p, (mean, spread) in PAPER_BENDING_ANGLE.items():
        i = int(np.argmin(np.abs(rig.pressures - p)))
        tol = spread / _DEG if math.isfinite(spread) else TOL_75_DEG
        run.compare(
            quantity=f"bending angle at {p / 1e3:g} kPa (Drake-settled chain)",
            measured=float(settle.tip_angle[i] / _DEG),
            paper=mean / _DEG,
            unit="deg",
            tolerance=tol,
            kind="approx",
            role="calibrated",
            source=SOURCE_BENDING,
            note=(
                "the bending law's constants are solved from this point: agreement is by "
                "construction"
                + (
                    ""
                    if math.isfinite(spread)
                    else f"; tolerance {TOL_75_DEG} deg stated (the 0 kPa spread; 000 prints "
                    "none at 75 kPa)"
                )
            ),
        )
    for p in (30e3, 60e3, 90e3):
        i = int(np.argmin(np.abs(rig.pressures - p)))
        run.metric(f"predicted bending angle at {p / 1e3:g} kPa [deg]", float(rig.model[i] / _DEG))
    run.metric("max |Drake - static model| bending angle [deg]", settle.max_angle_error / _DEG)

    fig = figures.bending_figure(rig, settle)
    run.figure(fig, "fig8a_bending", "Bending angle vs pressure: model, Drake chain, virtual "
               "rig and the printed values; 30, 60 and 90 kPa are predictions (not "
               "printed).")  # fmt: skip


def _single_pull(run: Run) -> None:
    pressures = QUICK_PULL_PRESSURES if run.quick else PAPER_PRESSURES
    specs = [TrialSpec(f"p{p / 1e3:03.0f}kPa", {"pressure": float(p)}) for p in pressures]
    records = run.sweep("single_ffa_pull", pull_trial, specs).records
    res = sorted((r.result for r in records), key=lambda r: r["pressure_reference_Pa"])
    table = pd.DataFrame(
        {
            "pressure_reference_kPa": [r["pressure_reference_Pa"] / 1e3 for r in res],
            "chamber_pressure_kPa": [r["chamber_pressure_Pa"] / 1e3 for r in res],
            "peak_force_N": [r["peak_force_N"] for r in res],
            "extension_at_peak_mm": [1e3 * r["extension_at_peak_m"] for r in res],
            "released": [r["released"] for r in res],
        }
    )
    run.table(table, "fig8b_single_pull", "Single-FFA pull test per pressure reference: "
              "chamber pressure reached at the pull start, peak (maximum resistive grip) "
              "force.")  # fmt: skip
    force = {round(r["pressure_reference_Pa"]): r["peak_force_N"] for r in res}
    f120, f60 = force[120_000], force[60_000]
    run.compare(
        quantity="single-FFA maximum resistive grip force at 120 kPa",
        measured=f120,
        paper=PAPER_MAX_FORCE[0],
        unit="N",
        tolerance=PAPER_MAX_FORCE[1],
        kind="approx",
        role="calibrated",
        source=SOURCE_PULL,
        note="FFAParams.pull_friction is fitted to this point "
        "(workbench.devices.ffa_hand.rigs.finger_pull)",
    )
    run.compare(
        quantity="single-FFA pull force ratio F(60 kPa) / F(120 kPa)",
        measured=f60 / f120 if f120 > 0 else math.nan,
        paper=0.5,
        unit="",
        kind="at_most",
        role="held_out",
        source=SOURCE_EXP,
        note="any exponential rise through the origin, a (e^{bp} - 1) with b > 0, gives < 0.5",
    )
    chamber = np.array([r["chamber_pressure_Pa"] for r in res])
    peaks = np.array([r["peak_force_N"] for r in res])
    fit = fit_exponential(chamber, peaks) if np.count_nonzero(chamber > 1e3) >= 2 else None
    if fit is not None:
        run.metric("single pull: exponential fit b x 120 kPa", fit.b * 120e3)
        run.metric("single pull: exponential fit rms [N]", fit.rms)
    run.note(
        f"Fig. 8B shape: the model's single-FFA force rises steeply between 30 and 60 kPa and "
        f"then saturates (F(60) / F(120) = {f60 / f120:.2f}, where 'increases exponentially' "
        "needs < 0.5): the bending law's curl peaks at 75 kPa and the backing layer straightens "
        "the finger above it (Fig. 8A), making the hook over the cylinder shallower, while the "
        "model's fold stiffness does not grow with pressure (a deflated fabric finger is floppy "
        "and stiffens as it inflates). A pressure-dependent fold stiffness is the model change "
        "this points to, not a different friction."
        + (
            " --quick runs 60 and 120 kPa only (the full run adds 0, 30 and 90 kPa)."
            if run.quick
            else ""
        )
    )

    fig = figures.single_pull_figure(chamber, peaks, fit, res)
    run.figure(fig, "fig8b_single_pull", "Single-FFA peak pull force vs chamber pressure with the "
               "best exponential fit, and the force-extension traces.")  # fmt: skip


def _hand_pull(run: Run) -> None:
    extra = dict(QUICK_HAND) if run.quick else {}
    cases = list(PAPER_HAND_FORCE)
    specs = [
        TrialSpec(f"{grip}_{d * 1e3:.0f}mm", {"grip": grip, "diameter": d, **extra})
        for grip, d in cases
    ]
    records = run.sweep("hand_pull", hand_pull_trial, specs).records
    by_case = {(r.result["grip"], round(r.result["diameter_m"], 4)): r.result for r in records}
    rows = []
    for (grip, d), (mean, spread) in PAPER_HAND_FORCE.items():
        r = by_case[(grip, round(d, 4))]
        ch = np.asarray(r["chamber_pressure_Pa"])
        rows.append(
            {
                "grip": grip,
                "diameter_mm": 1e3 * d,
                "peak_force_N": r["peak_force_N"],
                "paper_N": mean,
                "paper_spread_N": spread,
                "extension_at_peak_mm": 1e3 * r["extension_at_peak_m"],
                "release_extension_mm": (
                    math.nan if r["release_extension_m"] is None else 1e3 * r["release_extension_m"]
                ),
                "released": r["released"],
                "contact_before_pull_N": r["contact_before_pull_N"],
                "chamber_min_kPa": float(ch.min()) / 1e3,
                "chamber_max_kPa": float(ch.max()) / 1e3,
                "seat_shift_mm": 1e3 * r["seat_shift_m"],
                "wall_time_s": r["wall_time_s"],
            }
        )
        run.compare(
            quantity=f"hand, {grip} grip, {d * 1e3:.0f} mm: maximum resistive grip force",
            measured=r["peak_force_N"],
            paper=mean,
            unit="N",
            tolerance=spread,
            kind="approx",
            role="held_out",
            source=SOURCE_HAND[(grip, d)],
            note="friction from the single-FFA calibration; nothing fitted to the hand; grip "
            "geometry ASSUMPTIONs in workbench.devices.ffa_hand.rigs.hand_pull",
        )
        run.metric(f"hand pull {grip} {d * 1e3:.0f} mm: wall time [s]", r["wall_time_s"])
    table = pd.DataFrame(rows)
    run.table(table, "fig8cd_hand_pull", "Hand pull tests at 120 kPa: peak force, paper value, "
              "release, the grip's normal force before the pull, chamber pressures reached "
              "(five digits, min and max), seat slide and wall time.")  # fmt: skip
    v50 = by_case[("vertical", 0.05)]["peak_force_N"]
    h50 = by_case[("horizontal", 0.05)]["peak_force_N"]
    h75 = by_case[("horizontal", 0.075)]["peak_force_N"]
    run.compare(
        quantity="hand force ratio vertical / horizontal grip, 50 mm",
        measured=v50 / h50 if h50 > 0 else math.nan,
        paper=1.0,
        unit="",
        kind="at_least",
        role="held_out",
        source="000 §Performance (Fig. 8C-D): 26.53 N vertical vs 6.2 N horizontal (ratio 4.28)",
        note="the paper's ordering: the vertical grip holds more",
    )
    run.compare(
        quantity="hand force ratio horizontal grip 75 mm / 50 mm",
        measured=h75 / h50 if h50 > 0 else math.nan,
        paper=1.0,
        unit="",
        kind="at_least",
        role="held_out",
        source="000 §Performance (Fig. 8C): 7.1 N at 75 mm vs 6.2 N at 50 mm (ratio 1.15)",
        note="the paper's ordering: the larger cylinder holds more",
    )
    chambers = np.concatenate([np.asarray(r.result["chamber_pressure_Pa"]) for r in records])
    run.metric("hand pull: lowest digit chamber pressure at the pull start [kPa]",
               float(chambers.min()) / 1e3)  # fmt: skip
    run.note(
        "Hand pulls (held-out predictions): the cylinder lies against the palm face across the "
        "fingers, its axis parallel to every digit's joint axes; vertical grip = pulled along its "
        "axis (friction-limited: the load cell reads mu x the grip's normal force), horizontal "
        "grip = pulled along the palm normal out of the digits' wrap (ASSUMPTIONs of the brief; "
        "000's Fig. 3G/H are not in the text). Under this reading the model reverses the paper's "
        f"ordering: vertical {v50:.2f} N vs horizontal {h50:.2f} N at 50 mm. The seated 50 mm "
        f"cylinder is squeezed by only {by_case[('vertical', 0.05)]['contact_before_pull_N']:.1f} "
        "N of normal force (mostly the opposed thumb: the fingers' inflated curl is ~90 mm "
        "across), while the five wrapped digits must be pushed open to pull it out across its "
        "axis. The reverse reading (000 calls the single-FFA out-of-the-curl test the 'vertical' "
        f"resistive grip force) would compare {h50:.2f} N with 26.53 N and {v50:.2f} N with "
        "6.2 N: the paper's ordering, within a factor of 2. The regulated supply brings every "
        f"chamber to {chambers.min() / 1e3:.1f}-{chambers.max() / 1e3:.1f} kPa (no 113.6 kPa "
        "safe limit, unlike the single-FFA rig's pressure loop)."
    )
    if run.quick:
        run.note(
            "--quick: the hand pulls run at a 1 ms step, 16 mm/s and 0.5 s inflation (the full "
            "run: 0.5 ms, the paper's 8 mm/s, 1 s); pull_friction is calibrated at 0.5 ms, and "
            "SAP's friction regularisation makes forces depend on the step (single FFA: -11 % at "
            "1 ms); measured against the full settings, the quick hand forces are +4 % "
            "(horizontal 50 mm), 0 % (75 mm) and +19 % (vertical 50 mm): indicative, with the "
            "same comparisons and verdicts."
        )

    fig = figures.hand_pull_figure(by_case, table)
    run.figure(fig, "fig8cd_hand_pull", "Hand pull tests: force-extension traces and the peak "
               "force beside 000's values (Fig. 8C horizontal, 8D vertical).")  # fmt: skip


def run(run: Run) -> None:
    _bending(run)
    _single_pull(run)
    _hand_pull(run)


if __name__ == "__main__":
    raise SystemExit(main(NAME))
