"""BCL-13: Leap tracking success rate over positions above the controller (002 §III-A, Fig. 7).

Thin script: the paper's protocol (each pose at each test point 20 times at h = 20 cm, successes
counted) run on the synthetic tracker of ``workbench.devices.bcl13.rigs.leap_synthetic`` (its
per-pose success model is a documented ASSUMPTION shaped by the paper's descriptions; the paper
prints no rates); figures and tables in ``workbench.devices.bcl13.figures`` and ``.tables``.
"""

from __future__ import annotations

from workbench.core.analyses import main
from workbench.core.runs import Run
from workbench.devices.bcl13 import figures, tables
from workbench.devices.bcl13.rigs.leap_synthetic import FIG7_GRID, tracking_success_rate

NAME = "bcl13-tracking-success"
TITLE = "BCL-13: hand-tracking success rate of four poses over the Leap Motion's field"
REPRODUCES = "002 §III-A Fig. 7: success depends on pose, hand, side and palm orientation"
DESCRIPTION = "20 trials per pose and test point at h = 20 cm through the synthetic tracker."
ORDER = 82

#: (panel, pose, hand, palm) of 002 Fig. 7 (a)-(d).
PANELS = (
    ("a", "open_close", "left", "down"),
    ("b", "index_middle", "left", "down"),
    ("c", "index_middle", "right", "down"),
    ("d", "index_middle", "right", "up"),
)


def run(run: Run) -> None:
    trials = 20  # the paper's protocol; cheap enough for --quick too
    positions = FIG7_GRID
    rates = [
        tracking_success_rate(pose, hand, palm, positions, trials=trials, seed=run.seed)
        for _panel, pose, hand, palm in PANELS
    ]
    table = tables.tracking_success_table(PANELS, rates, positions)
    run.figure(figures.tracking_success_figure(table, PANELS), "fig7_tracking_success",
               f"Tracking success rate (circle size, % annotated) of the four poses of 002 Fig. 7 "
               f"at h = 20 cm, {trials} trials per point (synthetic tracker).")  # fmt: skip
    run.table(table, "tracking_success", "Success fraction per panel and test point.")
    best = table.groupby("panel").success.max()
    run.compare(
        quantity="best-region success, individual finger motion (index-middle, right hand)",
        measured=100 * float(best["c"]),
        paper=100.0,
        unit="%",
        kind="approx",
        tolerance=0.0,
        role="calibrated",
        source="002 §III-B: 'success rate of individual finger control was 100% when the human "
        "hand was positioned in the best recognition area' (the tracker model is shaped on it)",
    )
    left = table[(table.panel == "b")]
    run.metric("(b) left hand: mean success x < 0", float(left[left.x_m < 0].success.mean()))
    run.metric("(b) left hand: mean success x > 0", float(left[left.x_m > 0].success.mean()))
    run.metric("(d) palm up: best success", float(best["d"]))
    run.compare(
        quantity="(d) palm up: best success anywhere",
        measured=100 * float(best["d"]),
        paper=50.0,
        unit="%",
        kind="at_most",
        role="calibrated",
        source="002 §III-A Fig. 7(d): 'with the palm facing up, the success rate is nowhere "
        "satisfactory' (read as below 50 %)",
    )
    left_mean = left[left.x_m < 0].success.mean()
    right_mean = left[left.x_m > 0].success.mean()
    run.note(
        "The tracker's success model is an assumption shaped by 002's qualitative description "
        "of Fig. 7 (module docstring of workbench.devices.bcl13.rigs.leap_synthetic); the rates "
        "here test the "
        "protocol and its scoring, not the Leap Motion. Means per side, panel (b): "
        f"left {left_mean:.2f}, right {right_mean:.2f}."
    )


if __name__ == "__main__":
    raise SystemExit(main(NAME))
